// SPDX-License-Identifier: BSD-3-Clause
// Evaluating the principal-variation palette (supplement section 2; docs/method.md, section 14):
// the colour of an index and a coordinate (eq. M16), and under a footprint the expected colour
// (eq. M18). The scalar twins of the engine's row kernels (src/engine/palette_kernels.h), which
// are tested equal to these bit for bit.
#pragma once

#include <lrp/model.h>

namespace lrp {

// The colour of index value `i` and coordinate `v` (eq. M16): D_k + clamp(v) V_k, k the number of
// thresholds below i.
void palette_colour(const Palette& palette, float i, float v, float rgb[3]);

// The expected palette colour when the index and the coordinate are Gaussian, I ~ N(i, var_i)
// and v ~ N(v, var_v), independent (eq. M18): what a prefiltered texel shows, the mean colour of
// the detail its footprint averages away instead of one palette colour. Equals palette_colour()
// when both variances are 0.
void expected_palette_colour(const Palette& palette, float i, float v, float var_i, float var_v, float rgb[3]);

}  // namespace lrp
