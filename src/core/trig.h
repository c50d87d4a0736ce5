// SPDX-License-Identifier: BSD-3-Clause
// The reference evaluator's cosine and sine of an argument in cycles (docs/method.md, section 8),
// computed the way the mirrors compute them (glsl/lrp.glsl, osl/lrp_eval.h), operation for
// operation: the argument reduced in cycles exactly, before any rounding of 2 pi (u = a minus its
// integer part, exact in float), then w = |u|, t = w - 1/2 (exact for w >= 1/4), and
// cos(2 pi a) = -cos(2 pi t), sin(2 pi a) = -sign(u) sin(2 pi t) for t in [-1/2, 1/2]: an even
// polynomial of degree 12 and an odd one of degree 13 in t (least squares on Chebyshev nodes;
// errors 1.1e-8 and 1.2e-9 before float rounding). The value depends on the fractional part only,
// so precision does not decay with |a|, and the mirrors' cosines are the reference's bits where
// they do not fuse a multiply-add.
#pragma once

namespace lrp {

// The polynomials' coefficients, highest degree first (Horner in s = t^2; the sine's times t).
// The mirrors get them from here (mirror/mirror_constants.cpp writes them into their sources).
constexpr float kCosCyclesPoly[7] = {6.5286133689065426f,  -25.967568453888838f, 60.16762307740003f,
                                     -85.450138612312159f, 64.939117412054173f,  -19.739204498556937f,
                                     0.99999998905634946f};
constexpr float kSinCyclesPoly[7] = {3.199319850782286f,   -14.868308506492342f, 42.016071681222641f,
                                     -76.701537113779239f, 81.605023601514517f,  -41.341697037185568f,
                                     6.2831852724400239f};

inline float cos_cycles(float a) {
    const float u = a - float(int(a));
    const float w = u < 0.0f ? -u : u;
    const float t = w - 0.5f;
    const float s = t * t;
    float p = kCosCyclesPoly[0];
    for (int i = 1; i < 7; ++i) p = p * s + kCosCyclesPoly[i];
    return -p;
}

inline float sin_cycles(float a) {
    const float u = a - float(int(a));
    const float w = u < 0.0f ? -u : u;
    const float t = w - 0.5f;
    const float s = t * t;
    float p = kSinCyclesPoly[0];
    for (int i = 1; i < 7; ++i) p = p * s + kSinCyclesPoly[i];
    const float v = t * p;
    return u < 0.0f ? v : -v;
}

}  // namespace lrp
