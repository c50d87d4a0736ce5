// SPDX-License-Identifier: BSD-3-Clause
// evaluate(): one point of the texture, eq. (1) + n_R (supplement section 3), and its gradient.
#include <lrp/evaluate.h>

#include <cmath>

#include "src/core/assert.h"
#include "src/eval/palette_eval.h"
#include "src/eval/random_phase.h"
#include "src/eval/structure_value.h"
#include "src/eval/value_table.h"

namespace lrp {

Footprint pixel_footprint(double scale_x, double scale_y) {
    // Eq. M20: the variance a pixel of side s adds to the example's own pixel of side 1.
    auto axis = [](double s) { return s > 1.0 ? float(std::sqrt(s * s - 1.0)) : 0.0f; };
    return {axis(std::fabs(scale_x)), axis(std::fabs(scale_y))};
}

float evaluate_channel(const Model& model, const EvalPlan& plan, uint32_t channel, double x, double y,
                       float* gradient) {
    LRP_ASSERT(channel < model.channels.size() && plan_fits(model, plan),
               "evaluate: the plan comes from prepare_evals() for this model, the channel is one of its");
    const EvalParams& p = plan.params;
    const Channel& ch = model.channels[channel];
    float value = ch.mean, g[2] = {0.0f, 0.0f};
    if (p.layer == Layer::Noise || p.layer == Layer::All)
        value += random_phase_value(model, ch, channel, p.seed, x, y, p.footprint, plan.skipped_strata[channel],
                                    gradient ? g : nullptr);
    if (p.layer != Layer::Noise && ch.structure.present() && !plan.structure_left_out[channel]) {
        // Supplement section 3: random shifting and turbulence move where n_R is read.
        float s[2];
        value +=
            structure_layer(model, p, ch.structure, plan.structure_table[channel].get(), x, y, gradient ? s : nullptr);
        if (gradient) g[0] += s[0], g[1] += s[1];
    }
    if (gradient) gradient[0] = g[0], gradient[1] = g[1];
    return value;
}

void evaluate(const Model& model, const EvalPlan& plan, double x, double y, float* out, HeightSample* height) {
    float g[2];
    if (model.palette.present()) {
        // Supplement section 2 (eq. M16): the index channel picks the colour, the coordinate
        // moves along its principal variation, inside the range the cluster showed. The index
        // is the height.
        const float i = evaluate_channel(model, plan, 0, x, y, height ? g : nullptr);
        const float v = evaluate_channel(model, plan, 1, x, y);
        // Prefiltered: the expected colour under the variance the footprint removed (M18).
        expected_palette_colour(model.palette, coordinate_lookups(model, plan), i, v, plan.residual_variance[0],
                                plan.residual_variance[1], out);
        if (height) *height = {i, g[0], g[1]};
        return;
    }
    for (uint32_t c = 0; c < model.channels.size(); ++c) {
        const bool with_gradient = height && c == 0;
        const float value = evaluate_channel(model, plan, c, x, y, with_gradient ? g : nullptr);
        const ValueTable* table = output_table(model, plan, c);
        float slope = 1.0f;
        // Eq. M22: the Gaussian value through the example's distribution (M23 under a footprint).
        out[c] = table ? table_value(value_lookup(*table), value, &slope) : value;
        if (with_gradient) *height = {out[0], slope * g[0], slope * g[1]};
    }
}

uint32_t view_channels(const Model& model, const View& view) {
    return model.output_channels() + (view.aovs.height ? 1U : 0U) + (view.aovs.gradient ? 2U : 0U);
}

}  // namespace lrp
