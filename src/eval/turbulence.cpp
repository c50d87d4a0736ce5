// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/turbulence.h"

#include "src/core/hash.h"
#include "src/eval/random_phase.h"

namespace lrp {

void turbulence_offset(const Model& model, uint32_t seed, float sigma, double x, double y, double& dx, double& dy,
                       float* jacobian) {
    dx = dy = 0.0;
    if (jacobian) jacobian[0] = jacobian[1] = jacobian[2] = jacobian[3] = 0.0f;
    if (!(sigma > 0.0f) || model.turbulence.strata.empty()) return;
    float g1[2], g2[2];
    dx = double(sigma) *
         random_phase_value(model, model.turbulence, kTurbulenceChannelX, seed, x, y, {}, 0, jacobian ? g1 : nullptr);
    dy = double(sigma) *
         random_phase_value(model, model.turbulence, kTurbulenceChannelY, seed, x, y, {}, 0, jacobian ? g2 : nullptr);
    if (jacobian)
        jacobian[0] = sigma * g1[0], jacobian[1] = sigma * g1[1], jacobian[2] = sigma * g2[0],
        jacobian[3] = sigma * g2[1];
}

}  // namespace lrp
