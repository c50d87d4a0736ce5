// SPDX-License-Identifier: BSD-3-Clause
// The GLSL mirror of the reference evaluator (src/eval/, docs/method.md; docs/glsl.md): the second
// of the two sanctioned copies of the evaluator (the other is osl/lrp_eval.h). Each function
// follows the C++ function its "mirrors:" line names, operation for operation where the result
// depends on it; tests pin the two together (glsl/gpu_engine_test.cpp). Include it after
// `#version 430` (or later; no extension is needed: no fp64); it declares its two buffers:
//
//   binding LRP_VIEW_BINDING (default 0): LrpView, the model's and the view's constants (a
//       C++ GpuView, glsl/gpu_pack.h), std430
//   binding LRP_DATA_BINDING (default 1): LrpData, every table, floats, std430
//
// both filled by lrp::pack_gpu_view() (glsl/gpu_pack.h). Entry point: lrp_eval(x, y, grad, out
// height, out gradient) -> vec4 (the output channels; a colour model's R, G, B), x and y texture
// positions as two floats each (vec2(hi, lo), the value hi + lo: lrp_position() makes one from an
// integer texel and a float offset), so that cells are found exactly at any position without
// fp64, which many GPUs run at 1/32 of float or lack. Integers hash as uint (wrapping, logical
// shifts); the cosine is the evaluator's polynomial on a phase reduced in cycles (GLSL's
// trigonometric precision is undefined); `precise` keeps a multiply-add from being fused where
// the C++ rounds twice. The build pastes in the constants (generated from the C++) and the code
// both mirrors share (mirror/lrp_shared.h); the installed lrp.glsl is that assembled file.

#ifndef LRP_VIEW_BINDING
#define LRP_VIEW_BINDING 0
#endif
#ifndef LRP_DATA_BINDING
#define LRP_DATA_BINDING 1
#endif

#define LRP_GLSL 1
#include "lrp_constants.h"

// One channel as the evaluator reads it (GpuChannel in glsl/gpu_pack.h: the same members, all
// 4 bytes, in this order). Offsets index LrpData.
struct LrpChannel {
    uint strata;          // S; its strata at strata_at: S x (delta, first, count, 0)
    uint strata_at;
    uint amplitude_at;    // per cosine
    uint frequency_at;    // per cosine, table_size x (fx, fy)
    uint attenuation_at;  // per cosine and table entry, K under the view's footprint (eq. M17); 0: none
    uint skipped_lo;      // strata left out under the footprint (bits 0-31, 32-63)
    uint skipped_hi;
    uint structure;       // 0 none (or left out, eq. M19), 1 the raster at table_at
    uint table_at;        // the model's raster, or the view's filtered table: nx x ny samples over one period
    uint table_nx;
    uint table_ny;
    uint value_at;        // the value table the output goes through (eq. M22/M23); 0: none
    uint value_last;
    float value_z_lo;
    float value_inv_step;
    float mean;
    float residual;       // the variance the footprint removes (eq. M18)
    float ratio_x_hi;     // table_nx / width and table_ny / height (samples per texel) as two floats
    float ratio_x_lo;
    float ratio_y_hi;
    float ratio_y_lo;
    float pad0, pad1, pad2;
};

layout(std430, binding = LRP_VIEW_BINDING) readonly buffer LrpView {
    uint lrp_channels;      // 1 (grey) or 2 (palette: I, v)
    uint lrp_outputs;       // output channels: 1, or 3 for a palette
    uint lrp_colours;       // K; 0: no palette
    uint lrp_table_size;
    uint lrp_table_bits;
    uint lrp_seed;
    uint lrp_layer;         // 0 noise, 1 structure, 2 structure + shift, 3 all (lrp::Layer)
    uint lrp_turbulence;    // 1: lrp_channel[4] is n_T
    uint lrp_palette_at;    // K x 3 colours, K x 3 variations, K v_min, K v_max, K thresholds, K x 4 tables
    uint lrp_coordinate_tables;  // 1: the palette's coordinate goes through its tables
    uint lrp_shift_rank;    // the shift grid's lattice rank (eq. M12): 0 or 2
    uint lrp_shift_share_count;  // a row's random share of a cell: this many steps
    float lrp_bin_width;
    float lrp_sigma;        // turbulence
    float lrp_fp_x;         // the footprint (eq. M17); 0, 0: none
    float lrp_fp_y;
    float lrp_width;        // the period of n_R: the example's size (whole texels)
    float lrp_height;
    // The shift grid (eval/structure_value.h ShiftFrame): the fades' reciprocals and the copies'
    // correlations (M12b); the cells, the rows' origin, shear and share step, the read-centre
    // ranges and the lattice vectors, each a multiple of 2^-8 texel below 2^15 (exact in float:
    // pack_gpu_view() checks it); the inverse of the lattice's matrix as (hi, lo) pairs.
    float lrp_shift_inverse_fade_x, lrp_shift_inverse_fade_y;
    float lrp_shift_correlation_x, lrp_shift_correlation_y;
    float lrp_shift_cell_x, lrp_shift_cell_y, lrp_shift_origin_x, lrp_shift_origin_y, lrp_shift_shear, lrp_shift_share_step;
    float lrp_shift_lo_x, lrp_shift_span_x, lrp_shift_lo_y, lrp_shift_span_y;
    float lrp_shift_ax, lrp_shift_ay, lrp_shift_bx, lrp_shift_by;
    float lrp_shift_inverse[8];
    LrpChannel lrp_channel[5];  // 0 .. channels - 1, and 4: the turbulence's n_T
};

layout(std430, binding = LRP_DATA_BINDING) readonly buffer LrpData {
    float lrp_data[];
};

// ---- What the shared code needs of GLSL (mirror/lrp_shared.h)

#define LRP_UINT uint
#define LRP_SRL(x, n) ((x) >> (n))
#define LRP_AS_UINT(i) uint(i)
#define LRP_OUT out
#define LRP_PRECISE precise
#define LRP_TRUNC(a) trunc(a)
#define LRP_EXP_NEG(e) lrp_exp_neg(e)
#define LRP_TABLE_PARAM
#define LRP_TABLE_ARG
#define LRP_TABLE(i) lrp_data[i]

// mirrors: exp_neg (eval/palette_math.h): exp(-e) for e >= 0, 0 above 80 (2^-n times a degree-8
// series); GLSL alone has the bit cast it needs (OSL calls exp)
float lrp_exp_neg(float e) {
    precise float y = (e < LRP_EXP_NEG_LIMIT ? e : LRP_EXP_NEG_LIMIT) * LRP_LOG2E;
    float n = roundEven(y);
    precise float x = (n - y) * LRP_LN2;
    precise float p = 1.0 / 40320.0;
    p = p * x + 1.0 / 5040.0;
    p = p * x + 1.0 / 720.0;
    p = p * x + 1.0 / 120.0;
    p = p * x + 1.0 / 24.0;
    p = p * x + 1.0 / 6.0;
    p = p * x + 0.5;
    p = p * x + 1.0;
    p = p * x + 1.0;
    float scale = uintBitsToFloat(uint(127 - int(n)) << 23u);
    return e < LRP_EXP_NEG_LIMIT ? p * scale : 0.0;
}

#include "lrp_shared.h"

// ---- Positions in two floats (docs/glsl.md, "Positions")

// A position is vec2(hi, lo), the value hi + lo with |lo| at most half an ulp of hi: 48 bits,
// where the C++ holds 53 in a double. The sums and products below are the error-free
// transformations (Knuth's two-sum, Dekker's product with Veltkamp's split), `precise` so that
// no compiler fuses or reorders them: every quantity a shift decision compares (multiples of 2^-8
// texel below 2^24 texels) is exact in them, as in double, and a cell's offset is found to 2^-46
// of the position. Only the CPU may hold a double; a mirror never needs one.
// shader-only: a + b exactly, as (sum, its rounding error).
vec2 lrp_two_sum(float a, float b) {
    precise float s = a + b;
    precise float v = s - a;
    precise float e = (a - (s - v)) + (b - v);
    return vec2(s, e);
}
// shader-only: a + b exactly where |a| >= |b|.
vec2 lrp_fast_two_sum(float a, float b) {
    precise float s = a + b;
    precise float e = b - (s - a);
    return vec2(s, e);
}
// shader-only: a as two halves of 12 bits, whose products are exact.
vec2 lrp_split(float a) {
    precise float c = 4097.0 * a;
    precise float h = c - (c - a);
    precise float l = a - h;
    return vec2(h, l);
}
// shader-only: a b exactly, as (product, its rounding error).
vec2 lrp_two_product(float a, float b) {
    precise float p = a * b;
    vec2 x = lrp_split(a), y = lrp_split(b);
    precise float e = ((x.x * y.x - p) + x.x * y.y + x.y * y.x) + x.y * y.y;
    return vec2(p, e);
}
// shader-only: the sum of two positions.
vec2 lrp_add(vec2 a, vec2 b) {
    vec2 s = lrp_two_sum(a.x, b.x);
    precise float e = s.y + (a.y + b.y);
    return lrp_fast_two_sum(s.x, e);
}
// shader-only: the difference of two positions.
vec2 lrp_sub(vec2 a, vec2 b) { return lrp_add(a, -b); }
// shader-only: a position times a float.
vec2 lrp_mul(vec2 a, float b) {
    vec2 p = lrp_two_product(a.x, b);
    precise float e = p.y + a.y * b;
    return lrp_fast_two_sum(p.x, e);
}
// shader-only: the product of two positions.
vec2 lrp_mul2(vec2 a, vec2 b) {
    vec2 p = lrp_two_product(a.x, b.x);
    precise float e = p.y + (a.x * b.y + a.y * b.x);
    return lrp_fast_two_sum(p.x, e);
}
// shader-only: a / b, a first quotient, then its remainder's (GLSL's division need not round
// correctly; the correction makes up for it).
vec2 lrp_div(vec2 a, float b) {
    float q = a.x / b;
    vec2 r = lrp_sub(a, lrp_two_product(q, b));
    float c = (r.x + r.y) / b;
    return lrp_fast_two_sum(q, c);
}
// mirrors: floor_exact (eval/grid.h)
vec2 lrp_floor2(vec2 a) {
    float h = floor(a.x);
    float l = h == a.x ? floor(a.y) : 0.0;  // lo moves the floor only where hi is whole
    return lrp_fast_two_sum(h, l);
}
// shader-only: a whole position (|a| < 2^31) as an int.
int lrp_int(vec2 a) { return int(a.x) + int(a.y); }
// shader-only: a position rounded to one float (for differences that are small).
float lrp_float(vec2 a) { return a.x + a.y; }
// shader-only: a position from an integer texel and an offset from it (|i| < 2^31, any offset).
vec2 lrp_position(int i, float offset) {
    float h = float(i);  // rounded above 2^24; the rest is exact
    return lrp_add(vec2(h, float(i - int(h))), vec2(offset, 0.0));
}

// ---- Grids (eval/grid.h; eq. M1)

// mirrors: grid_point (eval/grid.h)
void lrp_grid_point(vec2 x, float side, out int k, out float t) {
    vec2 u = lrp_add(lrp_div(x, side), vec2(-0.5, 0.0));
    vec2 f = lrp_floor2(u);
    k = lrp_int(f);
    t = lrp_float(lrp_sub(u, f));
}

// ---- Random-phase noise (eval/random_phase.cpp, eq. 1; M17 under a footprint)

// mirrors: stratum_value (eval/random_phase.cpp)
float lrp_stratum(uint c, uint s, uint stream, vec2 x, vec2 y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    uint at = ch.strata_at + 4u * s;
    float delta = lrp_data[at];
    uint first = uint(lrp_data[at + 1u]), count = uint(lrp_data[at + 2u]);
    int kx, ky;
    float tx, ty;
    lrp_grid_point(x, delta, kx, tx);
    lrp_grid_point(y, delta, ky, ty);
    float wx[2], wy[2], dwx[2], dwy[2];
    lrp_window_pair(tx, wx[0], wx[1], dwx[0], dwx[1]);
    lrp_window_pair(ty, wy[0], wy[1], dwy[0], dwy[1]);
    float inv = 1.0 / delta;
    for (int i = 0; i < 2; ++i) {
        dwx[i] *= inv;
        dwy[i] *= inv;
    }
    uint base = lrp_key_base(lrp_seed, stream);
    uint shift = 32u - lrp_table_bits;
    float sum = 0.0, sum_x = 0.0, sum_y = 0.0;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            uint key = lrp_key(base, kx + a, ky + b);
            precise float dx = (tx - float(a)) * delta, dy = (ty - float(b)) * delta;
            float local = 0.0, local_x = 0.0, local_y = 0.0;
            for (uint j = 0u; j < count; ++j) {
                uint k = first + j;
                uint h1 = lrp_cosine_hash(key, j), h2 = lrp_hash(h1);
                uint e = shift < 32u ? h1 >> shift : 0u;
                uint fa = ch.frequency_at + (k * lrp_table_size + e) * 2u;
                float h = ch.attenuation_at != 0u ? lrp_data[ch.attenuation_at + k * lrp_table_size + e] : 1.0;
                if (h == 0.0) continue;
                precise float fx = lrp_data[fa] + (lrp_unit_low(h1) - 0.5) * lrp_bin_width;
                precise float fy = lrp_data[fa + 1u] + (lrp_unit_low(h2) - 0.5) * lrp_bin_width;
                precise float arg = fx * dx + fy * dy + lrp_unit_high(h2);
                precise float amp = lrp_data[ch.amplitude_at + k] * h;
                local += amp * lrp_cos_cycles(arg);
                if (grad) {
                    precise float slope = LRP_TWO_PI * amp * lrp_sin_cycles(arg);
                    local_x -= fx * slope;
                    local_y -= fy * slope;
                }
            }
            sum += wx[a] * wy[b] * local;
            if (grad) {
                sum_x += dwx[a] * wy[b] * local + wx[a] * wy[b] * local_x;
                sum_y += wx[a] * dwy[b] * local + wx[a] * wy[b] * local_y;
            }
        }
    g = vec2(sum_x, sum_y);
    return sum;
}

// mirrors: random_phase_value (eval/random_phase.cpp): channel c (streams of `stream_channel`),
// the strata not skipped
float lrp_random_phase(uint c, uint stream_channel, vec2 x, vec2 y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    float sum = 0.0;
    g = vec2(0.0);
    for (uint s = 0u; s < ch.strata; ++s) {
        uint bit = s < 32u ? (ch.skipped_lo >> s) & 1u : (ch.skipped_hi >> (s - 32u)) & 1u;
        if (bit != 0u) continue;
        vec2 gs;
        sum += lrp_stratum(c, s, stream_channel * LRP_STRATA_PER_CHANNEL + s, x, y, grad, gs);
        g += gs;
    }
    return sum;
}

// ---- The structure (eval/structure_value.cpp, eval/structure_table.cpp; eqs. M11, M12, M19)

// mirrors: table_taps (eval/structure_table.cpp): the 4 samples around x of a periodic axis of n
// samples over `period` (whole texels; `ratio` = n / period as the C++'s double, in two floats),
// their Catmull-Rom weights and slopes. x is taken modulo the period first (exact), then scaled:
// the C++ scales, then wraps; the same fraction.
void lrp_taps(vec2 x, uint n, float period, vec2 ratio, out int index[4], out float w[4], out float dw[4]) {
    float dn = float(n);
    vec2 wrapped = lrp_sub(x, lrp_mul(lrp_floor2(lrp_div(x, period)), period));
    vec2 u = lrp_mul2(lrp_add(wrapped, vec2(-0.5, 0.0)), ratio);
    if (u.x < 0.0) u = lrp_add(u, vec2(dn, 0.0));
    else if (u.x >= dn) u = lrp_sub(u, vec2(dn, 0.0));
    vec2 fu = lrp_floor2(u);
    lrp_catmull_rom(lrp_float(lrp_sub(u, fu)), dn / period, w, dw);
    int first = lrp_int(fu) - 1;
    if (first < 0) first += int(n);
    for (int a = 0; a < 4; ++a) index[a] = first + a < int(n) ? first + a : first + a - int(n);
}

// mirrors: table_sum (eval/structure_table.h)
float lrp_table_sum(LrpChannel ch, int ix[4], float wx[4], int iy[4], float wy[4]) {
    precise float sum = 0.0;
    for (int b = 0; b < 4; ++b) {
        uint row = ch.table_at + uint(iy[b]) * ch.table_nx;
        precise float across = 0.0;
        for (int a = 0; a < 4; ++a) across += wx[a] * lrp_data[row + uint(ix[a])];
        sum += wy[b] * across;
    }
    return sum;
}

// mirrors: structure_table_value (eval/structure_table.cpp)
float lrp_structure_value(uint c, vec2 x, vec2 y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    int ix[4], iy[4];
    float wx[4], wy[4], dwx[4], dwy[4];
    lrp_taps(x, ch.table_nx, lrp_width, vec2(ch.ratio_x_hi, ch.ratio_x_lo), ix, wx, dwx);
    lrp_taps(y, ch.table_ny, lrp_height, vec2(ch.ratio_y_hi, ch.ratio_y_lo), iy, wy, dwy);
    g = grad ? vec2(lrp_table_sum(ch, ix, dwx, iy, wy), lrp_table_sum(ch, ix, wx, iy, dwy)) : vec2(0.0);
    return lrp_table_sum(ch, ix, wx, iy, wy);
}

// The shift decisions (eq. M12): a row's stagger; a cell's read centre in the example, snapped
// to the lattice (of the nearest point and its neighbours, the one least out of range, then
// nearest the drawn centre), then to whole texels. Every compared value is a multiple of 2^-8
// texel, exact in two floats as in double; those that stay small (a read centre, a gap) are
// compared as floats.

// mirrors: round_half_up (eval/structure_value.cpp)
vec2 lrp_round_half_up(vec2 v) { return lrp_floor2(lrp_add(v, vec2(0.5, 0.0))); }

// mirrors: shift_row_offset (eval/structure_value.cpp): shear * row modulo the cell, exactly, plus
// the row's random share (small: a float)
float lrp_shift_row_offset(int row) {
    uint k = lrp_hash(lrp_key(lrp_key_base(lrp_seed, LRP_STAGGER_STREAM), 0, row)) >> (32u - LRP_STAGGER_BITS);
    vec2 sheared = lrp_two_product(lrp_shift_shear, float(row));
    sheared = lrp_sub(sheared, lrp_mul(lrp_floor2(lrp_div(sheared, lrp_shift_cell_x)), lrp_shift_cell_x));
    float s = lrp_float(sheared);
    if (s < 0.0) s += lrp_shift_cell_x;
    else if (s >= lrp_shift_cell_x) s -= lrp_shift_cell_x;
    precise float offset = lrp_shift_origin_x + s + lrp_shift_share_step * float((k * lrp_shift_share_count) >> LRP_STAGGER_BITS);
    return offset;
}
// mirrors: outside (eval/structure_value.cpp)
float lrp_outside(float o, float lo, float span) {
    return span < 0.0 ? 0.0 : max(0.0, lo - o) + max(0.0, o - (lo + span));
}
// mirrors: read_centre (eval/structure_value.cpp)
float lrp_read_centre(uint h, float lo, float span, float period) {
    uint k = h >> (32u - LRP_READ_CENTRE_BITS);
    return span >= 0.0 ? lo + float((uint(span) * k) >> LRP_READ_CENTRE_BITS)
                       : float((uint(period) * k) >> LRP_READ_CENTRE_BITS);
}
// mirrors: shift_displacement (eval/structure_value.cpp): whole texels, exact
void lrp_shift_displacement(int col, int row, float stagger, out vec2 dx, out vec2 dy) {
    uint h1 = lrp_hash(lrp_key(lrp_key_base(lrp_seed, LRP_SHIFT_STREAM), col, row)), h2 = lrp_hash(h1);
    float ox = lrp_read_centre(h1, lrp_shift_lo_x, lrp_shift_span_x, lrp_width);
    float oy = lrp_read_centre(h2, lrp_shift_lo_y, lrp_shift_span_y, lrp_height);
    vec2 cx = lrp_add(lrp_two_product(float(col) + 0.5, lrp_shift_cell_x), vec2(stagger, 0.0));
    vec2 cy = lrp_add(vec2(lrp_shift_origin_y, 0.0), lrp_two_product(float(row) + 0.5, lrp_shift_cell_y));
    dx = lrp_sub(vec2(ox, 0.0), cx);
    dy = lrp_sub(vec2(oy, 0.0), cy);
    if (lrp_shift_rank > 0u) {
        vec2 i0 = vec2(lrp_shift_inverse[0], lrp_shift_inverse[1]), i1 = vec2(lrp_shift_inverse[2], lrp_shift_inverse[3]);
        vec2 i2 = vec2(lrp_shift_inverse[4], lrp_shift_inverse[5]), i3 = vec2(lrp_shift_inverse[6], lrp_shift_inverse[7]);
        float p = lrp_float(lrp_round_half_up(lrp_add(lrp_mul2(i0, dx), lrp_mul2(i1, dy))));
        float q = lrp_float(lrp_round_half_up(lrp_add(lrp_mul2(i2, dx), lrp_mul2(i3, dy))));
        // The nearest lattice point t0 = p a + q b, in two floats; the candidates are t0 plus
        // whole steps of a and b, and what they compare (the read centre C + t, the gap t - d)
        // is small: floats, each exact as the C++'s double.
        vec2 t0x = lrp_add(lrp_two_product(p, lrp_shift_ax), lrp_two_product(q, lrp_shift_bx));
        vec2 t0y = lrp_add(lrp_two_product(p, lrp_shift_ay), lrp_two_product(q, lrp_shift_by));
        float base_x = lrp_float(lrp_add(cx, t0x)), base_y = lrp_float(lrp_add(cy, t0y));
        float off_x = lrp_float(lrp_sub(t0x, dx)), off_y = lrp_float(lrp_sub(t0y, dy));
        const int steps_i[9] = int[9](0, 1, -1, 0, 0, 1, -1, 1, -1);
        const int steps_j[9] = int[9](0, 0, 0, 1, -1, 1, -1, -1, 1);
        float best_out = 0.0, best_gap = 0.0, best_x = 0.0, best_y = 0.0;
        for (int s = 0; s < 9; ++s) {
            precise float sx = float(steps_i[s]) * lrp_shift_ax + float(steps_j[s]) * lrp_shift_bx;
            precise float sy = float(steps_i[s]) * lrp_shift_ay + float(steps_j[s]) * lrp_shift_by;
            precise float e = lrp_outside(base_x + sx, lrp_shift_lo_x, lrp_shift_span_x) +
                              lrp_outside(base_y + sy, lrp_shift_lo_y, lrp_shift_span_y);
            precise float gap = max(abs(off_x + sx), abs(off_y + sy));
            if (s == 0 || e < best_out || (e == best_out && gap < best_gap)) {
                best_out = e;
                best_gap = gap;
                best_x = sx;
                best_y = sy;
            }
        }
        dx = lrp_add(t0x, vec2(best_x, 0.0));
        dy = lrp_add(t0y, vec2(best_y, 0.0));
    }
    dx = lrp_round_half_up(dx);
    dy = lrp_round_half_up(dy);
}

// mirrors: shifted_structure_value (eval/structure_value.cpp): rows of cells, each row
// staggered, each cell showing the raster displaced into the example (M12), cross-faded over
// the grid's fade bands (shift_cells)
float lrp_structure_shifted(uint c, vec2 x, vec2 y, bool grad, out vec2 g) {
    g = vec2(0.0);
    int row;
    float ty;
    lrp_grid_point(lrp_sub(y, vec2(lrp_shift_origin_y, 0.0)), lrp_shift_cell_y, row, ty);
    float per_y = 1.0 / lrp_shift_cell_y, per_x = 1.0 / lrp_shift_cell_x;
    float wy[2], dwy[2];
    lrp_shift_window_pair(ty, lrp_shift_inverse_fade_y, lrp_shift_correlation_y, wy[0], wy[1], dwy[0], dwy[1]);
    float sum = 0.0;
    for (int b = 0; b < 2; ++b) {
        if (wy[b] == 0.0) continue;
        float dy_b = dwy[b] * per_y;
        int r = row + b;
        float stagger = lrp_shift_row_offset(r);
        int col;
        float tx;
        lrp_grid_point(lrp_sub(x, vec2(stagger, 0.0)), lrp_shift_cell_x, col, tx);
        float wx[2], dwx[2];
        lrp_shift_window_pair(tx, lrp_shift_inverse_fade_x, lrp_shift_correlation_x, wx[0], wx[1], dwx[0], dwx[1]);
        for (int a = 0; a < 2; ++a) {
            if (wx[a] == 0.0) continue;
            vec2 dx, dy;
            lrp_shift_displacement(col + a, r, stagger, dx, dy);
            vec2 gs;
            float s = lrp_structure_value(c, lrp_add(x, dx), lrp_add(y, dy), grad, gs);
            float weight = wx[a] * wy[b];
            sum += weight * s;
            if (grad) g += vec2(dwx[a] * per_x * wy[b] * s, wx[a] * dy_b * s) + weight * gs;
        }
    }
    return sum;
}

// ---- A channel (eval/evaluate.cpp evaluate_channel, eval/turbulence.cpp)

// mirrors: turbulence_offset (eval/turbulence.cpp): sigma times n_T, exact as the C++'s double
void lrp_turbulence_offset(vec2 x, vec2 y, bool grad, out vec2 ox, out vec2 oy, out vec4 jac) {
    ox = vec2(0.0);
    oy = vec2(0.0);
    jac = vec4(0.0);
    if (!(lrp_sigma > 0.0) || lrp_turbulence == 0u) return;
    vec2 g1, g2;
    ox = lrp_two_product(lrp_sigma, lrp_random_phase(4u, LRP_TURBULENCE_X, x, y, grad, g1));
    oy = lrp_two_product(lrp_sigma, lrp_random_phase(4u, LRP_TURBULENCE_Y, x, y, grad, g2));
    if (grad) jac = lrp_sigma * vec4(g1, g2);
}

// mirrors: evaluate_channel (eval/evaluate.cpp)
float lrp_channel_value(uint c, vec2 x, vec2 y, vec2 ox, vec2 oy, vec4 jac, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    float value = ch.mean;
    g = vec2(0.0);
    if (lrp_layer == 0u || lrp_layer == 3u) {
        vec2 gn;
        value += lrp_random_phase(c, c, x, y, grad, gn);
        g += gn;
    }
    if (lrp_layer != 0u && ch.structure != 0u) {
        vec2 gs;
        vec2 qx = lrp_add(x, ox), qy = lrp_add(y, oy);
        float s = lrp_layer == 1u ? lrp_structure_value(c, qx, qy, grad, gs) : lrp_structure_shifted(c, qx, qy, grad, gs);
        value += s;
        if (grad) g += vec2(gs.x * (1.0 + jac.x) + gs.y * jac.z, gs.x * jac.y + gs.y * (1.0 + jac.w));
    }
    return value;
}

// ---- The palette (eval/palette_math.h, eval/palette_eval.cpp; eqs. M16, M18)

// mirrors: palette_coordinate (eval/palette_math.h): colour k's coordinate: its table at v (eq.
// M22/M23, already the expectation under a footprint), else v clamped (eq. M16), or under a
// variance the clamp's expectation (eq. M18, expected_colour_term)
float lrp_coordinate(uint k, float v, float sd_v, bool expected) {
    uint p = lrp_palette_at, K = lrp_colours;
    float lo = lrp_data[p + 6u * K + k], hi = lrp_data[p + 7u * K + k];
    if (lrp_coordinate_tables != 0u) {
        uint d = p + 9u * K + 4u * k;
        float slope;
        return lrp_table_value(LRP_TABLE_ARG int(lrp_data[d]), int(lrp_data[d + 1u]), lrp_data[d + 2u], lrp_data[d + 3u], v, slope);
    }
    if (!expected) return min(max(v, lo), hi);
    float inv = 1.0 / sd_v;
    float ca, pa, cb, pb;
    lrp_normal_cdf_pdf((lo - v) * inv, ca, pa);
    lrp_normal_cdf_pdf((hi - v) * inv, cb, pb);
    precise float e = lo * ca + hi * (1.0 - cb) + v * (cb - ca) + sd_v * (pa - pb);
    return e;
}

// mirrors: palette_colour (eval/palette_eval.cpp): D_k + c V_k
vec3 lrp_palette_colour(uint k, float c) {
    uint p = lrp_palette_at, K = lrp_colours;
    vec3 d = vec3(lrp_data[p + 3u * k], lrp_data[p + 3u * k + 1u], lrp_data[p + 3u * k + 2u]);
    vec3 v = vec3(lrp_data[p + 3u * K + 3u * k], lrp_data[p + 3u * K + 3u * k + 1u], lrp_data[p + 3u * K + 3u * k + 2u]);
    precise vec3 rgb = d + c * v;
    return rgb;
}

// mirrors: expected_palette_colour (eval/palette_eval.cpp)
vec3 lrp_expected_colour(float i, float v, float var_i, float var_v) {
    uint p = lrp_palette_at, K = lrp_colours;
    if (!(var_i > 0.0) && !(var_v > 0.0)) {
        uint k = 0u;
        while (k + 1u < K && i > lrp_data[p + 8u * K + k]) ++k;
        return lrp_palette_colour(k, lrp_coordinate(k, v, 0.0, false));
    }
    float sd_i = sqrt(max(var_i, 1e-30)), sd_v = sqrt(max(var_v, 1e-30));
    float inv_sd_i = 1.0 / sd_i;
    float below = 0.0;
    vec3 acc = vec3(0.0);
    for (uint k = 0u; k < K; ++k) {
        bool last = k + 1u == K;
        float t = last ? 0.0 : lrp_data[p + 8u * K + k];
        float upto, unused;
        lrp_normal_cdf_pdf((t - i) * inv_sd_i, upto, unused);
        upto = last ? 1.0 : upto;
        float gain = upto - below, share = gain > 0.0 ? gain : 0.0;
        below = upto > below ? upto : below;
        acc += share * lrp_palette_colour(k, lrp_coordinate(k, v, sd_v, true));
    }
    return acc;
}

// ---- The texture at (x, y) (eval/evaluate.cpp evaluate)

// mirrors: evaluate (eval/evaluate.cpp): the output channels (a colour model's R, G, B; a grey
// one's value in .x), the height and its gradient per texture unit (with `grad`)
vec4 lrp_eval(vec2 x, vec2 y, bool grad, out float height, out vec2 gradient) {
    vec2 ox, oy;
    vec4 jac;
    lrp_turbulence_offset(x, y, grad, ox, oy, jac);
    vec2 g0;
    float v0 = lrp_channel_value(0u, x, y, ox, oy, jac, grad, g0);
    if (lrp_colours > 0u) {
        vec2 g1;
        float v1 = lrp_channel_value(1u, x, y, ox, oy, jac, false, g1);
        height = v0;
        gradient = g0;
        return vec4(lrp_expected_colour(v0, v1, lrp_channel[0].residual, lrp_channel[1].residual), 1.0);
    }
    LrpChannel ch = lrp_channel[0];
    float slope = 1.0, value = v0;
    if (ch.value_at != 0u)
        value = lrp_table_value(LRP_TABLE_ARG int(ch.value_at), int(ch.value_last), ch.value_z_lo, ch.value_inv_step, v0, slope);
    height = value;
    gradient = slope * g0;
    return vec4(value, 0.0, 0.0, 1.0);
}
