// SPDX-License-Identifier: BSD-3-Clause
#include "eval/palette_eval.h"

#include <algorithm>
#include <cmath>

#include "eval/palette_math.h"

namespace lrp {

void palette_colour(const Palette& p, float i, float v, float rgb[3]) {
    uint32_t k = 0;
    while (k < p.threshold.size() && i > p.threshold[k]) ++k;
    const float c = std::min(std::max(v, p.v_min[k]), p.v_max[k]);
    for (int j = 0; j < 3; ++j) rgb[j] = p.colour[3 * k + j] + c * p.variation[3 * k + j];
}

void expected_palette_colour(const Palette& p, float i, float v, float var_i, float var_v, float rgb[3]) {
    if (!(var_i > 0.0f) && !(var_v > 0.0f)) {
        palette_colour(p, i, v, rgb);
        return;
    }
    const float sd_i = std::sqrt(std::max(var_i, kTinyVariance)), sd_v = std::sqrt(std::max(var_v, kTinyVariance));
    const PaletteSpread q{1.0f / sd_i, sd_v, 1.0f / sd_v};
    const uint32_t colours = uint32_t(p.threshold.size()) + 1;
    float below = 0.0f, acc[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t k = 0; k < colours; ++k)
        expected_colour_term(palette_entry(p, k, colours), q, i, v, below, acc[0], acc[1], acc[2]);
    rgb[0] = acc[0], rgb[1] = acc[1], rgb[2] = acc[2];
}

}  // namespace lrp
