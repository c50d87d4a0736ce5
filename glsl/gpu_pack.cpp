// SPDX-License-Identifier: BSD-3-Clause
#include "glsl/gpu_pack.h"

#include "src/eval/structure_table.h"
#include "src/eval/structure_value.h"
#include "src/eval/value_table.h"

namespace lrp {

namespace {

uint32_t append(std::vector<float>& data, const std::vector<float>& values) {
    const uint32_t at = uint32_t(data.size());
    data.insert(data.end(), values.begin(), values.end());
    return at;
}

GpuChannel pack_channel(const Channel& ch, std::vector<float>& data) {
    GpuChannel g;
    std::vector<float> strata;
    for (const Stratum& s : ch.strata) strata.insert(strata.end(), {s.delta, float(s.first), float(s.count), 0.0f});
    g.strata = uint32_t(ch.strata.size());
    g.strata_at = append(data, strata);
    g.amplitude_at = append(data, ch.amplitude);
    g.frequency_at = append(data, ch.frequency);
    g.mean = ch.mean;
    return g;
}

void pack_table(const ValueTable& t, std::vector<float>& data, uint32_t& at, uint32_t& last, float& z_lo,
                float& inv_step) {
    const ValueLookup l = value_lookup(t);
    at = append(data, t.y);
    last = uint32_t(l.last);
    z_lo = l.z_lo;
    inv_step = l.inv_step;
}

}  // namespace

bool pack_gpu_view(const Model& model, const EvalPlan& plan, GpuBuffers& out, std::string& error) {
    const bool colour = model.palette.present();
    if (colour ? model.channels.size() != 2 : model.channels.size() != 1)
        return error = "the GPU engine renders a grey model of one channel or a palette of two; this model has " +
                       std::to_string(model.channels.size()) + " channels",
               false;
    GpuView& v = out.view;
    v = GpuView{};
    std::vector<float>& data = out.data;
    data.assign(1, 0.0f);  // offset 0 is "none"
    const EvalParams& p = plan.params;
    v.channels = uint32_t(model.channels.size());
    v.outputs = model.output_channels();
    v.table_size = model.table_size;
    v.table_bits = model.table_bits();
    v.seed = p.seed;
    v.layer = uint32_t(p.layer);
    v.bin_width = model.bin_width();
    v.sigma = p.turbulence;
    v.fp_x = p.footprint.x, v.fp_y = p.footprint.y;
    v.width = float(model.input_width), v.height = float(model.input_height);
    const ShiftFrame f = shift_frame(model, p.footprint);
    v.shift_rank = f.rank;
    v.shift_inverse_fade_x = f.inverse_fade_x, v.shift_inverse_fade_y = f.inverse_fade_y;
    v.shift_correlation_x = f.correlation_x, v.shift_correlation_y = f.correlation_y;
    // The frame's lengths as the mirror compares them: exact in float, or the view is refused
    // (a shift decision made on a rounded length could pick another copy than the CPU).
    bool exact = true;
    auto exact_float = [&](double d) {
        const float x = float(d);
        exact = exact && double(x) == d;
        return x;
    };
    v.shift_cell_x = exact_float(f.cell_x), v.shift_cell_y = exact_float(f.cell_y);
    v.shift_origin_x = exact_float(f.origin_x), v.shift_origin_y = exact_float(f.origin_y);
    v.shift_shear = exact_float(f.shear), v.shift_share_step = exact_float(f.share_step);
    v.shift_share_count = f.share_count;
    v.shift_lo_x = exact_float(f.lo_x), v.shift_span_x = exact_float(f.span_x);
    v.shift_lo_y = exact_float(f.lo_y), v.shift_span_y = exact_float(f.span_y);
    for (int i = 0; i < 2; ++i) v.shift_a[i] = exact_float(f.a[i]), v.shift_b[i] = exact_float(f.b[i]);
    for (int i = 0; i < 4; ++i) split_position(f.inverse[i], &v.shift_inverse[2 * i]);
    if (!exact) return error = "the model's shift grid has a length the GPU cannot hold exactly in float", false;
    for (uint32_t c = 0; c < v.channels; ++c) {
        const Channel& ch = model.channels[c];
        GpuChannel& g = v.channel[c];
        g = pack_channel(ch, data);
        if (plan.entry_attenuation[c]) g.attenuation_at = append(data, *plan.entry_attenuation[c]);
        g.skipped_lo = uint32_t(plan.skipped_strata[c]), g.skipped_hi = uint32_t(plan.skipped_strata[c] >> 32);
        g.residual = plan.residual_variance[c];
        const Structure& st = ch.structure;
        if (st.present() && !plan.structure_left_out[c]) {
            const RasterRef r =
                structure_raster(st, model.input_width, model.input_height, plan.structure_table[c].get());
            g.structure = 1;
            g.table_at = uint32_t(data.size());
            data.insert(data.end(), r.values, r.values + size_t(r.nx) * r.ny);
            g.table_nx = r.nx, g.table_ny = r.ny;
            // table_taps' samples per texel, n / period in double as the C++ computes it.
            split_position(double(r.nx) / double(r.width), g.ratio_x);
            split_position(double(r.ny) / double(r.height), g.ratio_y);
        }
        if (!colour)
            if (const ValueTable* t = output_table(model, plan, c))
                pack_table(*t, data, g.value_at, g.value_last, g.value_z_lo, g.value_inv_step);
    }
    if (!model.turbulence.strata.empty()) {
        v.turbulence = 1;
        v.channel[4] = pack_channel(model.turbulence, data);
    }
    if (colour) {
        // K x 3 colours, K x 3 variations, K v_min, K v_max, K thresholds (K - 1 used), K x 4
        // table descriptors (first knot, last index, z_lo, 1 / step), then the knots.
        const Palette& pal = model.palette;
        const uint32_t K = uint32_t(pal.size());
        v.colours = K;
        std::vector<float> block(pal.colour);
        block.insert(block.end(), pal.variation.begin(), pal.variation.end());
        block.insert(block.end(), pal.v_min.begin(), pal.v_min.end());
        block.insert(block.end(), pal.v_max.begin(), pal.v_max.end());
        block.insert(block.end(), pal.threshold.begin(), pal.threshold.end());
        block.resize(9 * size_t(K) + 4 * size_t(K), 0.0f);
        v.palette_at = append(data, block);
        if (!pal.coordinate.empty()) {
            v.coordinate_tables = 1;
            const std::vector<ValueTable>& tables = plan.coordinate_tables ? *plan.coordinate_tables : pal.coordinate;
            for (uint32_t k = 0; k < K; ++k) {
                uint32_t at, last;
                float z_lo, inv_step;
                pack_table(tables[k], data, at, last, z_lo, inv_step);
                float* d = &data[v.palette_at + 9 * K + 4 * k];
                d[0] = float(at), d[1] = float(last), d[2] = z_lo, d[3] = inv_step;
            }
        }
    }
    // Offsets reach the shader as floats where tables are described by floats (exact below 2^24).
    if (data.size() >= (size_t(1) << 24))
        return error = "the view's tables (" + std::to_string(data.size() * 4 / 1024) +
                       " KB) are too large for the GPU engine",
               false;
    return true;
}

}  // namespace lrp
