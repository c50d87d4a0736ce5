// SPDX-License-Identifier: BSD-3-Clause
// Evaluating the principal-variation palette (supplement section 2; docs/method.md, section 14):
// the colour of an index and a coordinate (eq. M16), and under a footprint the expected colour
// (eq. M18). The scalar twins of the engine's row kernels (src/engine/palette_kernels.h), which
// are tested equal to these bit for bit.
#pragma once

#include <lrp/evaluate.h>
#include <lrp/model.h>

#include "src/eval/palette_math.h"

namespace lrp {

// The coordinate tables a view reads (eqs. M22, M23): the plan's smoothed ones under a footprint,
// else the model's; `present` false for a palette without tables.
CoordinateLookups coordinate_lookups(const Model& model, const EvalPlan& plan);

// The colour of index value `i` and coordinate `v` (eq. M16): D_k + clamp(v) V_k, or
// D_k + table_k(v) V_k with coordinate tables (eq. M22), k the number of thresholds below i.
void palette_colour(const Palette& palette, const CoordinateLookups& tables, float i, float v, float rgb[3]);

// The expected palette colour when the index and the coordinate are Gaussian, I ~ N(i, var_i)
// and v ~ N(v, var_v), independent (eq. M18): what a prefiltered texel shows, the mean colour of
// the detail its footprint averages away instead of one palette colour. Equals palette_colour()
// when both variances are 0.
// With coordinate tables, `tables` holds their expectation under var_v already (eq. M23).
void expected_palette_colour(const Palette& palette, const CoordinateLookups& tables, float i, float v, float var_i,
                             float var_v, float rgb[3]);

}  // namespace lrp
