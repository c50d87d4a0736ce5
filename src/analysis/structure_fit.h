// SPDX-License-Identifier: BSD-3-Clause
// Structure preservation (paper section 5, supplement section 3): the region R of the example's
// spectrum that keeps its phases, the structure image it makes, and its raster.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/model.h>

namespace lrp {

// The structure of the example (docs/method.md, eq. M9); the residual is the example less it.
struct StructureSplit {
    std::vector<float> structure;  // inverse DFT of R with the example's phases (mean-free)
    double energy = 0;             // variance of the structure image
    double region_fraction = 0;    // |R| / (W H)
};

// R grows from the highest-amplitude DFT bins of the mean-free image `y0` (w x h) until it
// holds the proportion r (in [0, 1]) of the energy; bins k and -k enter together.
StructureSplit split_structure(const std::vector<float>& y0, int w, int h, double r);

// The raster of the structure image `image` (w x h, mean-free) into `out` (docs/method.md,
// section 11): samples_x x samples_y samples over one period, the image itself when the counts
// equal its size, else its Fourier series on the coarser grid (a low-pass: the detail it cannot
// hold goes to the random phase), on at most 256 levels (the distinct values where there are so
// few, which is exact, else a Lloyd-Max quantiser's) for the file's 8-bit codes, so that the
// model in memory is the model the file holds. Sets samples, coding, energy
// (the raster's variance) and relative_error (its RMS error at the texel centres against the
// image, relative to the image's RMS).
void make_structure_raster(const std::vector<float>& image, int w, int h, uint32_t samples_x, uint32_t samples_y,
                           Structure& out);

// The raster of `st` read at the pixel centres of its w x h period (eq. M11): what the structure
// layer shows, whose difference from the example the random phase then models.
std::vector<float> structure_reconstruction(const Structure& st, int w, int h);

}  // namespace lrp
