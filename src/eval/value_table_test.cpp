// SPDX-License-Identifier: BSD-3-Clause
// The value tables (eqs. M22, M23): the interpolant, its slope, and its expectation under a
// Gaussian.
#include "src/eval/value_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace lrp {
namespace {

// A table shaped as real ones are: steep in one tail, flat stretches (an 8-bit example's codes).
ValueTable skewed_table() {
    ValueTable t;
    t.z_lo = -4.2f, t.z_hi = 4.2f;
    for (int k = 0; k < 256; ++k) {
        const double z = -4.2 + 8.4 * k / 255.0;
        t.y.push_back(float(0.05 + 0.1 * std::exp(0.6 * z) + (k > 100 && k < 120 ? 0.0 : 0.002 * k)));
    }
    for (size_t k = 1; k < t.y.size(); ++k) t.y[k] = std::max(t.y[k], t.y[k - 1]);
    for (int k = 100; k < 120; ++k) t.y[k] = t.y[100];  // a flat run
    for (size_t k = 1; k < t.y.size(); ++k) t.y[k] = std::max(t.y[k], t.y[k - 1]);
    return t;
}

TEST(ValueTable, PassesThroughItsKnotsMonotoneAndFlatBeyond) {
    const ValueTable t = skewed_table();
    const ValueLookup l = value_lookup(t);
    const double step = (double(t.z_hi) - t.z_lo) / 255.0;
    for (int k = 0; k < 256; ++k) EXPECT_NEAR(table_value(l, float(t.z_lo + step * k)), t.y[k], 2e-6) << k;
    float previous = table_value(l, -10.0f);
    EXPECT_EQ(previous, t.y.front());
    EXPECT_EQ(table_value(l, 10.0f), t.y.back());
    for (int i = 0; i <= 20000; ++i) {
        const float v = table_value(l, float(-5.0 + 10.0 * i / 20000.0));
        ASSERT_GE(v, previous) << i;
        previous = v;
    }
}

// The slope is the derivative of the value: its integral over each knot interval (Simpson, 64
// steps, in double) is the value's change there, and it is continuous at the knots (C1).
TEST(ValueTable, SlopeIsTheDerivative) {
    const ValueTable t = skewed_table();
    const ValueLookup l = value_lookup(t);
    const double step = (double(t.z_hi) - t.z_lo) / 255.0, range = t.y.back() - t.y.front();
    auto slope_at = [&](double z) {
        float s;
        table_value(l, float(z), &s);
        return double(s);
    };
    double worst = 0, jump = 0, rms = 0;
    for (int k = 0; k < 255; ++k) {
        const double a = t.z_lo + step * k, b = a + step;
        double sum = slope_at(a) + slope_at(b);
        for (int i = 1; i < 64; ++i) sum += (i % 2 ? 4.0 : 2.0) * slope_at(a + (b - a) * i / 64);
        const double integral = sum * (b - a) / (3 * 64);
        worst = std::max(worst, std::fabs(integral - (double(table_value(l, float(b))) - table_value(l, float(a)))));
        rms += slope_at(a + 0.5 * step) * slope_at(a + 0.5 * step) / 255;
    }
    rms = std::sqrt(rms);
    for (int k = 1; k < 255; ++k) {  // either side of each knot, a few float steps away
        const float z = float(t.z_lo + step * k);
        jump = std::max(jump, std::fabs(slope_at(std::nextafter(std::nextafter(z, -9.0f), -9.0f)) -
                                        slope_at(std::nextafter(std::nextafter(z, 9.0f), 9.0f))));
    }
    std::printf(
        "[value table] slope integrated against the value: largest difference %.2e of the range; largest "
        "change across a knot %.2e of the RMS slope\n",
        worst / range, jump / rms);
    EXPECT_LE(worst, 1e-5 * range);
    EXPECT_LE(jump, 1e-3 * rms);
}

// Eq. M23 against a Monte Carlo expectation of the (linear) table under N(z, s^2).
TEST(ValueTable, SmoothedIsTheExpectation) {
    const ValueTable t = skewed_table();
    ValueTable linear = t;
    std::mt19937 rng(7);
    std::normal_distribution<double> g;
    for (double variance : {0.01, 0.25, 1.0}) {
        const ValueTable s = smoothed_value_table(t, variance);
        ASSERT_GE(s.y.size(), t.y.size());
        const ValueLookup ls = value_lookup(s);
        double worst = 0;
        for (double z : {-5.0, -2.0, -0.3, 0.0, 1.1, 3.0, 4.5}) {
            double sum = 0;
            const int n = 200000;
            for (int i = 0; i < n; ++i) {
                const double x = z + std::sqrt(variance) * g(rng);
                const double u = std::clamp((x - t.z_lo) / ((double(t.z_hi) - t.z_lo) / 255.0), 0.0, 255.0);
                const int k = std::min(int(u), 254);
                sum += t.y[k] + (u - k) * (t.y[k + 1] - t.y[k]);
            }
            worst = std::max(worst, std::fabs(sum / n - table_value(ls, float(z))));
        }
        std::printf("[value table] variance %.2f: smoothed against Monte Carlo, largest difference %.2e\n", variance,
                    worst);
        EXPECT_LE(worst, 2e-3 * (t.y.back() - t.y.front()));
    }
    EXPECT_EQ(smoothed_value_table(t, 0.0).y, t.y);
}

}  // namespace
}  // namespace lrp
