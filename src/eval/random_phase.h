// SPDX-License-Identifier: BSD-3-Clause
// The random-phase noise of eq. (1) at one point, written plainly: the reference the fast
// engine and the mirrors follow (docs/method.md, sections 1-8).
#pragma once

#include <cstdint>

#include <lrp/evaluate.h>

namespace lrp {

// Stratum `s` of channel `ch` (whose hash streams are those of `channel`) at (x, y): the 2 x 2
// cells around the point and their cosines. Under a footprint each cosine is attenuated by its
// table entry's response (eq. M17), negligible ones skipped. `gradient`, if not null, receives
// d/dx and d/dy (eq. M21).
float stratum_value(const Model& model, const Channel& ch, uint32_t channel, uint32_t s, uint32_t seed, double x,
                    double y, Footprint footprint = {}, float* gradient = nullptr);

// Eq. (1) without the mean: every stratum whose bit is not set in `skipped` (eqs. M17, M19).
float random_phase_value(const Model& model, const Channel& ch, uint32_t channel, uint32_t seed, double x, double y,
                         Footprint footprint = {}, uint64_t skipped = 0, float* gradient = nullptr);

}  // namespace lrp
