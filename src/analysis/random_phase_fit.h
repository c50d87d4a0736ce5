// SPDX-License-Identifier: BSD-3-Clause
// The random-phase pre-processing of a channel (paper section 4.4, supplement section 3;
// docs/method.md, sections 5-7): the example's Welch PSD carrying its whole variance, the bins in
// decreasing PSD order, and the strata, sub-strata, amplitudes, frequency tables and Delta.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/model.h>

#include "src/analysis/strata.h"

namespace lrp {

// Side of the Welch blocks used for an input of this size: the largest power of two <= half the
// shorter side, in 8..1024.
int analysis_block_size(int width, int height);

// The Delta rule (eq. M5 in docs/method.md): cell side for a stratum whose energy covers
// `effective_bins` half-plane bins, sampled by `cosines` cosines, with Welch blocks of side n;
// clamped to [2, n].
float stratum_delta(int n, uint32_t cosines, double effective_bins, float delta_scale);

// Welch PSD of the mean-free image `y0` (w x h) with blocks of side n, normalised to carry
// `variance` (docs/method.md, section 6): blocks of side N miss the energy of scales larger than
// N, which lands in the DC bin; it is moved to the 8 bins around DC, in proportion to their PSD.
std::vector<double> example_psd(const std::vector<float>& y0, int w, int h, int n, double variance);

// Half-plane bins of an n x n PSD in decreasing PSD order (ties in scan order: deterministic).
std::vector<SpectralBin> sorted_bins(const std::vector<double>& psd, int n);

// The random-phase noise of `bins` (sorted): at most `strata` equal-energy strata sharing
// `cosines` cosines, each stratum's sub-strata with their amplitudes (M3), frequency tables of
// `table_size` entries and Delta (M5, M6), appended to `ch`.
struct RandomPhaseOptions {
    uint32_t strata = 4, cosines = 50, table_size = 32;
    float delta_scale = 1.0f;
};
void fit_random_phase(const std::vector<SpectralBin>& bins, int n, const RandomPhaseOptions& options, Channel& ch);

}  // namespace lrp
