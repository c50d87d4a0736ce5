// SPDX-License-Identifier: BSD-3-Clause
// Turbulence (eq. M13): n_R is read at x + sigma (n_T1(x), n_T2(x)), n_T the model's
// unit-variance noise with the example's spectrum.
#pragma once

#include <lrp/evaluate.h>

namespace lrp {

// The displacement sigma (n_T1, n_T2) at (x, y), zero without turbulence. `jacobian`, if not
// null, receives d(dx)/dx, d(dx)/dy, d(dy)/dx, d(dy)/dy (for the chain rule of eq. M21).
void turbulence_offset(const Model& model, uint32_t seed, float sigma, double x, double y, double& dx, double& dy,
                       float* jacobian = nullptr);

}  // namespace lrp
