// SPDX-License-Identifier: BSD-3-Clause
// The GLSL mirror of the reference evaluator (src/eval/, docs/method.md; docs/glsl.md): the second
// of the two sanctioned copies of the evaluator (the other is osl/lrp_eval.h). Each function
// follows the C++ function its comment names, operation for operation where the result depends
// on it; tests pin the two together (glsl/gpu_engine_test.cpp). Include it after
// `#version 430` (or later) and the extension line below; it declares its two buffers:
//
//   binding LRP_VIEW_BINDING (default 0): LrpView, the model's and the view's constants (a
//       C++ GpuView, glsl/gpu_pack.h), std430
//   binding LRP_DATA_BINDING (default 1): LrpData, every table, floats, std430
//
// both filled by lrp::pack_gpu_view() (glsl/gpu_pack.h). Entry point: lrp_eval(x, y, out height,
// out gradient) -> vec4 (the output channels; a colour model's R, G, B), x and y in texture units
// as doubles (cells are found in double, as the C++ finds them, so the texture is right at any
// position), everything else in float. Integers hash as uint (wrapping, logical shifts); the
// cosine is this file's polynomial on a phase reduced in cycles (GLSL's trigonometric precision is
// undefined); `precise` keeps a multiply-add from being fused where the C++ rounds twice.

#ifndef LRP_VIEW_BINDING
#define LRP_VIEW_BINDING 0
#endif
#ifndef LRP_DATA_BINDING
#define LRP_DATA_BINDING 1
#endif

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
    float pad0, pad1, pad2, pad3, pad4, pad5, pad6;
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
    double lrp_width;       // the period of n_R: the example's size
    double lrp_height;
    // The shift grid (eval/structure_value.h ShiftFrame): the fades' reciprocals and the copies'
    // correlations (M12b), the cells, the rows' origin, shear and share step, the read-centre
    // ranges, the lattice vectors and the inverse of their matrix.
    float lrp_shift_inverse_fade_x, lrp_shift_inverse_fade_y;
    float lrp_shift_correlation_x, lrp_shift_correlation_y;
    double lrp_shift_cell_x, lrp_shift_cell_y, lrp_shift_origin_x, lrp_shift_origin_y, lrp_shift_shear, lrp_shift_share_step;
    double lrp_shift_lo_x, lrp_shift_span_x, lrp_shift_lo_y, lrp_shift_span_y;
    double lrp_shift_ax, lrp_shift_ay, lrp_shift_bx, lrp_shift_by;
    double lrp_shift_i0, lrp_shift_i1, lrp_shift_i2, lrp_shift_i3;
    LrpChannel lrp_channel[5];  // 0 .. channels - 1, and 4: the turbulence's n_T
};

layout(std430, binding = LRP_DATA_BINDING) readonly buffer LrpData {
    float lrp_data[];
};

const float LRP_PI = 3.14159265358979323846;
const float LRP_TWO_PI = 6.28318530717958647692;

// ---- Hashing (core/hash.h)

uint lrp_hash(uint v) {
    uint x = v;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}
float lrp_unit(uint h) { return float(h >> 8u) * (1.0 / 16777216.0); }
float lrp_unit_high(uint h) { return float(h >> 16u) * (1.0 / 65536.0); }
float lrp_unit_low(uint h) { return float(h & 0xffffu) * (1.0 / 65536.0); }
uint lrp_key_base(uint seed, uint stream) { return lrp_hash(lrp_hash(seed ^ 0x5bd1e995u) + stream); }
uint lrp_key(uint base, int cx, int cy) { return lrp_hash(lrp_hash(base ^ uint(cx)) + uint(cy) * 0x9e3779b9u); }

// ---- Trigonometry (core/trig.h), in cycles

// a in cycles: u = a minus its integer part (exact) is in (-1, 1), w = |u| in [0, 1), and with
// t = w - 1/2 (exact for w >= 1/4; within 3e-8 below), cos(2 pi a) = -cos(2 pi t) and
// sin(2 pi a) = -sign(u) sin(2 pi t), t in [-1/2, 1/2]: an even polynomial of degree 12 and an odd
// one of degree 13 in t (least squares on Chebyshev nodes; errors 1.1e-8 and 1.2e-9), no branch.
// Reducing the sine's own argument matters: sin(a) as cos(a - 1/4) would round a - 1/4 first.
float lrp_cos_cycles(float a) {
    precise float u = a - trunc(a);
    float w = abs(u);
    precise float t = w - 0.5;
    precise float s = t * t;
    precise float p = 6.5286133689065426;
    p = p * s - 25.967568453888838;
    p = p * s + 60.16762307740003;
    p = p * s - 85.450138612312159;
    p = p * s + 64.939117412054173;
    p = p * s - 19.739204498556937;
    p = p * s + 0.99999998905634946;
    return -p;
}
float lrp_sin_cycles(float a) {
    precise float u = a - trunc(a);
    float w = abs(u);
    precise float t = w - 0.5;
    precise float s = t * t;
    precise float p = 3.199319850782286;
    p = p * s - 14.868308506492342;
    p = p * s + 42.016071681222641;
    p = p * s - 76.701537113779239;
    p = p * s + 81.605023601514517;
    p = p * s - 41.341697037185568;
    p = p * s + 6.2831852724400239;
    precise float v = t * p;
    return u < 0.0 ? v : -v;
}

// ---- Grids and windows (eval/grid.h, core/window.h; eqs. M1, M2, M21)

// grid_point: in double, as the C++.
void lrp_grid_point(double x, double side, out int k, out float t) {
    double u = x / side - 0.5;
    double f = floor(u);
    k = int(f);
    t = float(u - f);
}

// window_pair_derivative.
void lrp_window_pair(float t, out float near, out float far, out float dnear, out float dfar) {
    float c = lrp_cos_cycles(0.25 * t);
    precise float q = 0.25 * c * c;
    near = lrp_sin_cycles(q);
    far = lrp_cos_cycles(q);
    float dtheta = -0.25 * LRP_PI * LRP_PI * lrp_sin_cycles(0.5 * t);
    dnear = far * dtheta;
    dfar = -near * dtheta;
}

// shift_window_pair_derivative (M12, M12b).
void lrp_shift_window_pair(float t, float inverse, float rho, out float near, out float far, out float dnear,
                           out float dfar) {
    precise float s = (t - 0.5) * inverse + 0.5;
    if (s <= 0.0) {
        near = 1.0; far = 0.0; dnear = 0.0; dfar = 0.0;
    } else if (s >= 1.0) {
        near = 0.0; far = 1.0; dnear = 0.0; dfar = 0.0;
    } else {
        lrp_window_pair(s, near, far, dnear, dfar);
        dnear *= inverse;
        dfar *= inverse;
        // shift_fade_gain.
        precise float m = 1.0 + 2.0 * rho * near * far;
        float k = 1.0 / sqrt(m);
        precise float dk = -rho * (dnear * far + near * dfar) * (k * k * k);
        dnear = dnear * k + near * dk;
        dfar = dfar * k + far * dk;
        near *= k;
        far *= k;
    }
}

double lrp_wrap(double x, double period) { return x - period * floor(x / period); }

// ---- Random-phase noise (eval/random_phase.cpp, eq. 1; M17 under a footprint)

float lrp_stratum(uint c, uint s, uint stream, double x, double y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    uint at = ch.strata_at + 4u * s;
    float delta = lrp_data[at];
    uint first = uint(lrp_data[at + 1u]), count = uint(lrp_data[at + 2u]);
    int kx, ky;
    float tx, ty;
    lrp_grid_point(x, double(delta), kx, tx);
    lrp_grid_point(y, double(delta), ky, ty);
    float wx[2], wy[2], dwx[2], dwy[2];
    lrp_window_pair(tx, wx[0], wx[1], dwx[0], dwx[1]);
    lrp_window_pair(ty, wy[0], wy[1], dwy[0], dwy[1]);
    float inv = float(1.0 / double(delta));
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
                uint h1 = lrp_hash(key + (j + 1u) * 0x85ebca6bu), h2 = lrp_hash(h1);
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

// random_phase_value: channel c (streams of `stream_channel`), the strata not skipped.
float lrp_random_phase(uint c, uint stream_channel, double x, double y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    float sum = 0.0;
    g = vec2(0.0);
    for (uint s = 0u; s < ch.strata; ++s) {
        uint bit = s < 32u ? (ch.skipped_lo >> s) & 1u : (ch.skipped_hi >> (s - 32u)) & 1u;
        if (bit != 0u) continue;
        vec2 gs;
        sum += lrp_stratum(c, s, stream_channel * 64u + s, x, y, grad, gs);
        g += gs;
    }
    return sum;
}

// ---- The structure (eval/structure_value.cpp, eval/structure_table.cpp; eqs. M11, M12, M19)

// table_taps (Catmull-Rom): the 4 samples around x of a periodic axis of n samples.
void lrp_taps(double x, uint n, double period, bool slopes, out int index[4], out float w[4], out float dw[4]) {
    double dn = double(n);
    double u = (x - 0.5) * (dn / period);
    u -= dn * floor(u * (1.0 / dn));
    u = u < 0.0 ? u + dn : (u >= dn ? u - dn : u);
    double fu = floor(u);
    precise float t = float(u - fu), t2 = t * t, t3 = t2 * t;
    precise float w0 = 0.5 * (-t3 + 2.0 * t2 - t), w1 = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    precise float w2 = 0.5 * (-3.0 * t3 + 4.0 * t2 + t), w3 = 0.5 * (t3 - t2);
    w[0] = w0, w[1] = w1, w[2] = w2, w[3] = w3;
    float du = float(dn / period);
    precise float d0 = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0) * du, d1 = 0.5 * (9.0 * t2 - 10.0 * t) * du;
    precise float d2 = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0) * du, d3 = 0.5 * (3.0 * t2 - 2.0 * t) * du;
    dw[0] = slopes ? d0 : 0.0;
    dw[1] = slopes ? d1 : 0.0;
    dw[2] = slopes ? d2 : 0.0;
    dw[3] = slopes ? d3 : 0.0;
    int first = int(fu) - 1;
    if (first < 0) first += int(n);
    for (int a = 0; a < 4; ++a) index[a] = first + a < int(n) ? first + a : first + a - int(n);
}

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

float lrp_structure_value(uint c, double x, double y, bool grad, out vec2 g) {
    LrpChannel ch = lrp_channel[c];
    int ix[4], iy[4];
    float wx[4], wy[4], dwx[4], dwy[4];
    lrp_taps(x, ch.table_nx, lrp_width, grad, ix, wx, dwx);
    lrp_taps(y, ch.table_ny, lrp_height, grad, iy, wy, dwy);
    g = grad ? vec2(lrp_table_sum(ch, ix, dwx, iy, wy), lrp_table_sum(ch, ix, wx, iy, dwy)) : vec2(0.0);
    return lrp_table_sum(ch, ix, wx, iy, wy);
}

// shift_row_offset, shift_displacement (eq. M12): a row's stagger; a cell's read centre in the
// example, snapped to the lattice (of the nearest point and its neighbours, the one least out of
// range, then nearest the drawn centre), then to whole texels. Every compared value is a
// multiple of 2^-8 texel, exact in float as in double.
double lrp_round_half_up(double v) { return floor(v + 0.5); }
double lrp_shift_row_offset(int row) {
    uint k = lrp_hash(lrp_key(lrp_key_base(lrp_seed, 0x40000001u), 0, row)) >> 20u;
    double sheared = lrp_shift_shear * double(row);
    sheared -= lrp_shift_cell_x * floor(sheared / lrp_shift_cell_x);
    if (sheared < 0.0) sheared += lrp_shift_cell_x;
    else if (sheared >= lrp_shift_cell_x) sheared -= lrp_shift_cell_x;
    return lrp_shift_origin_x + sheared + lrp_shift_share_step * double((k * lrp_shift_share_count) >> 12u);
}
double lrp_outside(double o, double lo, double span) {
    return span < 0.0 ? 0.0 : max(0.0, lo - o) + max(0.0, o - (lo + span));
}
double lrp_read_centre(uint h, double lo, double span, double period) {
    uint k = h >> 21u;
    return span >= 0.0 ? lo + double((uint(span) * k) >> 11u) : double((uint(period) * k) >> 11u);
}
void lrp_shift_displacement(int col, int row, double stagger, out double dx, out double dy) {
    uint h1 = lrp_hash(lrp_key(lrp_key_base(lrp_seed, 0x40000000u), col, row)), h2 = lrp_hash(h1);
    double ox = lrp_read_centre(h1, lrp_shift_lo_x, lrp_shift_span_x, lrp_width);
    double oy = lrp_read_centre(h2, lrp_shift_lo_y, lrp_shift_span_y, lrp_height);
    double cx = (double(col) + 0.5) * lrp_shift_cell_x + stagger, cy = lrp_shift_origin_y + (double(row) + 0.5) * lrp_shift_cell_y;
    dx = ox - cx;
    dy = oy - cy;
    if (lrp_shift_rank > 0u) {
        double p = lrp_round_half_up(lrp_shift_i0 * dx + lrp_shift_i1 * dy);
        double q = lrp_round_half_up(lrp_shift_i2 * dx + lrp_shift_i3 * dy);
        const int steps_i[9] = int[9](0, 1, -1, 0, 0, 1, -1, 1, -1);
        const int steps_j[9] = int[9](0, 0, 0, 1, -1, 1, -1, -1, 1);
        double best_out = 0.0, best_gap = 0.0, bx = 0.0, by = 0.0;
        for (int s = 0; s < 9; ++s) {
            double i = p + double(steps_i[s]), j = q + double(steps_j[s]);
            double tx = i * lrp_shift_ax + j * lrp_shift_bx, ty = i * lrp_shift_ay + j * lrp_shift_by;
            double e = lrp_outside(cx + tx, lrp_shift_lo_x, lrp_shift_span_x) +
                       lrp_outside(cy + ty, lrp_shift_lo_y, lrp_shift_span_y);
            double gap = max(abs(tx - dx), abs(ty - dy));
            if (s == 0 || e < best_out || (e == best_out && gap < best_gap)) {
                best_out = e;
                best_gap = gap;
                bx = tx;
                by = ty;
            }
        }
        dx = bx;
        dy = by;
    }
    dx = lrp_round_half_up(dx);
    dy = lrp_round_half_up(dy);
}

// shifted_structure_value: rows of cells, each row staggered, each cell showing the raster
// displaced into the example (M12), cross-faded over the grid's fade bands.
float lrp_structure_shifted(uint c, double x, double y, bool grad, out vec2 g) {
    g = vec2(0.0);
    int row;
    float ty;
    lrp_grid_point(y - lrp_shift_origin_y, lrp_shift_cell_y, row, ty);
    float per_y = float(1.0 / lrp_shift_cell_y), per_x = float(1.0 / lrp_shift_cell_x);
    float wy[2], dwy[2];
    lrp_shift_window_pair(ty, lrp_shift_inverse_fade_y, lrp_shift_correlation_y, wy[0], wy[1], dwy[0], dwy[1]);
    float sum = 0.0;
    for (int b = 0; b < 2; ++b) {
        if (wy[b] == 0.0) continue;
        float dy_b = dwy[b] * per_y;
        int r = row + b;
        double stagger = lrp_shift_row_offset(r);
        int col;
        float tx;
        lrp_grid_point(x - stagger, lrp_shift_cell_x, col, tx);
        float wx[2], dwx[2];
        lrp_shift_window_pair(tx, lrp_shift_inverse_fade_x, lrp_shift_correlation_x, wx[0], wx[1], dwx[0], dwx[1]);
        for (int a = 0; a < 2; ++a) {
            if (wx[a] == 0.0) continue;
            double dx, dy;
            lrp_shift_displacement(col + a, r, stagger, dx, dy);
            vec2 gs;
            float s = lrp_structure_value(c, x + dx, y + dy, grad, gs);
            float weight = wx[a] * wy[b];
            sum += weight * s;
            if (grad) g += vec2(dwx[a] * per_x * wy[b] * s, wx[a] * dy_b * s) + weight * gs;
        }
    }
    return sum;
}

// ---- A channel (eval/evaluate.cpp evaluate_channel, eval/turbulence.cpp)

void lrp_turbulence_offset(double x, double y, bool grad, out double ox, out double oy, out vec4 jac) {
    ox = 0.0;
    oy = 0.0;
    jac = vec4(0.0);
    if (!(lrp_sigma > 0.0) || lrp_turbulence == 0u) return;
    vec2 g1, g2;
    ox = double(lrp_sigma) * double(lrp_random_phase(4u, 16u, x, y, grad, g1));
    oy = double(lrp_sigma) * double(lrp_random_phase(4u, 17u, x, y, grad, g2));
    if (grad) jac = lrp_sigma * vec4(g1, g2);
}

float lrp_channel_value(uint c, double x, double y, double ox, double oy, vec4 jac, bool grad, out vec2 g) {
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
        float s = lrp_layer == 1u ? lrp_structure_value(c, x + ox, y + oy, grad, gs)
                                  : lrp_structure_shifted(c, x + ox, y + oy, grad, gs);
        value += s;
        if (grad) g += vec2(gs.x * (1.0 + jac.x) + gs.y * jac.z, gs.x * jac.y + gs.y * (1.0 + jac.w));
    }
    return value;
}

// ---- Value tables (eval/value_table.h, eq. M22)

float lrp_knot_slope(float dl, float dr) {
    precise float p = dl * dr, s = dl + dr;
    precise float h = 2.0 * p / (s > 0.0 ? s : 1.0);
    return p > 0.0 ? h : 0.0;
}

float lrp_table_value(uint at, int last, float z_lo, float inv_step, float z, out float slope) {
    precise float u = (z - z_lo) * inv_step;
    float top = float(last);
    bool inside = u > 0.0 && u < top;
    u = u > 0.0 ? u : 0.0;
    u = u < top ? u : top;
    int i = int(u);
    i = i < last - 1 ? i : last - 1;
    int below = i > 0 ? i - 1 : 0, above = i + 2 < last ? i + 2 : last;
    precise float f = u - float(i);
    float y0 = lrp_data[at + uint(i)], y1 = lrp_data[at + uint(i) + 1u];
    precise float d = y1 - y0, dl = y0 - lrp_data[at + uint(below)], dr = lrp_data[at + uint(above)] - y1;
    float m0 = i > 0 ? lrp_knot_slope(dl, d) : 0.0, m1 = i + 1 < last ? lrp_knot_slope(d, dr) : 0.0;
    precise float f2 = f * f, f3 = f2 * f;
    precise float du = d * (6.0 * f - 6.0 * f2) + m0 * (3.0 * f2 - 4.0 * f + 1.0) + m1 * (3.0 * f2 - 2.0 * f);
    slope = inside ? du * inv_step : 0.0;
    precise float v = y0 + d * (3.0 * f2 - 2.0 * f3) + m0 * (f3 - 2.0 * f2 + f) + m1 * (f3 - f2);
    return v;
}

// ---- The palette (eval/palette_math.h, eval/palette_eval.cpp; eqs. M16, M18)

// exp_neg: exp(-e) for e >= 0, 0 above 80 (2^-n times a degree-8 series).
float lrp_exp_neg(float e) {
    precise float y = (e < 80.0 ? e : 80.0) * 1.44269504088896341;
    float n = roundEven(y);
    precise float x = (n - y) * 0.69314718055994531;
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
    return e < 80.0 ? p * scale : 0.0;
}

void lrp_normal_cdf_pdf(float z, out float cdf, out float pdf) {
    float g = lrp_exp_neg(0.5 * z * z);
    precise float t = 1.0 / (1.0 + 0.3275911 * 0.70710678118654752 * abs(z));
    precise float poly =
        t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    precise float tail = 0.5 * poly * g;
    cdf = z >= 0.0 ? 1.0 - tail : tail;
    pdf = 0.39894228040143268 * g;
}

// Colour k's coordinate: its table at v (eq. M22/M23, already the expectation under a footprint),
// else v clamped (eq. M16), or under a variance the clamp's expectation (eq. M18).
float lrp_coordinate(uint k, float v, float sd_v, bool expected) {
    uint p = lrp_palette_at, K = lrp_colours;
    float lo = lrp_data[p + 6u * K + k], hi = lrp_data[p + 7u * K + k];
    if (lrp_coordinate_tables != 0u) {
        uint d = p + 9u * K + 4u * k;
        float slope;
        return lrp_table_value(uint(lrp_data[d]), int(lrp_data[d + 1u]), lrp_data[d + 2u], lrp_data[d + 3u], v, slope);
    }
    if (!expected) return min(max(v, lo), hi);
    float inv = 1.0 / sd_v;
    float ca, pa, cb, pb;
    lrp_normal_cdf_pdf((lo - v) * inv, ca, pa);
    lrp_normal_cdf_pdf((hi - v) * inv, cb, pb);
    precise float e = lo * ca + hi * (1.0 - cb) + v * (cb - ca) + sd_v * (pa - pb);
    return e;
}

vec3 lrp_palette_colour(uint k, float c) {
    uint p = lrp_palette_at, K = lrp_colours;
    vec3 d = vec3(lrp_data[p + 3u * k], lrp_data[p + 3u * k + 1u], lrp_data[p + 3u * k + 2u]);
    vec3 v = vec3(lrp_data[p + 3u * K + 3u * k], lrp_data[p + 3u * K + 3u * k + 1u], lrp_data[p + 3u * K + 3u * k + 2u]);
    precise vec3 rgb = d + c * v;
    return rgb;
}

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

// The output channels (a colour model's R, G, B; a grey one's value in .x), the height and its
// gradient per texture unit (with `grad`).
vec4 lrp_eval(double x, double y, bool grad, out float height, out vec2 gradient) {
    double ox, oy;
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
    if (ch.value_at != 0u) value = lrp_table_value(ch.value_at, int(ch.value_last), ch.value_z_lo, ch.value_inv_step, v0, slope);
    height = value;
    gradient = slope * g0;
    return vec4(value, 0.0, 0.0, 1.0);
}
