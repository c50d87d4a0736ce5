// SPDX-License-Identifier: BSD-3-Clause
// The shift grid of an example (docs/method.md, section 12, eq. M12): the lattice its features
// repeat on (bricks, tiles, planks), found in the peaks of its autocorrelation, and the side of
// the shift cells, as large as leaves each cell room to read the example at many offsets.
#pragma once

#include <string>
#include <vector>

#include <lrp/model.h>

namespace lrp {

struct ShiftFit {
    ShiftGrid grid;
    double correlation[2] = {};  // the autocorrelation at each lattice vector
    std::string why;             // one phrase for the model's `choice`
};

// `values` (w x h, row-major, mean-free: the Gaussianised luminance); `spacing` the structure
// raster's sample spacing (texels), which the margins of the read region count.
ShiftFit fit_shift(const std::vector<float>& values, int w, int h, double spacing);

}  // namespace lrp
