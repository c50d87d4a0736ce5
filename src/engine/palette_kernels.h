// SPDX-License-Identifier: BSD-3-Clause
// The palette lookups of a row of pixels, vectorised over the pixels: the SIMD twins of
// src/eval/palette_eval.h's palette_colour() and expected_palette_colour(), equal to them bit for
// bit on every pixel and every instruction-set path (tested).
#pragma once

#include <lrp/model.h>

#include "src/eval/palette_math.h"

namespace lrp {

// For pixels c < n (index[c], coord[c]) into the colour planes r, g, b: the colour (eq. M16)
// when both variances are 0, else the expected colour (eq. M18); `tables` as for
// expected_palette_colour() (src/eval/palette_eval.h).
void expected_palette_colours(const Palette& palette, const CoordinateLookups& tables, int n, const float* index,
                              const float* coord, float var_i, float var_v, float* r, float* g, float* b);

}  // namespace lrp
