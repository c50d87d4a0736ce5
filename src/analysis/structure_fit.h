// SPDX-License-Identifier: BSD-3-Clause
// Structure preservation (paper section 5, supplement section 3): the region R of the example's
// spectrum that keeps its phases, the structure image it makes, and its block subdivision.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/model.h>

namespace lrp {

// The example split into structure and residual (docs/method.md, eq. M9).
struct StructureSplit {
    std::vector<float> structure;  // inverse DFT of R with the example's phases (mean-free)
    std::vector<float> residual;   // example - mean - structure: what the random phase models
    double energy = 0;             // variance of the structure image
    double region_fraction = 0;    // |R| / (W H)
};

// R grows from the highest-amplitude DFT bins of the mean-free image `y0` (w x h) until it
// holds the proportion r (in [0, 1]) of the energy; bins k and -k enter together.
StructureSplit split_structure(const std::vector<float>& y0, int w, int h, double r);

struct BlockOptions {
    // Stop when the RMS error of the blended blocks against the structure image is at most
    // tolerance * reference_rms (the example's standard deviation: 20 dB below the texture's own
    // variation, whatever r) and at most peak * 10^(-min_psnr_db / 20) (peak: the example's
    // range), so that at r = 1 the blocks give the example back visually lossless (fig. 8).
    double tolerance = 0.1;
    double reference_rms = 0;
    double peak = 0;
    double min_psnr_db = 36.0;
    double min_side = 4.0;   // never blocks smaller than this (px)
    size_t max_terms = size_t(1) << 20;  // never more floats (4 per term) in all blocks

    // The RMS error at which subdivision stops (the two bounds above).
    double goal() const;
};

// Block subdivision (paper section 5.3, eq. M10): starting from one block per period, halve the
// block side while the blended reconstruction's RMS error exceeds the tolerance. Each block
// keeps `cosines` terms found by weighted matching pursuit on its support.
// Fills blocks_x/y, cosines, halvings, relative_error and terms of `out`.
void fit_structure_blocks(const std::vector<float>& structure, int w, int h, uint32_t cosines,
                          const BlockOptions& options, Structure& out);

// The blended blocks of `st` (eq. M11) at the pixel centres of its w x h period: what the
// structure layer shows, whose difference from the example the random phase then models.
std::vector<float> structure_reconstruction(const Structure& st, int w, int h);

}  // namespace lrp
