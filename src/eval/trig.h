// SPDX-License-Identifier: BSD-3-Clause
// The reference evaluator's cosine and sine: the argument reduced in cycles first, as the
// mirrors do (docs/method.md, section 8), so the value depends on the fractional part only and
// float precision does not decay with |a| (real GPUs' cos is only accurate near [-pi, pi]).
#pragma once

#include <cmath>

#include "core/constants.h"

namespace lrp {

inline float cos_cycles(float a) { return std::cos(kTwoPi * (a - std::floor(a))); }
inline float sin_cycles(float a) { return std::sin(kTwoPi * (a - std::floor(a))); }

}  // namespace lrp
