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

// What the example's autocorrelation shows whatever the structure's raster: the lattice (rank and
// vectors, the rest of the grid unset), the autocorrelation at its vectors, and where its joints
// run (texels along x and y from the origin, for the axes the lattice has along them).
struct ShiftRepeats {
    ShiftGrid lattice;
    double correlation[2] = {};
    double joint_x = 0, joint_y = 0;
};

// `values` (w x h, row-major, mean-free: the luminance).
ShiftRepeats find_repeats(const std::vector<float>& values, int w, int h);

// The grid for a raster of sample spacing `spacing` (texels), which the margins of the read
// region count, from the repeats of the w x h example.
ShiftFit fit_shift(const ShiftRepeats& repeats, int w, int h, double spacing);
// Both at once.
ShiftFit fit_shift(const std::vector<float>& values, int w, int h, double spacing);

}  // namespace lrp
