// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/welch.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "src/core/hash.h"

namespace lrp {
namespace {

std::vector<float> uniform_noise(int w, int h, float amplitude) {
    std::vector<float> v(size_t(w) * h);
    for (size_t i = 0; i < v.size(); ++i) v[i] = amplitude * (2.0f * hash_unit(hash_u32(uint32_t(i) + 99U)) - 1.0f);
    return v;
}

TEST(Welch, WhiteNoiseIsFlatAndCarriesItsVariance) {
    const int w = 512, n = 64;
    std::vector<float> img = uniform_noise(w, w, 1.0f);  // variance 1/3
    std::vector<double> psd = welch_psd(img.data(), w, w, WelchOptions{n, n / 2, true, false});
    double total = std::accumulate(psd.begin(), psd.end(), 0.0);
    EXPECT_NEAR(total, 1.0 / 3.0, 0.01);
    // Flat: mean of each quadrant of the spectrum within 3% of the others.
    double expect = 1.0 / 3.0 / (n * n);
    double quad[4] = {0, 0, 0, 0};
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) quad[(y >= n / 2) * 2 + (x >= n / 2)] += psd[y * n + x];
    for (double q : quad) EXPECT_NEAR(q / (n * n / 4), expect, 0.03 * expect);
}

TEST(Welch, CosineEnergyLandsOnItsBin) {
    const int w = 256, n = 64;
    std::vector<float> img(size_t(w) * w);
    const int kx = 5, ky = 12;  // bin frequencies of the 64-blocks
    for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x)
            img[size_t(y) * w + x] = 0.5f * float(std::cos(2 * M_PI * (kx * x + ky * y) / n + 0.3));
    std::vector<double> psd = welch_psd(img.data(), w, w, WelchOptions{n, n / 2, true, false});
    double total = std::accumulate(psd.begin(), psd.end(), 0.0);
    EXPECT_NEAR(total, 0.125, 0.002);  // A^2 / 2
    // The peak pair at +-k holds the most; the Hann main lobe (+-1 bin) holds all but leakage.
    double lobe = 0;
    for (int s : {1, -1})
        for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
                int x = ((s * kx + dx) % n + n) % n, y = ((s * ky + dy) % n + n) % n;
                lobe += psd[size_t(y) * n + x];
            }
    EXPECT_GT(lobe / total, 0.999);
    EXPECT_GT(psd[size_t(ky) * n + kx], 0.1 * total);
}

TEST(Welch, GlobalMeanKeepsLargeScaleEnergyInDc) {
    // A ramp has almost no energy inside 32-blocks once their means are removed, but with the
    // image mean removed the DC bin keeps the variance of the block means.
    const int w = 256, n = 32;
    std::vector<float> img(size_t(w) * w);
    for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x) img[size_t(y) * w + x] = float(x) / w;
    auto local = welch_psd(img.data(), w, w, WelchOptions{n, n / 2, true, false});
    auto global = welch_psd(img.data(), w, w, WelchOptions{n, n / 2, false, true});
    EXPECT_LT(local[0], 1e-3 * global[0]);
    EXPECT_GT(global[0], 0.3 * std::accumulate(global.begin(), global.end(), 0.0));
}

}  // namespace
}  // namespace lrp
