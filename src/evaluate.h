// SPDX-License-Identifier: BSD-3-Clause
// The reference evaluator: eq. (1) at one point, written plainly. It is the ground truth every
// faster engine and every shader mirror (GLSL, OSL) is tested against; change it only together
// with them and with docs/method.md.
#pragma once

#include <cstdint>

#include "model.h"

namespace lrp {

// Stream tag of (channel, stratum) in the cell hash: distinct grids draw distinct randomness.
inline uint32_t stratum_stream(uint32_t channel, uint32_t stratum) { return channel * 64U + stratum; }

// n(x) for one channel at texture position (x, y) (1 unit = 1 input pixel), mean included.
// A pure function of (model, seed, x, y). `model` must validate.
float evaluate_channel(const Model& model, uint32_t channel, uint32_t seed, double x, double y);

// All channels at (x, y) into out[0 .. channels).
void evaluate(const Model& model, uint32_t seed, double x, double y, float* out);

}  // namespace lrp
