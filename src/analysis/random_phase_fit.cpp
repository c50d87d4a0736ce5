// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/random_phase_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "src/analysis/welch.h"
#include "src/core/window.h"

namespace lrp {

int analysis_block_size(int width, int height) {
    int side = std::min(width, height) / 2;
    int n = 8;
    while (n * 2 <= side && n < 1024) n *= 2;
    return n;
}

float stratum_delta(int n, uint32_t cosines, double effective_bins, float delta_scale) {
    // Eq. M5: the window's equivalent bandwidth 1 / (c^4 Delta^2) equals the frequency area that
    // one cosine stands for, |S|_eff / (J_S N^2), where c = integral of the 1D window in cells.
    static const double c = window_integral();
    double d = delta_scale * n * std::sqrt(double(cosines) / std::max(effective_bins, 1.0)) / (c * c);
    return float(std::clamp(d, 2.0, double(n)));
}

std::vector<double> example_psd(const std::vector<float>& y, int w, int h, int n, double variance) {
    WelchOptions opt;
    opt.block = n;
    opt.stride = std::max(1, n / 4);
    opt.block_mean = false;
    opt.cover_edges = true;
    std::vector<double> psd = welch_psd(y.data(), w, h, opt);
    double sum = std::accumulate(psd.begin(), psd.end(), 0.0);
    if (sum > 0)
        for (double& p : psd) p *= variance / sum;
    const int ring[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
    auto at = [&](int kx, int ky) -> double& { return psd[size_t((ky + n) % n) * n + size_t((kx + n) % n)]; };
    double ring_sum = 0;
    for (auto& r : ring) ring_sum += at(r[0], r[1]);
    const double dc = psd[0];
    psd[0] = 0;
    for (auto& r : ring) at(r[0], r[1]) += ring_sum > 0 ? dc * at(r[0], r[1]) / ring_sum : dc / 8;
    return psd;
}

std::vector<SpectralBin> sorted_bins(const std::vector<double>& psd, int n) {
    std::vector<SpectralBin> bins = half_plane_bins(psd, n);
    std::stable_sort(bins.begin(), bins.end(),
                     [](const SpectralBin& a, const SpectralBin& b) { return a.psd > b.psd; });
    return bins;
}

void fit_random_phase(const std::vector<SpectralBin>& bins, int n, const RandomPhaseOptions& opt, Channel& ch) {
    std::vector<std::vector<uint32_t>> strata = split_strata(bins, int(opt.strata));
    std::vector<size_t> sizes;
    for (const auto& s : strata) sizes.push_back(s.size());
    std::vector<uint32_t> counts = allocate_cosines(sizes, opt.cosines);
    for (size_t s = 0; s < strata.size(); ++s) {
        if (counts[s] == 0) continue;
        std::vector<std::vector<uint32_t>> clusters = cluster_substrata(bins, strata[s], int(counts[s]));
        Stratum st;
        st.first = uint32_t(ch.amplitude.size());
        st.count = uint32_t(clusters.size());
        st.bins = uint32_t(strata[s].size());
        // Effective support of the stratum's energy (participation ratio, M6): the cosines are
        // drawn in proportion to the PSD, so they crowd where the energy is, not over |S|.
        double e1 = 0, e2 = 0;
        for (uint32_t b : strata[s]) e1 += bins[b].energy, e2 += bins[b].energy * bins[b].energy;
        st.effective_bins = e2 > 0 ? float(e1 * e1 / e2) : float(st.bins);
        st.delta = stratum_delta(n, st.count, st.effective_bins, opt.delta_scale);
        double energy = 0;
        for (const auto& c : clusters) {
            double e = 0;
            for (uint32_t b : c) e += bins[b].energy;
            energy += e;
            // One cosine per sub-stratum per cell with random phase has variance A^2 / 2 = E_k;
            // with sum_i w_i^2 = 1 this is eq. (6) pointwise (eq. M3).
            ch.amplitude.push_back(float(std::sqrt(2.0 * e)));
            sample_frequencies(bins, c, opt.table_size, ch.frequency);
        }
        st.energy = float(energy);
        ch.strata.push_back(st);
    }
}

}  // namespace lrp
