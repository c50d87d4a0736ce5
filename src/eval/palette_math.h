// SPDX-License-Identifier: BSD-3-Clause
// The arithmetic of the expected palette colour (eq. M18), once: the scalar evaluator
// (palette_eval.cpp) and the vectorised engine kernel (src/engine/palette_kernels.cpp) both call
// these, so both round alike. Plain operations only (no libm, selects instead of branches), so
// that a loop over pixels calling them vectorises at any ISA and every path gives the same bits.
#pragma once

#include <cstdint>
#include <cstring>

#include <lrp/model.h>

#include "src/eval/value_table.h"

namespace lrp {

// The constants of exp_neg() and normal_cdf_pdf(), named once: the mirrors get them from here
// (mirror/mirror_constants.cpp).
constexpr float kExpNegLimit = 80.0f;  // exp(-80) = 1.8e-35
constexpr float kLog2E = 1.44269504088896341f, kLn2 = 0.69314718055994531f;
constexpr float kCdfP = 0.3275911f;  // A&S 7.1.26's p
constexpr float kCdfA[5] = {0.254829592f, -0.284496736f, 1.421413741f, -1.453152027f, 1.061405429f};
constexpr float kInvSqrt2 = 0.70710678118654752f, kInvSqrt2Pi = 0.39894228040143268f;

// exp(-e) for e >= 0 in float, exactly 0 above e = 80 (exp(-80) = 1.8e-35: no subnormal ever
// enters the sums, which some processors compute slowly): 2^-n times 2^(n - y),
// y = e log2 e, n = nearbyint(y) (floor does not vectorise under IEEE traps), the second factor
// by its Taylor series to degree 8 on |x| <= ln2 / 2 (relative error below 1e-8).
__attribute__((always_inline)) inline float exp_neg(float e) {
    const float y = (e < kExpNegLimit ? e : kExpNegLimit) * kLog2E;
    const float n = __builtin_nearbyintf(y);  // builtins: <cmath>'s wrappers need not inline
    const float x = (n - y) * kLn2;
    float p = 1.0f / 40320;
    p = p * x + 1.0f / 5040, p = p * x + 1.0f / 720, p = p * x + 1.0f / 120, p = p * x + 1.0f / 24;
    p = p * x + 1.0f / 6, p = p * x + 0.5f, p = p * x + 1.0f, p = p * x + 1.0f;
    const int32_t bits = (127 - int32_t(n)) << 23;  // 2^-n, n in [0, 115]
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    const float value = p * scale;
    return e < kExpNegLimit ? value : 0.0f;
}

// Standard normal CDF Phi(z) and density phi(z) together: Abramowitz & Stegun 7.1.26 for the
// tail, 0.5 erfc(|z| / sqrt 2) = 0.5 t P(t) exp(-z^2 / 2), t = 1 / (1 + p |z| / sqrt 2),
// absolute error below 1.5e-7 (measured in palette_eval_test.cpp).
__attribute__((always_inline)) inline void normal_cdf_pdf(float z, float& cdf, float& pdf) {
    const float g = exp_neg(0.5f * z * z);
    const float t = 1.0f / (1.0f + kCdfP * kInvSqrt2 * __builtin_fabsf(z));
    const float poly = t * (kCdfA[0] + t * (kCdfA[1] + t * (kCdfA[2] + t * (kCdfA[3] + t * kCdfA[4]))));
    const float tail = 0.5f * poly * g;  // P(Z > |z|)
    // Both sides computed first: a select, not a branch (FP operations are not speculated).
    const float upper = 1.0f - tail;
    cdf = z >= 0.0f ? upper : tail;
    pdf = kInvSqrt2Pi * g;
}

// The per-view constants of the expectation: 1 / s_I, s_v and 1 / s_v (both s > 0).
struct PaletteSpread {
    float inv_sd_i, sd_v, inv_sd_v;
};

// A variance of 0 on one channel: the step (index) or the clamp (coordinate) taken exactly, by
// the smallest variance that leaves each Phi exactly 0 or 1 at float precision: none of the
// palette's bounds sits within 1e-30 of a texel value that matters.
constexpr float kTinyVariance = 1e-30f;

// The coordinate tables of a palette as one view reads them (eqs. M22, M23): per colour, the
// model's table, or its expectation under the view's residual variance; none (`present` false)
// for a model without them, whose coordinate is clamped instead.
struct CoordinateLookups {
    bool present = false;
    ValueLookup k[kMaxPaletteColours];
};

// Colour k of a palette of `colours`, as the expectation reads it.
struct PaletteEntry {
    bool last;          // the brightest colour: no threshold above it
    float t, lo, hi;    // threshold t_k (unused when last), v_min_k, v_max_k
    float d[3], v[3];   // D_k, V_k
    ValueLookup table;  // the coordinate's table, when the palette has them
};
inline PaletteEntry palette_entry(const Palette& p, const CoordinateLookups& tables, uint32_t k, uint32_t colours) {
    PaletteEntry e;
    e.last = k + 1 == colours;
    e.t = e.last ? 0.0f : p.threshold[k], e.lo = p.v_min[k], e.hi = p.v_max[k];
    for (int j = 0; j < 3; ++j) e.d[j] = p.colour[3 * k + j], e.v[j] = p.variation[3 * k + j];
    if (tables.present) e.table = tables.k[k];
    return e;
}

// The coordinate colour k shows (eq. M16, or M22 with a table): table(v), else clamp(v, lo, hi).
template <bool kTable>
__attribute__((always_inline)) inline float palette_coordinate(const PaletteEntry& c, float v) {
    if constexpr (kTable) {
        return table_value(c.table, v);
    } else {
        const float up = v < c.lo ? c.lo : v;
        return c.hi < up ? c.hi : up;  // std::min(std::max(v, lo), hi)
    }
}

// Colour k's share of a texel and its expected colour (eq. M18), added to acc0..2: the index
// I ~ N(i, s_I^2) falls in (t_(k-1), t_k] with probability P_k = Phi(t_k) - Phi(t_(k-1)) (colour k
// shows there: palette_colour counts thresholds below I), and the coordinate v ~ N(v, s_v^2)
// clamped to [v_min_k, v_max_k] has the mean
//   E[clamp(v, a, b)] = a Phi(za) + b (1 - Phi(zb)) + v (Phi(zb) - Phi(za)) + s (phi(za) - phi(zb)),
// or with a coordinate table (kTable) the expectation that table already holds (eq. M23).
// `below` carries Phi(t_(k-1)) from one colour to the next (0 before the first).
template <bool kTable>
__attribute__((always_inline)) inline void expected_colour_term(const PaletteEntry& c, const PaletteSpread& q, float i,
                                                                float v, float& below, float& acc0, float& acc1,
                                                                float& acc2) {
    float upto = 1.0f, unused;
    normal_cdf_pdf((c.t - i) * q.inv_sd_i, upto, unused);
    upto = c.last ? 1.0f : upto;
    const float gain = upto - below, share = gain > 0.0f ? gain : 0.0f;
    below = upto > below ? upto : below;
    float e;
    if constexpr (kTable) {
        e = table_value(c.table, v);
    } else {
        float ca, pa, cb, pb;
        normal_cdf_pdf((c.lo - v) * q.inv_sd_v, ca, pa);
        normal_cdf_pdf((c.hi - v) * q.inv_sd_v, cb, pb);
        e = c.lo * ca + c.hi * (1.0f - cb) + v * (cb - ca) + q.sd_v * (pa - pb);
    }
    acc0 = acc0 + share * (c.d[0] + e * c.v[0]);
    acc1 = acc1 + share * (c.d[1] + e * c.v[1]);
    acc2 = acc2 + share * (c.d[2] + e * c.v[2]);
}

}  // namespace lrp
