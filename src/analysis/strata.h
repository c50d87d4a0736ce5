// SPDX-License-Identifier: BSD-3-Clause
// Sampling pre-processing of the random-phase noise (docs/method.md, "Strata" and "Sub-strata"):
// the Welch PSD becomes half-plane bins, the bins are cut into L equal-energy strata, and each
// stratum into J_S compact sub-strata, one cosine each.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace lrp {

// One frequency of the half plane. A real image's spectrum is symmetric, so bin k and bin -k are
// one cosine; `energy` counts both (the variance that cosine carries).
struct SpectralBin {
    float fx = 0, fy = 0;  // cycles per pixel, in (-0.5, 0.5] x [0, 0.5]
    double psd = 0;        // PSD value of the bin (one side)
    double energy = 0;     // variance carried: 2 psd, or psd for a self-conjugate Nyquist bin
};

// The half-plane bins of a square N x N PSD in FFT order (welch.h), DC excluded.
std::vector<SpectralBin> half_plane_bins(const std::vector<double>& psd, int n);

// Cuts `bins` (sorted by decreasing PSD inside) into at most `strata` runs of equal energy. A
// bin holding more than one share makes fewer, never empty, strata. Returns bin indices.
std::vector<std::vector<uint32_t>> split_strata(const std::vector<SpectralBin>& bins, int strata);

// Shares `cosines` among strata of the given bin counts: as evenly as possible (the remainder to
// the first strata), never more cosines than bins; what a small stratum cannot take goes on to
// the others. Returns per-stratum counts (some may be 0 only if there are fewer bins than cosines).
std::vector<uint32_t> allocate_cosines(const std::vector<size_t>& stratum_bins, uint32_t cosines);

// Splits one stratum into `k` compact clusters of frequencies (energy-weighted k-means with the
// distance min(|f - c|, |f + c|), since f and -f are the same cosine). Deterministic. Returns bin
// indices per cluster, none empty; fewer clusters only if the stratum has fewer than k bins.
std::vector<std::vector<uint32_t>> cluster_substrata(const std::vector<SpectralBin>& bins,
                                                     const std::vector<uint32_t>& stratum, int k);

// `table_size` frequencies drawn from a sub-stratum in proportion to energy, by stratified
// inverse-CDF sampling (sample m at cumulative energy (m + 0.5) / table_size). Each frequency is
// the bin's, sign-aligned with the strongest member so a table is one compact cloud. Appends
// fx, fy pairs.
void sample_frequencies(const std::vector<SpectralBin>& bins, const std::vector<uint32_t>& cluster, uint32_t table_size,
                        std::vector<float>& out);

}  // namespace lrp
