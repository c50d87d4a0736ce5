// SPDX-License-Identifier: BSD-3-Clause
// The code the two shading-language mirrors share (docs/changing-the-method.md), written once in
// the subset of GLSL 4.30 and OSL that both compile, pasted by the build into glsl/lrp.glsl and
// osl/lrp_eval.h after the constants (lrp_constants.h, generated from the C++) and after each
// language's definition of these macros:
//   LRP_UINT          the hashes' integer type: uint (GLSL), int (OSL: + and * wrap alike)
//   LRP_SRL(x, n)     x >> n on the 32 bits as unsigned (OSL's >> is arithmetic)
//   LRP_AS_UINT(i)    an int's bits as LRP_UINT
//   LRP_OUT           out (GLSL), output (OSL)
//   LRP_PRECISE       precise (GLSL: no fused multiply-add where the C++ rounds twice), or nothing
//   LRP_TRUNC(a)      a's integer part, as a float
//   LRP_EXP_NEG(e)    exp(-e), e >= 0
//   LRP_TABLE_PARAM, LRP_TABLE_ARG, LRP_TABLE(i)
//                     the float array the value tables live in: a parameter in OSL, the data
//                     buffer in GLSL
// Each function follows the C++ function its "mirrors:" line names, operation for operation;
// tools/check_mirrors.py (the test mirror.counterparts) fails when a name no longer exists.

// ---- Hashing (core/hash.h)

// mirrors: hash_u32 (core/hash.h), lowbias32
LRP_UINT lrp_hash(LRP_UINT v) {
    LRP_UINT x = v;
    x = x ^ LRP_SRL(x, 16);
    x = x * LRP_HASH_MUL1;
    x = x ^ LRP_SRL(x, 15);
    x = x * LRP_HASH_MUL2;
    x = x ^ LRP_SRL(x, 16);
    return x;
}

// mirrors: hash_unit (core/hash.h), exact in float
float lrp_unit(LRP_UINT h) { return float(LRP_SRL(h, 8)) * (1.0 / 16777216.0); }
// mirrors: hash_unit_high (core/hash.h)
float lrp_unit_high(LRP_UINT h) { return float(LRP_SRL(h, 16)) * (1.0 / 65536.0); }
// mirrors: hash_unit_low (core/hash.h)
float lrp_unit_low(LRP_UINT h) { return float(h & LRP_UINT(65535)) * (1.0 / 65536.0); }

// mirrors: cell_key_base (core/hash.h)
LRP_UINT lrp_key_base(LRP_UINT seed, LRP_UINT stream) { return lrp_hash(lrp_hash(seed ^ LRP_SEED_SALT) + stream); }
// mirrors: cell_key_from_base (core/hash.h), with cell_row_term(cy)
LRP_UINT lrp_key(LRP_UINT base, int cx, int cy) {
    return lrp_hash(lrp_hash(base ^ LRP_AS_UINT(cx)) + LRP_AS_UINT(cy) * LRP_CELL_ROW_MUL);
}
// mirrors: cosine_hash (core/hash.h): the first hash of cosine j; the second is lrp_hash of it
LRP_UINT lrp_cosine_hash(LRP_UINT key, LRP_UINT j) { return lrp_hash(key + (j + LRP_UINT(1)) * LRP_COSINE_MUL); }

// ---- Trigonometry in cycles (core/trig.h)

// a in cycles: u = a minus its integer part (exact) is in (-1, 1), w = |u| in [0, 1), and with
// t = w - 1/2 (exact for w >= 1/4; within 3e-8 below), cos(2 pi a) = -cos(2 pi t) and
// sin(2 pi a) = -sign(u) sin(2 pi t), t in [-1/2, 1/2]: an even polynomial of degree 12 and an odd
// one of degree 13 in t, no branch. The platforms' own cosines are not used: GLSL leaves their
// precision undefined, OSL's is fast_cos in most builds (about 4e-7 off, badly reduced for large
// arguments).
// mirrors: cos_cycles (core/trig.h)
float lrp_cos_cycles(float a) {
    LRP_PRECISE float u = a - LRP_TRUNC(a);
    float w = u < 0.0 ? -u : u;
    LRP_PRECISE float t = w - 0.5;
    LRP_PRECISE float s = t * t;
    LRP_PRECISE float p = LRP_COS_C0;
    p = p * s + LRP_COS_C1;
    p = p * s + LRP_COS_C2;
    p = p * s + LRP_COS_C3;
    p = p * s + LRP_COS_C4;
    p = p * s + LRP_COS_C5;
    p = p * s + LRP_COS_C6;
    return -p;
}
// mirrors: sin_cycles (core/trig.h); the argument reduced itself (sin(a) as cos(a - 1/4) would
// round a - 1/4 first)
float lrp_sin_cycles(float a) {
    LRP_PRECISE float u = a - LRP_TRUNC(a);
    float w = u < 0.0 ? -u : u;
    LRP_PRECISE float t = w - 0.5;
    LRP_PRECISE float s = t * t;
    LRP_PRECISE float p = LRP_SIN_C0;
    p = p * s + LRP_SIN_C1;
    p = p * s + LRP_SIN_C2;
    p = p * s + LRP_SIN_C3;
    p = p * s + LRP_SIN_C4;
    p = p * s + LRP_SIN_C5;
    p = p * s + LRP_SIN_C6;
    LRP_PRECISE float v = t * p;
    return u < 0.0 ? v : -v;
}

// ---- Windows (core/window.h; eqs. M2, M12, M12b, M21)

// mirrors: window_pair_derivative (core/window.h): weights sin(theta), cos(theta),
// theta = pi/2 cos^2(pi t / 2), and their derivatives with respect to t
void lrp_window_pair(float t, LRP_OUT float near, LRP_OUT float far, LRP_OUT float dnear, LRP_OUT float dfar) {
    float c = lrp_cos_cycles(0.25 * t);
    LRP_PRECISE float q = 0.25 * c * c;  // theta in cycles
    near = lrp_sin_cycles(q);
    far = lrp_cos_cycles(q);
    float dtheta = -0.25 * LRP_PI * LRP_PI * lrp_sin_cycles(0.5 * t);
    dnear = far * dtheta;
    dfar = -near * dtheta;
}

// mirrors: shift_window_pair_derivative (core/window.h): the window squeezed into the fade band
// of random shifting, `inverse` = 1 / the band's share of a cell, keeping the variance of copies
// correlated by `rho` (shift_fade_gain)
void lrp_shift_window_pair(float t, float inverse, float rho, LRP_OUT float near, LRP_OUT float far,
                           LRP_OUT float dnear, LRP_OUT float dfar) {
    LRP_PRECISE float s = (t - 0.5) * inverse + 0.5;
    if (s <= 0.0) {
        near = 1.0; far = 0.0; dnear = 0.0; dfar = 0.0;
    } else if (s >= 1.0) {
        near = 0.0; far = 1.0; dnear = 0.0; dfar = 0.0;
    } else {
        lrp_window_pair(s, near, far, dnear, dfar);
        dnear *= inverse;
        dfar *= inverse;
        LRP_PRECISE float m = 1.0 + 2.0 * rho * near * far;
        float k = 1.0 / sqrt(m);
        LRP_PRECISE float dk = -rho * (dnear * far + near * dfar) * (k * k * k);
        dnear = dnear * k + near * dk;
        dfar = dfar * k + far * dk;
        near *= k;
        far *= k;
    }
}

// ---- The structure's raster (eval/structure_table.cpp; eq. M11)

// mirrors: table_taps (eval/structure_table.cpp), its weights: Catmull-Rom at t in [0, 1) between
// samples 1 and 2 of 4, and the weights' slopes per texture unit (`du` samples per unit)
void lrp_catmull_rom(float t, float du, LRP_OUT float w[4], LRP_OUT float dw[4]) {
    LRP_PRECISE float t2 = t * t;
    LRP_PRECISE float t3 = t2 * t;
    LRP_PRECISE float w0 = 0.5 * (-t3 + 2.0 * t2 - t);
    LRP_PRECISE float w1 = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
    LRP_PRECISE float w2 = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
    LRP_PRECISE float w3 = 0.5 * (t3 - t2);
    LRP_PRECISE float d0 = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0) * du;
    LRP_PRECISE float d1 = 0.5 * (9.0 * t2 - 10.0 * t) * du;
    LRP_PRECISE float d2 = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0) * du;
    LRP_PRECISE float d3 = 0.5 * (3.0 * t2 - 2.0 * t) * du;
    w[0] = w0; w[1] = w1; w[2] = w2; w[3] = w3;
    dw[0] = d0; dw[1] = d1; dw[2] = d2; dw[3] = d3;
}

// ---- Value tables (eval/value_table.h; eq. M22)

// mirrors: knot_slope (eval/value_table.h): Fritsch and Butland
float lrp_knot_slope(float dl, float dr) {
    LRP_PRECISE float p = dl * dr;
    LRP_PRECISE float s = dl + dr;
    LRP_PRECISE float h = 2.0 * p / (s > 0.0 ? s : 1.0);
    return p > 0.0 ? h : 0.0;
}

// mirrors: table_value (eval/value_table.h): knots LRP_TABLE(at .. at + last) at z_lo + i / inv_step,
// monotone cubic Hermite, flat beyond the ends; `slope` receives the derivative
float lrp_table_value(LRP_TABLE_PARAM int at, int last, float z_lo, float inv_step, float z, LRP_OUT float slope) {
    LRP_PRECISE float u0 = (z - z_lo) * inv_step;
    float top = float(last);
    float u = u0 > 0.0 ? u0 : 0.0;
    u = u < top ? u : top;
    int i = int(u);
    i = i < last - 1 ? i : last - 1;
    int below = i > 0 ? i - 1 : 0;
    int above = i + 2 < last ? i + 2 : last;
    LRP_PRECISE float f = u - float(i);
    float y0 = LRP_TABLE(at + i);
    float y1 = LRP_TABLE(at + i + 1);
    LRP_PRECISE float d = y1 - y0;
    LRP_PRECISE float dl = y0 - LRP_TABLE(at + below);
    LRP_PRECISE float dr = LRP_TABLE(at + above) - y1;
    float m0 = i > 0 ? lrp_knot_slope(dl, d) : 0.0;
    float m1 = i + 1 < last ? lrp_knot_slope(d, dr) : 0.0;
    LRP_PRECISE float f2 = f * f;
    LRP_PRECISE float f3 = f2 * f;
    LRP_PRECISE float du = d * (6.0 * f - 6.0 * f2) + m0 * (3.0 * f2 - 4.0 * f + 1.0) + m1 * (3.0 * f2 - 2.0 * f);
    slope = u0 > 0.0 && u0 < top ? du * inv_step : 0.0;
    LRP_PRECISE float v = y0 + d * (3.0 * f2 - 2.0 * f3) + m0 * (f3 - 2.0 * f2 + f) + m1 * (f3 - f2);
    return v;
}

// ---- The palette (eval/palette_math.h; eq. M18)

// mirrors: normal_cdf_pdf (eval/palette_math.h): Phi(z) and phi(z), Abramowitz & Stegun 7.1.26
void lrp_normal_cdf_pdf(float z, LRP_OUT float cdf, LRP_OUT float pdf) {
    float g = LRP_EXP_NEG(0.5 * z * z);
    LRP_PRECISE float t = 1.0 / (1.0 + LRP_CDF_P * LRP_INV_SQRT2 * abs(z));
    LRP_PRECISE float poly = t * (LRP_CDF_A0 + t * (LRP_CDF_A1 + t * (LRP_CDF_A2 + t * (LRP_CDF_A3 + t * LRP_CDF_A4))));
    LRP_PRECISE float tail = 0.5 * poly * g;
    cdf = z >= 0.0 ? 1.0 - tail : tail;
    pdf = LRP_INV_SQRT2PI * g;
}
