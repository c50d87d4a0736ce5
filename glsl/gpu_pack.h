// SPDX-License-Identifier: BSD-3-Clause
// A model and one prepared view as the GLSL mirror reads them (glsl/lrp.glsl, docs/glsl.md): two
// std430 buffers, a fixed header (GpuView) and one array of floats holding every table. The one
// function that fills them is pack_gpu_view(); a host program that draws with lrp.glsl uploads
// its two arrays to the bindings lrp.glsl names (upload_gpu_view() in glsl/gpu_engine.h does it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <lrp/evaluate.h>

namespace lrp {

// One channel (LrpChannel in lrp.glsl: the same members in the same order, 4 bytes each, no
// vec3). Offsets index GpuBuffers::data; 0 means "none" (data[0] is a placeholder).
struct GpuChannel {
    uint32_t strata = 0, strata_at = 0, amplitude_at = 0, frequency_at = 0, attenuation_at = 0;
    uint32_t skipped_lo = 0, skipped_hi = 0;
    uint32_t structure = 0;  // 0 none or left out, 1 the raster (the view's filtered table, eq. M19)
    uint32_t table_at = 0, table_nx = 0, table_ny = 0;
    uint32_t value_at = 0, value_last = 0;
    float value_z_lo = 0, value_inv_step = 0, mean = 0, residual = 0;
    float ratio_x[2] = {0, 0}, ratio_y[2] = {0, 0};  // table_nx / width, table_ny / height (split_position)
    float pad[3] = {0, 0, 0};
};
static_assert(sizeof(GpuChannel) == 96, "GpuChannel must match LrpChannel in lrp.glsl");

// The header (LrpView in lrp.glsl): floats and uints only (the mirror needs no fp64).
struct GpuView {
    uint32_t channels = 0, outputs = 0, colours = 0, table_size = 0, table_bits = 0, seed = 0, layer = 0;
    uint32_t turbulence = 0, palette_at = 0, coordinate_tables = 0, shift_rank = 0, shift_share_count = 1;
    float bin_width = 0, sigma = 0, fp_x = 0, fp_y = 0;
    float width = 0, height = 0;  // whole texels
    float shift_inverse_fade_x = 1, shift_inverse_fade_y = 1;
    float shift_correlation_x = 0, shift_correlation_y = 0;
    // The shift grid (ShiftFrame, eval/structure_value.h): its lengths, multiples of 2^-8 texel,
    // are exact in float (pack_gpu_view() refuses a frame where one is not); the inverse of the
    // lattice's matrix as (hi, lo) pairs (split_position).
    float shift_cell_x = 0, shift_cell_y = 0, shift_origin_x = 0, shift_origin_y = 0, shift_shear = 0,
          shift_share_step = 0;
    float shift_lo_x = 0, shift_span_x = -1, shift_lo_y = 0, shift_span_y = -1;
    float shift_a[2] = {}, shift_b[2] = {};
    float shift_inverse[8] = {};
    GpuChannel channel[5];  // the model's channels, and [4] the turbulence's n_T
};
static_assert(sizeof(GpuView) == 176 + 5 * 96, "GpuView must match LrpView in lrp.glsl");

// A double as the mirror takes a position: two floats (hi, lo), hi + lo = v to 48 bits (exactly
// where v has at most 48 significant bits, as every texel position of a view below 2^24 has).
inline void split_position(double v, float out[2]) {
    out[0] = float(v);
    out[1] = float(v - double(out[0]));
}

struct GpuBuffers {
    GpuView view;
    std::vector<float> data;
};

// The buffers of `model` (which must validate) under `plan` (from prepare_evals() for it): its
// tables, and the view's (entry attenuation, strata and structure left out, the filtered
// structure table, the smoothed value tables, the residual variances). False and `error` for a
// model the mirror does not carry: other than one grey channel or a palette of two.
bool pack_gpu_view(const Model& model, const EvalPlan& plan, GpuBuffers& out, std::string& error);

}  // namespace lrp
