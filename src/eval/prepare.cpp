// SPDX-License-Identifier: BSD-3-Clause
// prepare_evals(): EvalParams -> EvalPlan, the one place where per-view tables are built.
#include <lrp/evaluate.h>

#include <algorithm>

#include "src/core/hash.h"
#include "src/eval/prefilter.h"
#include "src/eval/structure_table.h"
#include "src/eval/value_table.h"

namespace lrp {

namespace {

// The structure tables of the footprints that want one (M19), one FFT of the period per channel,
// and the structure left out where the shift cells are finer than the footprint and little of
// n_R is left.
void prepare_structure(const Model& model, uint32_t c, const EvalParams& base, const std::vector<Footprint>& fps,
                       std::vector<EvalPlan>& out) {
    const Structure& st = model.channels[c].structure;
    std::vector<bool> wanted(fps.size());
    for (size_t f = 0; f < fps.size(); ++f) wanted[f] = structure_table_wanted(st, fps[f]);
    if (std::none_of(wanted.begin(), wanted.end(), [](bool b) { return b; })) return;
    std::vector<StructureTable> tables = make_structure_tables(st, model.input_width, model.input_height, fps, wanted);
    const double cell = std::min(model.shift.cell_x, model.shift.cell_y);
    for (size_t f = 0; f < fps.size(); ++f) {
        if (!wanted[f]) continue;
        // Shift cells smaller than the footprint (M19): a pixel averages several
        // independently shifted copies, which the copies at its centre do not represent; when
        // what the filter leaves of n_R is also below kUnresolvedShare of the variance, the
        // structure is left out, as an unresolved stratum is. An all-zero table adds nothing.
        const double kept = table_variance(tables[f]);
        const bool zero =
            std::all_of(tables[f].values.begin(), tables[f].values.end(), [](float v) { return v == 0.0f; });
        if (zero || (base.layer != Layer::Structure && cell < double(std::max(fps[f].x, fps[f].y)) &&
                     kept < kUnresolvedShare * double(model.channels[c].variance))) {
            out[f].structure_left_out[c] = true;
            continue;
        }
        out[f].structure_table[c] = std::make_shared<const StructureTable>(std::move(tables[f]));
    }
}

// Eq. M23 takes the detail a footprint removes as Gaussian and independent of what it keeps; the
// structure's is neither (a texel over mortar and brick), and through a skewed table the level's
// mean drifts (on brick.png at r = 0.9, -2.4% at level 4). The structure's own distribution
// restores it: with the noise Gaussian (variance s_N point-sampled), the point-sampled mean is
// E[T_{s_N}(S)] and the filtered one E[T_{s_S + s_N}(S_f)] (T_v the table's expectation under
// variance v, S and S_f the structure point-sampled and filtered at the same points, s_S the
// variance between them); their difference is added to the view's table. 0 without structure.
float structure_mean_offset(const Model& model, uint32_t c, const EvalPlan& p) {
    const Channel& ch = model.channels[c];
    const Layer layer = p.params.layer;
    const StructureTable* table = p.structure_table[c].get();
    if (layer == Layer::Noise || !ch.structure.present() || p.structure_left_out[c] || !table || !table->present())
        return 0.0f;
    std::vector<float> point, filtered;
    structure_samples(model, ch.structure, layer, kStatisticsSeed, table, p.params.footprint, point, filtered);
    double noise = 0;
    if (layer == Layer::All)
        for (float a : ch.amplitude) noise += 0.5 * double(a) * a;
    auto variance = [](const std::vector<float>& v) {
        double m = 0, s2 = 0;
        for (float x : v) m += x;
        m /= double(v.size());
        for (float x : v) s2 += (x - m) * (x - m);
        return s2 / double(v.size());
    };
    const double removed = std::max(0.0, variance(point) - variance(filtered));
    const ValueTable& t = ch.histogram;
    const ValueTable point_table = noise > 0 ? smoothed_value_table(t, float(noise)) : t;
    const ValueTable filtered_table = smoothed_value_table(t, float(removed + noise));
    const ValueLookup a = value_lookup(point_table), b = value_lookup(filtered_table);
    double sum = 0;
    for (size_t i = 0; i < point.size(); ++i) sum += double(table_value(a, point[i])) - table_value(b, filtered[i]);
    return float(sum / double(point.size()));
}

}  // namespace

namespace {

// What a plan's tables are indexed by, as one number (FNV-1a); never 0 (a default plan's).
uint64_t model_shape(const Model& model) {
    uint64_t h = kDigestBasis;
    const auto word = [&](uint64_t w) { h = digest_word(h, w); };
    word(model.channels.size()), word(model.palette.size()), word(model.cosines), word(model.table_size);
    for (const Channel& ch : model.channels) {
        word(ch.strata.size()), word(ch.histogram.present());
        word(ch.structure.present()), word(ch.structure.samples_x), word(ch.structure.samples_y);
    }
    return h | 1;
}

}  // namespace

bool plan_fits(const Model& model, const EvalPlan& plan) {
    return plan.model_shape == 0 || plan.model_shape == model_shape(model);
}

std::vector<EvalPlan> prepare_evals(const Model& model, const EvalParams& base,
                                    const std::vector<Footprint>& footprints, bool value_tables) {
    const uint32_t channels = uint32_t(model.channels.size());
    std::vector<EvalPlan> out(footprints.size());
    const uint64_t shape = model_shape(model);
    for (size_t f = 0; f < footprints.size(); ++f)
        out[f].params = base, out[f].params.footprint = footprints[f], out[f].model_shape = shape;
    if (base.layer != Layer::Noise)
        for (uint32_t c = 0; c < channels; ++c) prepare_structure(model, c, base, footprints, out);
    // Only a palette or a value table needs the residual variance (without them a texel is
    // linear in the channel: its filtered value already is the expectation); skipping it keeps
    // opening such a view cheap.
    const bool palette = model.palette.present();
    bool nonlinear[kMaxChannels] = {};
    for (uint32_t c = 0; c < channels; ++c) nonlinear[c] = palette || model.channels[c].histogram.present();
    double unfiltered[kMaxChannels] = {};
    const bool any_filtered = std::any_of(footprints.begin(), footprints.end(), [](Footprint f) { return f.active(); });
    for (uint32_t c = 0; c < channels; ++c)
        if (nonlinear[c] && any_filtered && model.channels[c].structure.present())
            unfiltered[c] = base.layer == Layer::Structure
                                ? structure_variance(model.channels[c].structure)
                                : shifted_variance(model.channels[c].structure, shift_frame(model), kStatisticsSeed);
    for (EvalPlan& p : out) {
        const Footprint fp = p.params.footprint;
        if (!fp.active()) continue;
        for (uint32_t c = 0; c < channels; ++c) {
            const Channel& ch = model.channels[c];
            auto kt = std::make_shared<const std::vector<float>>(entry_attenuation(model, ch, fp));
            for (size_t s = 0; s < ch.strata.size(); ++s)
                if (stratum_skipped(model, ch, ch.strata[s], fp, *kt)) p.skipped_strata[c] |= uint64_t(1) << s;
            p.entry_attenuation[c] = std::move(kt);
        }
        for (uint32_t c = 0; c < channels; ++c) {
            if (!nonlinear[c]) continue;
            p.residual_variance[c] = float(residual_variance(model, c, p, unfiltered[c]));
            // Eq. M23: the output is the table's expectation under what the footprint removed,
            // its mean held to the point-sampled texture's.
            const ValueTable& t = model.channels[c].histogram;
            if (value_tables && t.present() && p.residual_variance[c] > 0.0f) {
                ValueTable smoothed = smoothed_value_table(t, p.residual_variance[c]);
                p.value_offset[c] = structure_mean_offset(model, c, p);
                for (float& y : smoothed.y) y += p.value_offset[c];
                p.value_table[c] = std::make_shared<const ValueTable>(std::move(smoothed));
            }
        }
        if (value_tables && palette && !model.palette.coordinate.empty() && p.residual_variance[1] > 0.0f) {
            auto tables = std::make_shared<std::vector<ValueTable>>();
            for (const ValueTable& t : model.palette.coordinate)
                tables->push_back(smoothed_value_table(t, p.residual_variance[1]));
            p.coordinate_tables = std::move(tables);
        }
    }
    return out;
}

EvalPlan prepare_eval(const Model& model, const EvalParams& params) {
    return prepare_evals(model, params, {params.footprint}).front();
}

}  // namespace lrp
