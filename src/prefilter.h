// SPDX-License-Identifier: BSD-3-Clause
// Analytic band-limiting of a coarse view (a MIP level): a pixel covering a box of the texture
// shows the box average, which for a sum of cosines is each cosine times the box's spectrum
// (eq. M17, docs/method.md). A coarse pixel so costs what a fine one costs, and never aliases
// more than the box filter a MIP chain is built with.
#pragma once

#include <cmath>
#include <vector>

#include "evaluate.h"
#include "model.h"
#include "window.h"

namespace lrp {

// Spectrum of a unit-area box of width w (texture units) at frequency f (cycles per unit):
// sin(pi f w) / (pi f w); exactly 1 for w = 0.
inline float box_response(float f, float w) {
    const float a = kPi * f * w;
    return std::fabs(a) < 1.0e-4f ? 1.0f - a * a * (1.0f / 6.0f) : std::sin(a) / a;
}

// Attenuations below this are 0: such a cosine keeps under 1e-6 of its variance, and the
// engines skip it, which bounds what a coarse pixel costs (eq. M17).
constexpr float kNegligibleAttenuation = 1.0e-3f;

// Attenuation of a cosine of frequency (fx, fy) under `fp` (eq. M17); exactly 1 without one,
// exactly 0 where negligible.
inline float box_attenuation(Footprint fp, float fx, float fy) {
    if (!fp.active()) return 1.0f;
    const float h = box_response(fx, fp.x) * box_response(fy, fp.y);
    return std::fabs(h) < kNegligibleAttenuation ? 0.0f : h;
}

// `params` for pixels that each cover (wx, wy) texture units: the footprint set, and per channel
// the variance of the layers in `params.layer` that the box removes (eq. M18): sum over cosines
// of A^2 / 2 (1 - E[H^2]), E over the frequencies a cosine can draw. wx = wy = 0 gives point
// samples (and zero residual variance).
EvalParams prefiltered_params(const Model& model, const EvalParams& params, double wx, double wy);

// The same for a chain of footprints (a MIP chain), sharing the work that does not depend on
// the footprint.
std::vector<EvalParams> prefiltered_params(const Model& model, const EvalParams& params,
                                           const std::vector<Footprint>& footprints);

}  // namespace lrp
