// SPDX-License-Identifier: BSD-3-Clause
// The local-noise window w of eq. (1). lrpnoise uses a separable, power-complementary window
// instead of the radial Kaiser-Bessel one (docs/method.md, section 2, eq. M2): per axis
//   w(t) = sin(pi/2 * cos^2(pi t / 2)) for |t| < 1, 0 beyond,
// t the distance to the cell centre in cells. Two cells overlap per axis, and their weights are
// sin(theta) and cos(theta) with theta = pi/2 cos^2(pi t / 2), so sum_i w_i^2 = 1 at every point:
// the variance of the noise is the same everywhere (eq. 6 holds pointwise, not only on average).
#pragma once

#include <cmath>

#include "src/core/constants.h"
#include "src/core/trig.h"

namespace lrp {

// One-axis window at signed distance t (in cells) from its cell centre.
inline float window_1d(float t) {
    float a = std::fabs(t);
    if (a >= 1.0f) return 0.0f;
    float c = std::cos(0.5f * kPi * a);
    return std::sin(0.5f * kPi * c * c);
}

// Weights of the two cells overlapping a point on one axis: `near` for the cell whose centre is
// at distance t in [0, 1) before the point, `far` for the next one (distance 1 - t).
// near^2 + far^2 = 1 exactly in real arithmetic. In cycles, with the evaluator's cosine and sine
// (core/trig.h), as the mirrors compute them: cos(pi t / 2) = cos_cycles(t / 4), and
// theta / (2 pi) = cos^2(pi t / 2) / 4.
inline void window_pair(float t, float& near_w, float& far_w) {
    const float c = cos_cycles(0.25f * t);
    const float q = 0.25f * c * c;
    near_w = sin_cycles(q);
    far_w = cos_cycles(q);
}

// The same and their derivatives with respect to t (eq. M21): theta'(t) = -(pi^2 / 4) sin(pi t),
// near' = cos(theta) theta', far' = -sin(theta) theta'. Both vanish at t = 0 and 1 (w is C1).
inline void window_pair_derivative(float t, float& near_w, float& far_w, float& near_d, float& far_d) {
    window_pair(t, near_w, far_w);
    const float dtheta = -0.25f * kPi * kPi * sin_cycles(0.5f * t);
    near_d = far_w * dtheta;
    far_d = -near_w * dtheta;
}

// The cross-fade of random shifting (eq. M12, docs/method.md): the window pair squeezed into a
// transition of `fade` cells (a share of the cell, 0 < fade <= 1) centred on the border between
// two shift cells (t = 1/2), weight 1 / 0 elsewhere; `inverse` is 1 / fade, computed once by the
// caller (the mirrors receive it as the CPU rounds it). The supplement switches copies hard at the
// border; a narrow fade hides that seam while most of each cell shows one copy, crisp (a fade
// over the whole cell would ghost 2 x 2 copies nearly everywhere, at 4x the cost).
// kShiftTransition is the share a grid without lattice takes.
constexpr float kShiftTransition = 0.25f;

// The fade keeps the variance of copies that correlate by `rho` (the grid's measured correlation
// of neighbouring copies, in [0, 1]; eq. M12b): the power-complementary pair (n, f), n^2 + f^2 =
// 1, divided by sqrt(1 + 2 rho n f), so that n^2 + f^2 + 2 rho n f = 1. rho = 0 gives the pair
// itself (decorrelated copies); rho = 1 gives weights summing to 1 (copies that agree, as
// copies lined up on a lattice nearly do, keep their values instead of gaining up to sqrt 2).
inline float shift_fade_gain(float rho, float near_w, float far_w) {
    return 1.0f / std::sqrt(1.0f + 2.0f * rho * near_w * far_w);
}

inline void shift_window_pair(float t, float inverse, float rho, float& near_w, float& far_w) {
    const float s = (t - 0.5f) * inverse + 0.5f;
    if (s <= 0.0f) {
        near_w = 1.0f, far_w = 0.0f;
    } else if (s >= 1.0f) {
        near_w = 0.0f, far_w = 1.0f;
    } else {
        window_pair(s, near_w, far_w);
        const float k = shift_fade_gain(rho, near_w, far_w);
        near_w *= k, far_w *= k;
    }
}

// The same and the derivatives with respect to t (0 on the plateaus; ds/dt = 1 / fade in the
// fade; with k = (1 + 2 rho n f)^-1/2, k' = -rho (n' f + n f') k^3).
inline void shift_window_pair_derivative(float t, float inverse, float rho, float& near_w, float& far_w, float& near_d,
                                         float& far_d) {
    const float s = (t - 0.5f) * inverse + 0.5f;
    if (s <= 0.0f) {
        near_w = 1.0f, far_w = 0.0f, near_d = far_d = 0.0f;
    } else if (s >= 1.0f) {
        near_w = 0.0f, far_w = 1.0f, near_d = far_d = 0.0f;
    } else {
        window_pair_derivative(s, near_w, far_w, near_d, far_d);
        near_d *= inverse, far_d *= inverse;
        const float k = shift_fade_gain(rho, near_w, far_w);
        const float dk = -rho * (near_d * far_w + near_w * far_d) * (k * k * k);
        near_d = near_d * k + near_w * dk, far_d = far_d * k + far_w * dk;
        near_w *= k, far_w *= k;
    }
}

// Integral of window_1d over [-1, 1] (in cells), computed once by the midpoint rule; it sets the
// window's equivalent bandwidth and with it Delta (docs/method.md, eq. M5).
double window_integral();

}  // namespace lrp
