// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/strata.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace lrp {

std::vector<SpectralBin> half_plane_bins(const std::vector<double>& psd, int n) {
    std::vector<SpectralBin> bins;
    const int half = n / 2;
    auto signed_index = [&](int k) { return k <= half ? k : k - n; };
    for (int iy = 0; iy < n; ++iy) {
        int ky = signed_index(iy);
        if (ky < 0) continue;
        for (int ix = 0; ix < n; ++ix) {
            int kx = signed_index(ix);
            // Keep one of each {k, -k}: ky > 0, or ky == 0 with kx > 0. On the Nyquist row
            // (ky = N/2 = -N/2) bins kx and -kx coincide, so keep kx >= 0 there.
            if (ky == 0 && kx <= 0) continue;
            if (ky == half && kx < 0) continue;
            bool self_conjugate = (kx == 0 || kx == half) && (ky == 0 || ky == half);
            SpectralBin b;
            b.fx = float(kx) / float(n);
            b.fy = float(ky) / float(n);
            b.psd = psd[size_t(iy) * n + ix];
            b.energy = self_conjugate ? b.psd : 2.0 * b.psd;
            bins.push_back(b);
        }
    }
    return bins;
}

std::vector<std::vector<uint32_t>> split_strata(const std::vector<SpectralBin>& bins, int strata) {
    double total = 0;
    for (const SpectralBin& b : bins) total += b.energy;
    std::vector<std::vector<uint32_t>> out;
    if (bins.empty() || strata < 1) return out;
    std::vector<uint32_t> current;
    double cumulative = 0;
    int next_cut = 1;
    for (uint32_t i = 0; i < bins.size(); ++i) {
        current.push_back(i);
        cumulative += bins[i].energy;
        // Close the stratum once it reaches its share; a bin worth several shares skips cuts.
        if (next_cut < strata && cumulative >= total * next_cut / strata) {
            out.push_back(std::move(current));
            current.clear();
            while (next_cut < strata && cumulative >= total * next_cut / strata) ++next_cut;
        }
    }
    if (!current.empty()) out.push_back(std::move(current));
    return out;
}

std::vector<uint32_t> allocate_cosines(const std::vector<size_t>& stratum_bins, uint32_t cosines) {
    // Water-filling: strata too small for an even share take all their bins; the rest share
    // what is left evenly, the remainder going one each to the first of them.
    const size_t n = stratum_bins.size();
    std::vector<uint32_t> count(n, 0);
    std::vector<bool> capped(n, false);
    uint64_t left = cosines;
    size_t open = n;
    for (bool again = true; again && open > 0;) {
        again = false;
        const uint64_t share = left / open;
        for (size_t s = 0; s < n; ++s)
            if (!capped[s] && stratum_bins[s] <= share) {
                count[s] = uint32_t(stratum_bins[s]);
                capped[s] = true;
                left -= stratum_bins[s];
                --open;
                again = true;
            }
    }
    if (open == 0) return count;
    const uint64_t share = left / open;
    uint64_t extra = left % open;
    for (size_t s = 0; s < n; ++s)
        if (!capped[s]) {
            count[s] = uint32_t(share + (extra > 0 ? 1 : 0));
            if (extra > 0) --extra;
        }
    return count;
}

namespace {

// Squared symmetric distance and the sign that realises it.
inline double sym_dist2(double px, double py, double cx, double cy, int& sign) {
    double a = (px - cx) * (px - cx) + (py - cy) * (py - cy);
    double b = (px + cx) * (px + cx) + (py + cy) * (py + cy);
    sign = a <= b ? 1 : -1;
    return std::min(a, b);
}

}  // namespace

namespace {

// The bins of one stratum as weighted points (energy, floored so that zero-PSD bins still
// belong somewhere), with the k-means of cluster_substrata().
struct WeightedBins {
    const std::vector<SpectralBin>& bins;
    const std::vector<uint32_t>& stratum;
    double floor_w;
    double x(size_t i) const { return bins[stratum[i]].fx; }
    double y(size_t i) const { return bins[stratum[i]].fy; }
    double w(size_t i) const { return std::max(bins[stratum[i]].energy, floor_w); }
    size_t size() const { return stratum.size(); }
};

// Deterministic greedy seeding (k-means++ with argmax instead of a draw): first the strongest
// bin, then each time the bin with the largest weight * squared distance.
void seed_centres(const WeightedBins& b, int k, std::vector<double>& cx, std::vector<double>& cy) {
    const size_t m = b.size();
    size_t first = 0;
    for (size_t i = 1; i < m; ++i)
        if (b.w(i) > b.w(first)) first = i;
    cx.assign(1, b.x(first)), cy.assign(1, b.y(first));
    std::vector<double> d2(m, std::numeric_limits<double>::infinity());
    int sign;
    while (int(cx.size()) < k) {
        size_t best = 0;
        double best_score = -1;
        for (size_t i = 0; i < m; ++i) {
            d2[i] = std::min(d2[i], sym_dist2(b.x(i), b.y(i), cx.back(), cy.back(), sign));
            const double score = b.w(i) * d2[i];
            if (score > best_score) best_score = score, best = i;
        }
        cx.push_back(b.x(best)), cy.push_back(b.y(best));
    }
}

// Lloyd iterations with the symmetric distance; an emptied cluster is re-seeded at the
// worst-served bin. Returns each bin's cluster.
std::vector<int> lloyd(const WeightedBins& b, int k, std::vector<double>& cx, std::vector<double>& cy) {
    const size_t m = b.size();
    std::vector<int> label(m, 0), lsign(m, 1);
    int sign;
    for (int iter = 0; iter < 12; ++iter) {
        bool changed = false;
        for (size_t i = 0; i < m; ++i) {
            double best = std::numeric_limits<double>::infinity();
            int bl = 0, bs = 1;
            for (int c = 0; c < k; ++c) {
                const double d = sym_dist2(b.x(i), b.y(i), cx[c], cy[c], sign);
                if (d < best) best = d, bl = c, bs = sign;
            }
            changed = changed || label[i] != bl;
            label[i] = bl;
            lsign[i] = bs;
        }
        std::vector<double> sx(k, 0), sy(k, 0), sw(k, 0);
        for (size_t i = 0; i < m; ++i) {
            sx[label[i]] += b.w(i) * lsign[i] * b.x(i);
            sy[label[i]] += b.w(i) * lsign[i] * b.y(i);
            sw[label[i]] += b.w(i);
        }
        for (int c = 0; c < k; ++c) {
            if (sw[c] > 0) {
                cx[c] = sx[c] / sw[c];
                cy[c] = sy[c] / sw[c];
                continue;
            }
            size_t worst = 0;
            double wd = -1;
            for (size_t i = 0; i < m; ++i) {
                const double d = b.w(i) * sym_dist2(b.x(i), b.y(i), cx[label[i]], cy[label[i]], sign);
                if (d > wd) wd = d, worst = i;
            }
            cx[c] = b.x(worst);
            cy[c] = b.y(worst);
            label[worst] = c;
            changed = true;
        }
        if (!changed && iter > 0) break;
    }
    return label;
}

}  // namespace

std::vector<std::vector<uint32_t>> cluster_substrata(const std::vector<SpectralBin>& bins,
                                                     const std::vector<uint32_t>& stratum, int k) {
    const size_t m = stratum.size();
    k = int(std::min<size_t>(size_t(std::max(k, 1)), m));
    std::vector<std::vector<uint32_t>> clusters;
    if (m == 0) return clusters;
    double wsum = 0;
    for (uint32_t b : stratum) wsum += bins[b].energy;
    const WeightedBins wb{bins, stratum, 1e-9 * wsum / double(m) + 1e-300};
    std::vector<double> cx, cy;
    seed_centres(wb, k, cx, cy);
    const std::vector<int> label = lloyd(wb, k, cx, cy);
    clusters.assign(size_t(k), {});
    for (size_t i = 0; i < m; ++i) clusters[size_t(label[i])].push_back(stratum[i]);
    clusters.erase(
        std::remove_if(clusters.begin(), clusters.end(), [](const std::vector<uint32_t>& c) { return c.empty(); }),
        clusters.end());
    return clusters;
}

void sample_frequencies(const std::vector<SpectralBin>& bins, const std::vector<uint32_t>& cluster, uint32_t table_size,
                        std::vector<float>& out) {
    // Members in scan order (bin index), so stratified CDF positions spread over the cluster.
    std::vector<uint32_t> members = cluster;
    std::sort(members.begin(), members.end());
    double total = 0;
    for (uint32_t b : members) total += bins[b].energy;
    // Sign reference: the strongest member, so the table is one compact cloud.
    uint32_t ref = members[0];
    for (uint32_t b : members)
        if (bins[b].energy > bins[ref].energy) ref = b;
    const double rx = bins[ref].fx, ry = bins[ref].fy;
    size_t i = 0;
    double cumulative = members.size() ? bins[members[0]].energy : 0;
    for (uint32_t s = 0; s < table_size; ++s) {
        double target = total > 0 ? total * (s + 0.5) / table_size : 0;
        if (total > 0)
            while (i + 1 < members.size() && cumulative < target) cumulative += bins[members[++i]].energy;
        else
            i = (size_t(s) * members.size()) / table_size;
        const SpectralBin& b = bins[members[i]];
        int sign;
        sym_dist2(b.fx, b.fy, rx, ry, sign);
        out.push_back(float(sign) * b.fx);
        out.push_back(float(sign) * b.fy);
    }
}

}  // namespace lrp
