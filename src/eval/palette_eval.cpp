// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/palette_eval.h"

#include <algorithm>
#include <cmath>

#include "src/eval/palette_math.h"

namespace lrp {

CoordinateLookups coordinate_lookups(const Model& model, const EvalPlan& plan) {
    CoordinateLookups l;
    const Palette& p = model.palette;
    if (p.coordinate.empty()) return l;
    l.present = true;
    const std::vector<ValueTable>& tables = plan.coordinate_tables ? *plan.coordinate_tables : p.coordinate;
    for (size_t k = 0; k < tables.size(); ++k) l.k[k] = value_lookup(tables[k]);
    return l;
}

void palette_colour(const Palette& p, const CoordinateLookups& tables, float i, float v, float rgb[3]) {
    uint32_t k = 0;
    while (k < p.threshold.size() && i > p.threshold[k]) ++k;
    const PaletteEntry e = palette_entry(p, tables, k, uint32_t(p.threshold.size()) + 1);
    const float c = tables.present ? palette_coordinate<true>(e, v) : palette_coordinate<false>(e, v);
    for (int j = 0; j < 3; ++j) rgb[j] = e.d[j] + c * e.v[j];
}

void expected_palette_colour(const Palette& p, const CoordinateLookups& tables, float i, float v, float var_i,
                             float var_v, float rgb[3]) {
    if (!(var_i > 0.0f) && !(var_v > 0.0f)) {
        palette_colour(p, tables, i, v, rgb);
        return;
    }
    const float sd_i = std::sqrt(std::max(var_i, kTinyVariance)), sd_v = std::sqrt(std::max(var_v, kTinyVariance));
    const PaletteSpread q{1.0f / sd_i, sd_v, 1.0f / sd_v};
    const uint32_t colours = uint32_t(p.threshold.size()) + 1;
    float below = 0.0f, acc[3] = {0.0f, 0.0f, 0.0f};
    for (uint32_t k = 0; k < colours; ++k) {
        const PaletteEntry e = palette_entry(p, tables, k, colours);
        if (tables.present)
            expected_colour_term<true>(e, q, i, v, below, acc[0], acc[1], acc[2]);
        else
            expected_colour_term<false>(e, q, i, v, below, acc[0], acc[1], acc[2]);
    }
    rgb[0] = acc[0], rgb[1] = acc[1], rgb[2] = acc[2];
}

}  // namespace lrp
