// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/strata.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace lrp {
namespace {

// A synthetic PSD: a smooth bump plus a floor, in FFT order.
std::vector<double> bump_psd(int n) {
    std::vector<double> p(size_t(n) * n);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double fx = double(x <= n / 2 ? x : x - n) / n, fy = double(y <= n / 2 ? y : y - n) / n;
            p[size_t(y) * n + x] = std::exp(-((fx - 0.1) * (fx - 0.1) + fy * fy) / 0.002) +
                                   std::exp(-((fx + 0.1) * (fx + 0.1) + fy * fy) / 0.002) + 1e-3;
        }
    p[0] = 0;
    return p;
}

std::vector<SpectralBin> sorted_bins(int n) {
    std::vector<SpectralBin> b = half_plane_bins(bump_psd(n), n);
    std::stable_sort(b.begin(), b.end(), [](const SpectralBin& a, const SpectralBin& c) { return a.psd > c.psd; });
    return b;
}

TEST(Strata, HalfPlaneHoldsEachCosineOnceAndAllEnergy) {
    const int n = 32;
    std::vector<double> psd = bump_psd(n);
    std::vector<SpectralBin> bins = half_plane_bins(psd, n);
    EXPECT_EQ(bins.size(), size_t((n * n - 4) / 2 + 3));  // pairs plus 3 self-conjugate bins
    double total = std::accumulate(psd.begin(), psd.end(), 0.0), e = 0;
    std::set<std::pair<int, int>> seen;
    for (const SpectralBin& b : bins) {
        e += b.energy;
        int kx = int(std::lround(b.fx * n)), ky = int(std::lround(b.fy * n));
        EXPECT_TRUE(seen.insert({kx, ky}).second);
        int mx = ((-kx % n) + n) % n, my = ((-ky % n) + n) % n;
        bool self = ((kx + n) % n == mx) && ((ky + n) % n == my);
        if (!self) {
            EXPECT_EQ(seen.count({mx > n / 2 ? mx - n : mx, my > n / 2 ? my - n : my}), 0u);
        }
    }
    EXPECT_NEAR(e, total, 1e-9 * total);
}

TEST(Strata, SplitGivesEqualEnergyRunsInPsdOrder) {
    std::vector<SpectralBin> bins = sorted_bins(64);
    auto strata = split_strata(bins, 4);
    ASSERT_EQ(strata.size(), 4u);
    double total = 0, biggest = 0;
    for (const auto& b : bins) total += b.energy, biggest = std::max(biggest, b.energy);
    uint32_t next = 0;
    for (const auto& s : strata) {
        double e = 0;
        for (uint32_t i : s) {
            EXPECT_EQ(i, next++);  // consecutive runs of the sorted bins
            e += bins[i].energy;
        }
        EXPECT_NEAR(e, total / 4, biggest);
    }
    EXPECT_EQ(next, bins.size());
}

TEST(Strata, DominantBinMakesFewerStrataNeverEmpty) {
    std::vector<SpectralBin> bins(5);
    bins[0].energy = 100;
    for (int i = 1; i < 5; ++i) bins[i].energy = 1;
    auto strata = split_strata(bins, 4);
    ASSERT_EQ(strata.size(), 2u);
    EXPECT_EQ(strata[0].size(), 1u);
    EXPECT_EQ(strata[1].size(), 4u);
}

TEST(Strata, CosineAllocationIsEvenCappedAndComplete) {
    EXPECT_EQ(allocate_cosines({100, 100, 100, 100}, 50), (std::vector<uint32_t>{13, 13, 12, 12}));
    EXPECT_EQ(allocate_cosines({3, 100, 100, 100}, 50), (std::vector<uint32_t>{3, 16, 16, 15}));
    EXPECT_EQ(allocate_cosines({2, 3}, 50), (std::vector<uint32_t>{2, 3}));
}

TEST(Strata, SubStrataPartitionTheStratumCompactly) {
    std::vector<SpectralBin> bins = sorted_bins(64);
    auto strata = split_strata(bins, 4);
    for (const auto& s : strata) {
        auto clusters = cluster_substrata(bins, s, 12);
        ASSERT_EQ(clusters.size(), std::min<size_t>(12, s.size()));
        std::vector<uint32_t> all;
        for (const auto& c : clusters) {
            EXPECT_FALSE(c.empty());
            all.insert(all.end(), c.begin(), c.end());
        }
        std::sort(all.begin(), all.end());
        std::vector<uint32_t> expect = s;
        std::sort(expect.begin(), expect.end());
        EXPECT_EQ(all, expect);
        // Compact: each cluster's mean symmetric distance to its medoid is well below the
        // stratum's own spread.
        auto dist = [&](uint32_t a, uint32_t b) {
            double dx = bins[a].fx - bins[b].fx, dy = bins[a].fy - bins[b].fy;
            double sx = bins[a].fx + bins[b].fx, sy = bins[a].fy + bins[b].fy;
            return std::sqrt(std::min(dx * dx + dy * dy, sx * sx + sy * sy));
        };
        double spread = 0, inner = 0;
        for (uint32_t i : s) spread += dist(i, s[0]);
        spread /= double(s.size());
        for (const auto& c : clusters) {
            double d = 0;
            for (uint32_t i : c) d += dist(i, c[0]);
            inner += d;
        }
        inner /= double(s.size());
        if (s.size() > 24) {
            EXPECT_LT(inner, 0.6 * spread);
        }
    }
}

TEST(Strata, FrequencyTableFollowsEnergy) {
    std::vector<SpectralBin> bins(2);
    bins[0] = {0.1f, 0.2f, 3.0, 6.0};
    bins[1] = {-0.1f, 0.25f, 1.0, 2.0};
    std::vector<float> out;
    sample_frequencies(bins, {0, 1}, 32, out);
    ASSERT_EQ(out.size(), 64u);
    int first = 0;
    for (size_t m = 0; m < 32; ++m) first += (out[2 * m] == 0.1f && out[2 * m + 1] == 0.2f);
    EXPECT_EQ(first, 24);  // 3 : 1
}

}  // namespace
}  // namespace lrp
