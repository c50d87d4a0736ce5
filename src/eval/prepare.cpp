// SPDX-License-Identifier: BSD-3-Clause
// prepare_evals(): EvalParams -> EvalPlan, the one place where per-view tables are built.
#include <lrp/evaluate.h>

#include <algorithm>

#include "eval/prefilter.h"
#include "eval/structure_table.h"
#include "eval/value_table.h"

namespace lrp {

namespace {

// The structure tables of the footprints that want one (M19), one FFT of the period per channel,
// and the structure left out where the shift cells are finer than the footprint and little of
// n_R is left.
void prepare_structure(const Model& model, uint32_t c, const EvalParams& base, const std::vector<Footprint>& fps,
                       std::vector<EvalPlan>& out) {
    const Structure& st = model.channels[c].structure;
    std::vector<bool> wanted(fps.size());
    for (size_t f = 0; f < fps.size(); ++f)
        wanted[f] = structure_table_wanted(st, model.input_width, model.input_height, fps[f]);
    if (std::none_of(wanted.begin(), wanted.end(), [](bool b) { return b; })) return;
    const uint32_t mx = period_samples(model.input_width), my = period_samples(model.input_height);
    std::vector<StructureTable> tables =
        make_structure_tables(structure_period(st, model.input_width, model.input_height, mx, my), mx, my,
                              model.input_width, model.input_height, fps, wanted);
    const double half = 0.5 * std::min(model.input_width, model.input_height);
    for (size_t f = 0; f < fps.size(); ++f) {
        if (!wanted[f]) continue;
        // Half-period shift cells smaller than the footprint (M19): a pixel averages several
        // independently shifted copies, which the copies at its centre do not represent; when
        // what the filter leaves of n_R is also below kUnresolvedShare of the variance, the
        // structure is left out, as an unresolved stratum is. An all-zero table adds nothing.
        const double kept = table_variance(tables[f]);
        const bool zero = std::all_of(tables[f].values.begin(), tables[f].values.end(),
                                      [](float v) { return v == 0.0f; });
        if (zero || (base.layer != Layer::Structure && half < double(std::max(fps[f].x, fps[f].y)) &&
                     kept < kUnresolvedShare * double(model.channels[c].variance))) {
            out[f].structure_left_out[c] = true;
            continue;
        }
        out[f].structure_table[c] = std::make_shared<const StructureTable>(std::move(tables[f]));
    }
}

}  // namespace

std::vector<EvalPlan> prepare_evals(const Model& model, const EvalParams& base,
                                    const std::vector<Footprint>& footprints, bool value_tables) {
    const uint32_t channels = uint32_t(model.channels.size());
    std::vector<EvalPlan> out(footprints.size());
    for (size_t f = 0; f < footprints.size(); ++f) out[f].params = base, out[f].params.footprint = footprints[f];
    if (base.layer != Layer::Noise)
        for (uint32_t c = 0; c < channels; ++c) prepare_structure(model, c, base, footprints, out);
    // Only a palette or a value table needs the residual variance (without them a texel is
    // linear in the channel: its filtered value already is the expectation); skipping it keeps
    // opening such a view cheap.
    const bool palette = model.palette.present();
    bool nonlinear[kMaxChannels] = {};
    for (uint32_t c = 0; c < channels; ++c) nonlinear[c] = palette || model.channels[c].histogram.present();
    double unfiltered[kMaxChannels] = {};
    for (uint32_t c = 0; c < channels; ++c)
        if (nonlinear[c] && model.channels[c].structure.present())
            unfiltered[c] = structure_variance(model, model.channels[c].structure, Footprint{});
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
            // Eq. M23: the output is the table's expectation under what the footprint removed.
            const ValueTable& t = model.channels[c].histogram;
            if (value_tables && t.present() && p.residual_variance[c] > 0.0f)
                p.value_table[c] = std::make_shared<const ValueTable>(smoothed_value_table(t, p.residual_variance[c]));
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
