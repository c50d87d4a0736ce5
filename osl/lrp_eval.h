// SPDX-License-Identifier: BSD-3-Clause
// The OSL mirror of the reference evaluator (src/eval/, docs/method.md; docs/osl.md). One of the
// two sanctioned copies of the evaluator (the other is the GLSL one): every function here follows
// the C++ function named in its comment, operation for operation where the result depends on it,
// and tests/osl_test.py pins the two together in Cycles. `lrpnoise export-osl` pastes this file
// into each exported shader, after the model's #defines and before its tables.
//
// OSL has no unsigned type and no double: the hashes run on signed 32-bit ints (+ and * wrap; >>
// is arithmetic, so every right shift is masked into a logical one) and positions are floats, so
// the texture position should stay within about 1e4 texture units of the origin for the 1e-4
// parity the tests ask (offsets are taken from cell centres, as in the C++).

#define LRP_PI 3.14159265358979323846
#define LRP_TWO_PI 6.28318530717958647692
// core/hash.h, as signed ints.
#define LRP_HASH_MUL1 2146121005      // 0x7feb352d
#define LRP_HASH_MUL2 -2073254261     // 0x846ca68b
#define LRP_SEED_SALT 1540483477      // 0x5bd1e995
#define LRP_CELL_ROW_MUL -1640531527  // 0x9e3779b9
#define LRP_COSINE_MUL -2048144789    // 0x85ebca6b
#define LRP_SHIFT_STREAM 1073741824   // 0x40000000
#define LRP_STAGGER_STREAM 1073741825  // 0x40000001
#define LRP_TURBULENCE_X 16
#define LRP_TURBULENCE_Y 17
// eval/prefilter.h: the Gaussian pixel filter's exponent and where a response is negligible.
#define LRP_FILTER_EXPONENT 1.64493406684822643647  // 2 pi^2 / 12
#define LRP_NEGLIGIBLE_EXPONENT 6.90775528          // ln(1000)

// ---- Hashing (core/hash.h)

// x >> n as on a uint32 (n in 1..31): OSL's >> is arithmetic.
int lrp_srl(int x, int n) { return (x >> n) & ((1 << (32 - n)) - 1); }

// hash_u32: lowbias32.
int lrp_hash(int v) {
    int x = v;
    x = x ^ lrp_srl(x, 16);
    x = x * LRP_HASH_MUL1;
    x = x ^ lrp_srl(x, 15);
    x = x * LRP_HASH_MUL2;
    x = x ^ lrp_srl(x, 16);
    return x;
}

// hash_unit, hash_unit_high, hash_unit_low: exact in float.
float lrp_unit(int h) { return float(lrp_srl(h, 8)) * (1.0 / 16777216.0); }
float lrp_unit_high(int h) { return float(lrp_srl(h, 16)) * (1.0 / 65536.0); }
float lrp_unit_low(int h) { return float(h & 65535) * (1.0 / 65536.0); }

// cell_key_base, cell_key_from_base.
int lrp_key_base(int seed, int stream) { return lrp_hash(lrp_hash(seed ^ LRP_SEED_SALT) + stream); }
int lrp_key(int base, int cx, int cy) { return lrp_hash(lrp_hash(base ^ cx) + cy * LRP_CELL_ROW_MUL); }

// ---- Trigonometry (core/trig.h): the argument reduced in cycles, then a polynomial, because
// OSL's cos is fast_cos in most builds (about 4e-7 off, and badly reduced for large arguments).

// a in cycles: u = a minus its integer part (exact) is in (-1, 1), w = |u| in [0, 1), and with
// t = w - 1/2 (exact for w >= 1/4; within 3e-8 below), cos(2 pi a) = -cos(2 pi t) and
// sin(2 pi a) = -sign(u) sin(2 pi t), t in [-1/2, 1/2]: an even polynomial of degree 12 and an odd
// one of degree 13 in t (least squares on Chebyshev nodes; errors 1.1e-8 and 1.2e-9), no branch.
// Reducing the sine's own argument matters: sin(a) as cos(a - 1/4) would round a - 1/4 first.
float lrp_cos_cycles(float a) {
    float u = a - float(int(a));
    float w = u < 0.0 ? -u : u;
    float t = w - 0.5;
    float s = t * t;
    float p = 6.5286133689065426;
    p = p * s - 25.967568453888838;
    p = p * s + 60.16762307740003;
    p = p * s - 85.450138612312159;
    p = p * s + 64.939117412054173;
    p = p * s - 19.739204498556937;
    p = p * s + 0.99999998905634946;
    return -p;
}
float lrp_sin_cycles(float a) {
    float u = a - float(int(a));
    float w = u < 0.0 ? -u : u;
    float t = w - 0.5;
    float s = t * t;
    float p = 3.199319850782286;
    p = p * s - 14.868308506492342;
    p = p * s + 42.016071681222641;
    p = p * s - 76.701537113779239;
    p = p * s + 81.605023601514517;
    p = p * s - 41.341697037185568;
    p = p * s + 6.2831852724400239;
    float v = t * p;
    return u < 0.0 ? v : -v;
}

// floor_exact: a truncation and a correction (OSL's floor may be a call); |x| < 2^31.
float lrp_floor(float x) {
    float t = float(int(x));
    return t > x ? t - 1.0 : t;
}

// ---- The grid of cells (eval/grid.h, eq. M1) and the window (core/window.h, eq. M2)

// grid_point: cell k and the position t in [0, 1) between the centres of cells k and k + 1.
void lrp_grid_point(float x, float side, output int k, output float t) {
    float u = x / side - 0.5;
    float f = lrp_floor(u);
    k = int(f);
    t = u - f;
}

// window_pair and window_pair_derivative: weights sin(theta), cos(theta), theta = pi/2 cos^2(pi t/2),
// and their derivatives with respect to t (eq. M21).
void lrp_window_pair(float t, output float near, output float far, output float dnear, output float dfar) {
    float c = lrp_cos_cycles(0.25 * t);
    float q = 0.25 * c * c;  // theta in cycles
    near = lrp_sin_cycles(q);
    far = lrp_cos_cycles(q);
    float dtheta = -0.25 * LRP_PI * LRP_PI * lrp_sin_cycles(0.5 * t);
    dnear = far * dtheta;
    dfar = -near * dtheta;
}

// shift_window_pair_derivative: the window squeezed into the fade band of random shifting (M12),
// `inverse` = 1 / the band's share of a cell, keeping the variance of copies correlated by `rho`
// (M12b).
void lrp_shift_window_pair(float t, float inverse, float rho, output float near, output float far,
                           output float dnear, output float dfar) {
    float s = (t - 0.5) * inverse + 0.5;
    if (s <= 0.0) {
        near = 1.0; far = 0.0; dnear = 0.0; dfar = 0.0;
    } else if (s >= 1.0) {
        near = 0.0; far = 1.0; dnear = 0.0; dfar = 0.0;
    } else {
        lrp_window_pair(s, near, far, dnear, dfar);
        dnear *= inverse;
        dfar *= inverse;
        // shift_fade_gain.
        float k = 1.0 / sqrt(1.0 + 2.0 * rho * near * far);
        float dk = -rho * (dnear * far + near * dfar) * (k * k * k);
        dnear = dnear * k + near * dk;
        dfar = dfar * k + far * dk;
        near *= k;
        far *= k;
    }
}

// wrap_period.
float lrp_wrap(float x, float period) { return x - period * lrp_floor(x / period); }

// ---- The footprint (eval/prefilter.h, eq. M17)

// footprint_attenuation: exactly 1 without a footprint, exactly 0 where negligible.
float lrp_attenuation(float fpx, float fpy, float fx, float fy) {
    if (!(fpx > 0.0 || fpy > 0.0)) return 1.0;
    float u = fpx * fx, v = fpy * fy;
    float e = LRP_FILTER_EXPONENT * (u * u + v * v);
    if (e > LRP_NEGLIGIBLE_EXPONENT) return 0.0;
    return exp(-e);
}

// ---- Random-phase noise (eval/random_phase.cpp, eq. 1)

// stratum_value: the 2 x 2 cells of stratum (delta, first, count) around (x, y). `meta` is the
// channel's table description: table_size, table_bits; `grad` asks for the gradient (M21).
float lrp_stratum(int seed, int stream, float x, float y, float delta, int first, int count, float amp[],
                  float freq[], int table_size, int table_bits, float bin_width, float fpx, float fpy, int grad,
                  output float gx, output float gy) {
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

// random_phase_value: every stratum whose bit is not set in `skipped` (M17, M19). `strata` holds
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
        sum += lrp_stratum(seed, channel * 64 + s, x, y, strata[3 * s], int(strata[3 * s + 1]), count, amp, freq,
                           table_size, table_bits, bin_width, fpx, fpy, grad, a, b);
        gx += a;
        gy += b;
    }
    return sum;
}

// ---- The structure (eval/structure_table.cpp, eval/structure_value.cpp; eqs. M11, M12, M19)

// table_taps: the 4 samples around x of a periodic axis of n samples over `period`, their
// Catmull-Rom weights and, with grad, the weights' slopes per texture unit.
void lrp_taps(float x, int n, float period, int grad, output int index[4], output float w[4], output float dw[4]) {
    float dn = float(n);
    float u = (x - 0.5) * (dn / period);
    u -= dn * lrp_floor(u * (1.0 / dn));
    u = u < 0.0 ? u + dn : (u >= dn ? u - dn : u);
    float fu = lrp_floor(u);
    float t = u - fu, t2 = t * t, t3 = t2 * t;
    w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
    w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    w[3] = 0.5 * (t3 - t2);
    float du = dn / period;
    dw[0] = grad ? 0.5 * (-3.0 * t2 + 4.0 * t - 1.0) * du : 0.0;
    dw[1] = grad ? 0.5 * (9.0 * t2 - 10.0 * t) * du : 0.0;
    dw[2] = grad ? 0.5 * (-9.0 * t2 + 8.0 * t + 1.0) * du : 0.0;
    dw[3] = grad ? 0.5 * (3.0 * t2 - 2.0 * t) * du : 0.0;
    int first = int(fu) - 1;
    if (first < 0) first += n;
    for (int a = 0; a < 4; ++a) index[a] = first + a < n ? first + a : first + a - n;
}

// table_sum: sum_b wy[b] sum_a wx[a] sample(ix[a], iy[b]) of the raster at `at` (nx per row).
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

// structure_table_value: one raster of nx x ny samples at `at`, at (x, y), and its gradient.
float lrp_raster_value(float data[], int at, int nx, int ny, float x, float y, int grad, output float gx,
                       output float gy) {
    int ix[4], iy[4];
    float wx[4], wy[4], dwx[4], dwy[4];
    lrp_taps(x, nx, LRP_WIDTH, grad, ix, wx, dwx);
    lrp_taps(y, ny, LRP_HEIGHT, grad, iy, wy, dwy);
    gx = grad ? lrp_raster_sum(data, at, nx, ix, dwx, iy, wy) : 0.0;
    gy = grad ? lrp_raster_sum(data, at, nx, ix, wx, iy, dwy) : 0.0;
    return lrp_raster_sum(data, at, nx, ix, wx, iy, wy);
}

// structure_value: the raster (level 0) or, under a footprint, the filtered tables the exporter
// made where the CPU makes one per view (eq. M19): level k >= 1 at the footprint of a pixel of
// scale 2^k (eq. M20), `meta` 3 per level (first sample, nx, ny); a footprint between two levels
// reads both and blends them in the log of its pixel's scale (docs/osl.md).
float lrp_structure_value(float data[], float meta[], int levels, float fpx, float fpy, float x, float y, int grad,
                          output float gx, output float gy) {
    float w = max(fpx, fpy);
    float p = w > 0.0 ? min(0.5 * log2(1.0 + w * w), float(levels - 1)) : 0.0;
    int k = int(lrp_floor(p));
    float t = p - float(k);
    float v = lrp_raster_value(data, int(meta[3 * k]), int(meta[3 * k + 1]), int(meta[3 * k + 2]), x, y, grad, gx, gy);
    if (t > 0.0 && k + 1 < levels) {
        int k1 = k + 1;
        float hx, hy;
        float v1 = lrp_raster_value(data, int(meta[3 * k1]), int(meta[3 * k1 + 1]), int(meta[3 * k1 + 2]), x, y, grad,
                                    hx, hy);
        v += t * (v1 - v);
        gx += t * (hx - gx);
        gy += t * (hy - gy);
    }
    return v;
}

// shift_row_offset, shift_displacement (eq. M12): a row's stagger; a cell's read centre in the
// example, snapped to the lattice (of the nearest point and its neighbours, the one least out of
// range, then nearest the drawn centre), then to whole texels. The shift frame is LRP_SHIFT_*,
// #defined by the exporter; every compared value is a multiple of 2^-8 texel, exact in float
// while positions stay under 2^15 texels.
float lrp_round_half_up(float v) { return lrp_floor(v + 0.5); }
float lrp_shift_row_offset(int seed, int row) {
    int k = (lrp_hash(lrp_key(lrp_key_base(seed, LRP_STAGGER_STREAM), 0, row)) >> 20) & 4095;
    float sheared = LRP_SHIFT_SHEAR * float(row);
    sheared -= LRP_SHIFT_CELL_X * lrp_floor(sheared / LRP_SHIFT_CELL_X);
    if (sheared < 0.0) sheared += LRP_SHIFT_CELL_X;
    else if (sheared >= LRP_SHIFT_CELL_X) sheared -= LRP_SHIFT_CELL_X;
    return LRP_SHIFT_ORIGIN_X + sheared + LRP_SHIFT_SHARE_STEP * float((k * LRP_SHIFT_SHARE_COUNT) >> 12);
}
float lrp_outside(float o, float lo, float span) {
    return span < 0.0 ? 0.0 : max(0.0, lo - o) + max(0.0, o - (lo + span));
}
float lrp_read_centre(int h, float lo, float span, float period) {
    int k = (h >> 21) & 2047;
    return span >= 0.0 ? lo + float((int(span) * k) >> 11) : float((int(period) * k) >> 11);
}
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

// shifted_structure_value: rows of cells, each row staggered, each cell showing the structure
// displaced into the example (M12), cross-faded over the grid's fade bands.
float lrp_structure_shifted(float data[], float meta[], int levels, int seed, float fpx, float fpy, float x, float y,
                            int grad, output float gx, output float gy) {
    gx = 0.0;
    gy = 0.0;
    int row;
    float ty;
    lrp_grid_point(y - LRP_SHIFT_ORIGIN_Y, LRP_SHIFT_CELL_Y, row, ty);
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
        lrp_grid_point(x - stagger, LRP_SHIFT_CELL_X, col, tx);
        float wx[2], dwx[2];
        lrp_shift_window_pair(tx, inverse_x, LRP_SHIFT_CORRELATION_X, wx[0], wx[1], dwx[0], dwx[1]);
        for (int a = 0; a < 2; ++a) {
            if (wx[a] == 0.0) continue;
            float dx, dy;
            lrp_shift_displacement(seed, col + a, r, stagger, dx, dy);
            float g0, g1;
            float s = lrp_structure_value(data, meta, levels, fpx, fpy, x + dx, y + dy, grad, g0, g1);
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

// knot_slope: Fritsch and Butland.
float lrp_knot_slope(float dl, float dr) {
    float p = dl * dr, s = dl + dr;
    float h = 2.0 * p / (s > 0.0 ? s : 1.0);
    return p > 0.0 ? h : 0.0;
}

// table_value: knots y[at .. at + last] at z_lo + i / inv_step, monotone cubic Hermite, flat
// beyond the ends; `slope` receives the derivative.
float lrp_table_value(float y[], int at, int last, float z_lo, float inv_step, float z, output float slope) {
    float u = (z - z_lo) * inv_step;
    float top = float(last);
    int inside = u > 0.0 && u < top;
    u = u > 0.0 ? u : 0.0;
    u = u < top ? u : top;
    int i = int(u);
    i = i < last - 1 ? i : last - 1;
    int below = i > 0 ? i - 1 : 0, above = i + 2 < last ? i + 2 : last;
    float f = u - float(i), y0 = y[at + i], y1 = y[at + i + 1];
    float d = y1 - y0, dl = y0 - y[at + below], dr = y[at + above] - y1;
    float m0 = i > 0 ? lrp_knot_slope(dl, d) : 0.0, m1 = i + 1 < last ? lrp_knot_slope(d, dr) : 0.0;
    float f2 = f * f, f3 = f2 * f;
    float du = d * (6.0 * f - 6.0 * f2) + m0 * (3.0 * f2 - 4.0 * f + 1.0) + m1 * (3.0 * f2 - 2.0 * f);
    slope = inside ? du * inv_step : 0.0;
    return y0 + d * (3.0 * f2 - 2.0 * f3) + m0 * (f3 - 2.0 * f2 + f) + m1 * (f3 - f2);
}

// E[table(Z)], Z ~ N(z, variance) (eq. M23), and its derivative in z. `levels` holds, from level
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

// normal_cdf_pdf: Phi(z) and phi(z), Abramowitz & Stegun 7.1.26.
void lrp_normal_cdf_pdf(float z, output float cdf, output float pdf) {
    float g = exp(-0.5 * z * z);
    float t = 1.0 / (1.0 + 0.3275911 * 0.70710678118654752 * abs(z));
    float poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))));
    float tail = 0.5 * poly * g;
    cdf = z >= 0.0 ? 1.0 - tail : tail;
    pdf = 0.39894228040143268 * g;
}

// palette_colour and expected_palette_colour (eq. M18): colour k of `colours`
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
