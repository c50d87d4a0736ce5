// SPDX-License-Identifier: BSD-3-Clause
// The OSL mirror of the reference evaluator (src/eval/, docs/method.md; docs/osl.md). One of the
// two sanctioned copies of the evaluator (the other is the GLSL one): every function here follows
// the C++ function its "mirrors:" line names, operation for operation where the result depends on
// it, and tests/osl_test.py pins the two together in Cycles. `lrpnoise export-osl` pastes this
// file, assembled by the build (the constants generated from the C++ and the code both mirrors
// share, mirror/lrp_shared.h, pasted in), into each exported shader, after the model's #defines
// and before its tables.
//
// OSL has no unsigned type and no double: the hashes run on signed 32-bit ints (+ and * wrap; >>
// is arithmetic, so every right shift is masked into a logical one) and positions are floats, so
// the texture position should stay within about 1e4 texture units of the origin for the 1e-4
// parity the tests ask (offsets are taken from cell centres, as in the C++), and under 2^15 texels
// for the shift decisions to be exact.

#include "lrp_constants.h"

// ---- What the shared code needs of OSL (mirror/lrp_shared.h)

// shader-only: x >> n as on a uint32 (n in 1..31); OSL's >> is arithmetic.
int lrp_srl(int x, int n) { return (x >> n) & ((1 << (32 - n)) - 1); }

#define LRP_UINT int
#define LRP_SRL(x, n) lrp_srl(x, n)
#define LRP_AS_UINT(i) (i)
#define LRP_OUT output
#define LRP_PRECISE
#define LRP_TRUNC(a) float(int(a))
#define LRP_EXP_NEG(e) exp(-(e))
#define LRP_TABLE_PARAM float y[],
#define LRP_TABLE_ARG y,
#define LRP_TABLE(i) y[i]

#include "lrp_shared.h"

// mirrors: floor_exact (eval/grid.h): a truncation and a correction (OSL's floor may be a call);
// |x| < 2^31
float lrp_floor(float x) {
    float t = float(int(x));
    return t > x ? t - 1.0 : t;
}

// ---- The grid of cells (eval/grid.h, eq. M1)

// shader-only: a b exactly, as the product p and its rounding error e (Dekker's product with
// Veltkamp's split into halves of 12 bits, whose products are exact).
void lrp_two_product(float a, float b, output float p, output float e) {
    p = a * b;
    float ca = 4097.0 * a, cb = 4097.0 * b;
    float ah = ca - (ca - a), bh = cb - (cb - b);
    float al = a - ah, bl = b - bh;
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
}

// mirrors: grid_point (eval/grid.h): cell k and the position t in [0, 1) between the centres of
// cells k and k + 1, of the position x + o (o a small offset: the turbulence's, kept apart so
// that its bits are not rounded away in a large x). The C++ divides in double; here the cell
// comes from a float quotient and t from the exact remainder x - (k + 1/2) side, plus o, so that
// t keeps its precision at any |x| (the position itself is a float: its own precision is the
// limit).
void lrp_grid_point(float x, float o, float side, output int k, output float t) {
    float q = lrp_floor((x + o) / side - 0.5);
    float p, e;
    lrp_two_product(q + 0.5, side, p, e);
    float r = ((x - p) - e) + o;
    float u = r / side;
    if (u < 0.0) {
        q -= 1.0;
        u += 1.0;
    } else if (u >= 1.0) {
        q += 1.0;
        u -= 1.0;
    }
    k = int(q);
    t = u;
}

// mirrors: wrap_period (eval/grid.h)
float lrp_wrap(float x, float period) { return x - period * lrp_floor(x / period); }

// ---- The footprint (eval/prefilter.h, eq. M17)

// mirrors: footprint_attenuation (eval/prefilter.h): exactly 1 without a footprint, exactly 0 where negligible.
float lrp_attenuation(float fpx, float fpy, float fx, float fy) {
    if (!(fpx > 0.0 || fpy > 0.0)) return 1.0;
    float u = fpx * fx, v = fpy * fy;
    float e = LRP_FILTER_EXPONENT * (u * u + v * v);
    if (e > LRP_NEGLIGIBLE_EXPONENT) return 0.0;
    return exp(-e);
}

// ---- Random-phase noise (eval/random_phase.cpp, eq. 1)

// mirrors: stratum_value (eval/random_phase.cpp): the 2 x 2 cells of stratum (delta, first, count) around (x, y). `meta` is the
// channel's table description: table_size, table_bits; `grad` asks for the gradient (M21).
float lrp_stratum(int seed, int stream, float x, float y, float delta, int first, int count, float amp[],
                  float freq[], int table_size, int table_bits, float bin_width, float fpx, float fpy, int grad,
                  output float gx, output float gy) {
    int kx, ky;
    float tx, ty;
    lrp_grid_point(x, 0.0, delta, kx, tx);
    lrp_grid_point(y, 0.0, delta, ky, ty);
    float wx[2], wy[2], dwx[2], dwy[2];
    lrp_window_pair(tx, wx[0], wx[1], dwx[0], dwx[1]);
    lrp_window_pair(ty, wy[0], wy[1], dwy[0], dwy[1]);
    float inv = 1.0 / delta;
    for (int i = 0; i < 2; ++i) {
        dwx[i] *= inv;
        dwy[i] *= inv;
    }
    int base = lrp_key_base(seed, stream);
    int filtered = fpx > 0.0 || fpy > 0.0;
    float sum = 0.0, sum_x = 0.0, sum_y = 0.0;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            int key = lrp_key(base, kx + a, ky + b);
            float dx = (tx - float(a)) * delta, dy = (ty - float(b)) * delta;
            float local = 0.0, local_x = 0.0, local_y = 0.0;
            int step = key;  // key + (j + 1) LRP_COSINE_MUL, as a running sum
            for (int j = 0; j < count; ++j) {
                int k = first + j;
                // cosine_draw: two hashes per cosine.
                step += LRP_COSINE_MUL;
                int h1 = lrp_hash(step);
                int h2 = lrp_hash(h1);
                int entry = table_bits > 0 ? lrp_srl(h1, 32 - table_bits) : 0;
                int at = (k * table_size + entry) * 2;
                float f0 = freq[at], f1 = freq[at + 1];
                float h = 1.0;
                if (filtered) {
                    h = lrp_attenuation(fpx, fpy, f0, f1);
                    if (h == 0.0) continue;
                }
                float fx = f0 + (lrp_unit_low(h1) - 0.5) * bin_width;
                float fy = f1 + (lrp_unit_low(h2) - 0.5) * bin_width;
                float arg = fx * dx + fy * dy + lrp_unit_high(h2);
                float A = amp[k] * h;
                local += A * lrp_cos_cycles(arg);
                if (grad) {
                    float slope = LRP_TWO_PI * A * lrp_sin_cycles(arg);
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
    gx = sum_x;
    gy = sum_y;
    return sum;
}

// mirrors: random_phase_value (eval/random_phase.cpp): every stratum whose bit is not set in `skipped` (M17, M19). `strata` holds
// per stratum (delta, first, count).
float lrp_random_phase(int seed, int channel, float x, float y, float strata[], float amp[], float freq[],
                       int table_size, int table_bits, float bin_width, float fpx, float fpy, int skipped,
                       int grad, output float gx, output float gy) {
    float sum = 0.0;
    gx = 0.0;
    gy = 0.0;
    int n = arraylength(strata) / 3;
    for (int s = 0; s < n; ++s) {
        if ((skipped >> s) & 1) continue;
        int count = int(strata[3 * s + 2]);
        if (count == 0) continue;
        float a, b;
        sum += lrp_stratum(seed, channel * LRP_STRATA_PER_CHANNEL + s, x, y, strata[3 * s], int(strata[3 * s + 1]), count, amp, freq,
                           table_size, table_bits, bin_width, fpx, fpy, grad, a, b);
        gx += a;
        gy += b;
    }
    return sum;
}

// ---- The structure (eval/structure_table.cpp, eval/structure_value.cpp; eqs. M11, M12, M19)

// mirrors: table_taps (eval/structure_table.cpp): the 4 samples around x + o of a periodic axis of
// n samples over `period`, their Catmull-Rom weights and their slopes per texture unit
void lrp_taps(float x, float o, int n, float period, output int index[4], output float w[4], output float dw[4]) {
    float dn = float(n);
    // x modulo the period first (whole texels: exact), so that u is small wherever x is; then
    // the offset, and the period again.
    float xr = x - period * lrp_floor(x / period) + o;
    xr -= period * lrp_floor(xr / period);
    xr = xr < 0.0 ? xr + period : (xr >= period ? xr - period : xr);
    float u = (xr - 0.5) * (dn / period);
    u = u < 0.0 ? u + dn : (u >= dn ? u - dn : u);
    float fu = lrp_floor(u);
    lrp_catmull_rom(u - fu, dn / period, w, dw);
    int first = int(fu) - 1;
    if (first < 0) first += n;
    for (int a = 0; a < 4; ++a) index[a] = first + a < n ? first + a : first + a - n;
}

// mirrors: table_sum (eval/structure_table.h): sum_b wy[b] sum_a wx[a] sample(ix[a], iy[b]) of the raster at `at` (nx per row).
float lrp_raster_sum(float data[], int at, int nx, int ix[4], float wx[4], int iy[4], float wy[4]) {
    float sum = 0.0;
    for (int b = 0; b < 4; ++b) {
        int row = at + iy[b] * nx;
        float across = 0.0;
        for (int a = 0; a < 4; ++a) across += wx[a] * data[row + ix[a]];
        sum += wy[b] * across;
    }
    return sum;
}

// mirrors: structure_table_value (eval/structure_table.cpp): one raster of nx x ny samples at `at`, at (x, y), and its gradient.
float lrp_raster_value(float data[], int at, int nx, int ny, float x, float ox, float y, float oy, int grad,
                       output float gx, output float gy) {
    int ix[4], iy[4];
    float wx[4], wy[4], dwx[4], dwy[4];
    lrp_taps(x, ox, nx, LRP_WIDTH, ix, wx, dwx);
    lrp_taps(y, oy, ny, LRP_HEIGHT, iy, wy, dwy);
    gx = grad ? lrp_raster_sum(data, at, nx, ix, dwx, iy, wy) : 0.0;
    gy = grad ? lrp_raster_sum(data, at, nx, ix, wx, iy, dwy) : 0.0;
    return lrp_raster_sum(data, at, nx, ix, wx, iy, wy);
}

// mirrors: structure_value (eval/structure_value.cpp): the raster (level 0) or, under a footprint, the filtered tables the exporter
// made where the CPU makes one per view (eq. M19): level k >= 1 at the footprint of a pixel of
// scale 2^k (eq. M20), `meta` 3 per level (first sample, nx, ny); a footprint between two levels
// reads both and blends them in the log of its pixel's scale (docs/osl.md).
float lrp_structure_value(float data[], float meta[], int levels, float fpx, float fpy, float x, float ox, float y,
                          float oy, int grad, output float gx, output float gy) {
    float w = max(fpx, fpy);
    float p = w > 0.0 ? min(0.5 * log2(1.0 + w * w), float(levels - 1)) : 0.0;
    int k = int(lrp_floor(p));
    float t = p - float(k);
    float v = lrp_raster_value(data, int(meta[3 * k]), int(meta[3 * k + 1]), int(meta[3 * k + 2]), x, ox, y, oy, grad,
                               gx, gy);
    if (t > 0.0 && k + 1 < levels) {
        int k1 = k + 1;
        float hx, hy;
        float v1 = lrp_raster_value(data, int(meta[3 * k1]), int(meta[3 * k1 + 1]), int(meta[3 * k1 + 2]), x, ox, y, oy,
                                    grad, hx, hy);
        v += t * (v1 - v);
        gx += t * (hx - gx);
        gy += t * (hy - gy);
    }
    return v;
}

// The shift decisions (eq. M12): a row's stagger; a cell's read centre in the
// example, snapped to the lattice (of the nearest point and its neighbours, the one least out of
// range, then nearest the drawn centre), then to whole texels. The shift frame is LRP_SHIFT_*,
// #defined by the exporter; every compared value is a multiple of 2^-8 texel, exact in float
// while positions stay under 2^15 texels.
// mirrors: round_half_up (eval/structure_value.cpp)
float lrp_round_half_up(float v) { return lrp_floor(v + 0.5); }
// mirrors: shift_row_offset (eval/structure_value.cpp)
float lrp_shift_row_offset(int seed, int row) {
    int k = lrp_srl(lrp_hash(lrp_key(lrp_key_base(seed, LRP_STAGGER_STREAM), 0, row)), 32 - LRP_STAGGER_BITS);
    float sheared = LRP_SHIFT_SHEAR * float(row);
    sheared -= LRP_SHIFT_CELL_X * lrp_floor(sheared / LRP_SHIFT_CELL_X);
    if (sheared < 0.0) sheared += LRP_SHIFT_CELL_X;
    else if (sheared >= LRP_SHIFT_CELL_X) sheared -= LRP_SHIFT_CELL_X;
    return LRP_SHIFT_ORIGIN_X + sheared + LRP_SHIFT_SHARE_STEP * float((k * LRP_SHIFT_SHARE_COUNT) >> LRP_STAGGER_BITS);
}
// mirrors: outside (eval/structure_value.cpp)
float lrp_outside(float o, float lo, float span) {
    return span < 0.0 ? 0.0 : max(0.0, lo - o) + max(0.0, o - (lo + span));
}
// mirrors: read_centre (eval/structure_value.cpp)
float lrp_read_centre(int h, float lo, float span, float period) {
    int k = lrp_srl(h, 32 - LRP_READ_CENTRE_BITS);
    return span >= 0.0 ? lo + float((int(span) * k) >> LRP_READ_CENTRE_BITS)
                       : float((int(period) * k) >> LRP_READ_CENTRE_BITS);
}
// mirrors: shift_displacement (eval/structure_value.cpp)
void lrp_shift_displacement(int seed, int col, int row, float stagger, output float dx, output float dy) {
    int h1 = lrp_hash(lrp_key(lrp_key_base(seed, LRP_SHIFT_STREAM), col, row));
    int h2 = lrp_hash(h1);
    float ox = lrp_read_centre(h1, LRP_SHIFT_LO_X, LRP_SHIFT_SPAN_X, LRP_WIDTH);
    float oy = lrp_read_centre(h2, LRP_SHIFT_LO_Y, LRP_SHIFT_SPAN_Y, LRP_HEIGHT);
    float cx = (float(col) + 0.5) * LRP_SHIFT_CELL_X + stagger, cy = LRP_SHIFT_ORIGIN_Y + (float(row) + 0.5) * LRP_SHIFT_CELL_Y;
    dx = ox - cx;
    dy = oy - cy;
#if LRP_SHIFT_RANK > 0
    float p = lrp_round_half_up(LRP_SHIFT_I0 * dx + LRP_SHIFT_I1 * dy);
    float q = lrp_round_half_up(LRP_SHIFT_I2 * dx + LRP_SHIFT_I3 * dy);
    int steps_i[9] = {0, 1, -1, 0, 0, 1, -1, 1, -1};
    int steps_j[9] = {0, 0, 0, 1, -1, 1, -1, -1, 1};
    float best_out = 0.0, best_gap = 0.0, bx = 0.0, by = 0.0;
    for (int s = 0; s < 9; ++s) {
        float i = p + float(steps_i[s]), j = q + float(steps_j[s]);
        float tx = i * LRP_SHIFT_AX + j * LRP_SHIFT_BX, ty = i * LRP_SHIFT_AY + j * LRP_SHIFT_BY;
        float e = lrp_outside(cx + tx, LRP_SHIFT_LO_X, LRP_SHIFT_SPAN_X) + lrp_outside(cy + ty, LRP_SHIFT_LO_Y, LRP_SHIFT_SPAN_Y);
        float gap = max(abs(tx - dx), abs(ty - dy));
        if (s == 0 || e < best_out || (e == best_out && gap < best_gap)) {
            best_out = e;
            best_gap = gap;
            bx = tx;
            by = ty;
        }
    }
    dx = bx;
    dy = by;
#endif
    dx = lrp_round_half_up(dx);
    dy = lrp_round_half_up(dy);
}

// mirrors: shifted_structure_value (eval/structure_value.cpp): rows of cells, each row staggered, each cell showing the structure
// displaced into the example (M12), cross-faded over the grid's fade bands.
float lrp_structure_shifted(float data[], float meta[], int levels, int seed, float fpx, float fpy, float x, float ox,
                            float y, float oy, int grad, output float gx, output float gy) {
    gx = 0.0;
    gy = 0.0;
    int row;
    float ty;
    lrp_grid_point(y - LRP_SHIFT_ORIGIN_Y, oy, LRP_SHIFT_CELL_Y, row, ty);
    float per_x = 1.0 / LRP_SHIFT_CELL_X, per_y = 1.0 / LRP_SHIFT_CELL_Y;
    // shift_frame(): each fade at least the footprint's width.
    float inverse_x = 1.0 / min(1.0, max(LRP_SHIFT_FADE_X, fpx / LRP_SHIFT_CELL_X));
    float inverse_y = 1.0 / min(1.0, max(LRP_SHIFT_FADE_Y, fpy / LRP_SHIFT_CELL_Y));
    float wy[2], dwy[2];
    lrp_shift_window_pair(ty, inverse_y, LRP_SHIFT_CORRELATION_Y, wy[0], wy[1], dwy[0], dwy[1]);
    float sum = 0.0;
    for (int b = 0; b < 2; ++b) {
        if (wy[b] == 0.0) continue;
        int r = row + b;
        float stagger = lrp_shift_row_offset(seed, r);
        int col;
        float tx;
        lrp_grid_point(x - stagger, ox, LRP_SHIFT_CELL_X, col, tx);
        float wx[2], dwx[2];
        lrp_shift_window_pair(tx, inverse_x, LRP_SHIFT_CORRELATION_X, wx[0], wx[1], dwx[0], dwx[1]);
        for (int a = 0; a < 2; ++a) {
            if (wx[a] == 0.0) continue;
            float dx, dy;
            lrp_shift_displacement(seed, col + a, r, stagger, dx, dy);
            float g0, g1;
            float s = lrp_structure_value(data, meta, levels, fpx, fpy, x + dx, ox, y + dy, oy, grad, g0, g1);
            float weight = wx[a] * wy[b];
            sum += weight * s;
            if (grad) {
                gx += dwx[a] * per_x * wy[b] * s + weight * g0;
                gy += wx[a] * dwy[b] * per_y * s + weight * g1;
            }
        }
    }
    return sum;
}

// ---- Value tables (eval/value_table.h, eq. M22)

// lrp_knot_slope and lrp_table_value (table_value): mirror/lrp_shared.h.

// mirrors: smoothed_value_table (eval/value_table.cpp), by quadrature: E[table(Z)], Z ~ N(z, variance) (eq. M23), and its derivative in z. `levels` holds, from level
// `first` to `first + count - 1`, tables of the expectation at growing variances (level `first`:
// the table itself, variance 0) as (first knot in y, last index, z_lo, 1 / step, variance); the
// largest level at or below `variance` is read, and what remains of the variance, at most that
// level's own, integrated by 16-point Gauss-Hermite quadrature (docs/osl.md, "Filtering"). The
// C++ builds the expectation of the knots' linear interpolant once per view instead (eq. M23);
// they agree within the knot spacing.
float lrp_table_expectation(float y[], float levels[], int first, int count, float z, float variance,
                            output float slope) {
    int l = first;
    for (int j = first + 1; j < first + count; ++j)
        if (levels[5 * j + 4] <= variance) l = j;
    int at = int(levels[5 * l]), last = int(levels[5 * l + 1]);
    float z_lo = levels[5 * l + 2], inv_step = levels[5 * l + 3];
    float rest = variance - levels[5 * l + 4];
    if (!(rest > 0.0)) return lrp_table_value(y, at, last, z_lo, inv_step, z, slope);
    // Nodes x_i > 0 and weights w_i / sqrt(pi) of the 16-point rule (symmetric about 0).
    float node[8] = {0.27348104613815, 0.82295144914466, 1.38025853919888, 1.95178799091625,
                     2.54620215784748, 3.17699916197996, 3.86944790486012, 4.68873893930582};
    float weight[8] = {2.86568521238012e-01, 1.58338372750950e-01, 4.72847523540140e-02, 7.26693760118474e-03,
                       5.25984926573909e-04, 1.53000321624873e-05, 1.30947321628682e-07, 1.49781472316183e-10};
    float s = sqrt(2.0 * rest), sum = 0.0;
    slope = 0.0;
    for (int i = 0; i < 8; ++i) {
        float da, db;
        sum += weight[i] * (lrp_table_value(y, at, last, z_lo, inv_step, z + s * node[i], da) +
                            lrp_table_value(y, at, last, z_lo, inv_step, z - s * node[i], db));
        slope += weight[i] * (da + db);
    }
    return sum;
}

// ---- The palette (eval/palette_eval.cpp, eqs. M16, M18)

// lrp_normal_cdf_pdf (normal_cdf_pdf): mirror/lrp_shared.h.

// mirrors: expected_palette_colour (eval/palette_eval.cpp), with palette_colour (eq. M18): colour k of `colours`
// where threshold[k-1] < i <= threshold[k], at D_k + c V_k, c the coordinate's table (`tables`:
// table k at meta[4k..4k+3] = first knot, last index, z_lo, 1 / step) or v clamped to the
// cluster's range; under variances of the index and the coordinate, the expectation. With tables,
// colour k's levels (lrp_table_expectation) are first[k] .. first[k + 1] - 1.
color lrp_palette_expected(float colour[], float variation[], float vmin[], float vmax[], float threshold[],
                           int colours, int tables, float ty[], float levels[], float first[], float i, float v,
                           float var_i, float var_v) {
    float slope;
    if (!(var_i > 0.0) && !(var_v > 0.0)) {
        int k = 0;
        while (k < colours - 1 && i > threshold[k]) ++k;
        float c;
        if (tables)
            c = lrp_table_expectation(ty, levels, int(first[k]), 1, v, 0.0, slope);
        else
            c = min(max(v, vmin[k]), vmax[k]);
        return color(colour[3 * k] + c * variation[3 * k], colour[3 * k + 1] + c * variation[3 * k + 1],
                     colour[3 * k + 2] + c * variation[3 * k + 2]);
    }
    float sd_i = sqrt(max(var_i, 1e-30)), sd_v = sqrt(max(var_v, 1e-30));
    float inv_sd_i = 1.0 / sd_i, inv_sd_v = 1.0 / sd_v;
    float below = 0.0;
    color acc = color(0.0);
    for (int k = 0; k < colours; ++k) {
        int last = k == colours - 1;
        float t = last ? 0.0 : threshold[k];
        float upto, unused;
        lrp_normal_cdf_pdf((t - i) * inv_sd_i, upto, unused);
        upto = last ? 1.0 : upto;
        float gain = upto - below, share = gain > 0.0 ? gain : 0.0;
        below = upto > below ? upto : below;
        float e;
        if (tables) {
            e = lrp_table_expectation(ty, levels, int(first[k]), int(first[k + 1]) - int(first[k]), v, var_v, slope);
        } else {
            float ca, pa, cb, pb;
            lrp_normal_cdf_pdf((vmin[k] - v) * inv_sd_v, ca, pa);
            lrp_normal_cdf_pdf((vmax[k] - v) * inv_sd_v, cb, pb);
            e = vmin[k] * ca + vmax[k] * (1.0 - cb) + v * (cb - ca) + sd_v * (pa - pb);
        }
        acc += share * color(colour[3 * k] + e * variation[3 * k], colour[3 * k + 1] + e * variation[3 * k + 1],
                             colour[3 * k + 2] + e * variation[3 * k + 2]);
    }
    return acc;
}
