// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/window.h"

namespace lrp {

double window_integral() {
    // Midpoint rule on [-1, 1]; the integrand is smooth (C1 at the ends), 1e-9 accurate here.
    const int steps = 1 << 16;
    double sum = 0;
    for (int i = 0; i < steps; ++i) {
        double t = -1.0 + 2.0 * (i + 0.5) / steps;
        double c = std::cos(0.5 * kPiD * t);
        sum += std::sin(0.5 * kPiD * c * c);
    }
    return sum * 2.0 / steps;
}

}  // namespace lrp
