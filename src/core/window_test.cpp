// SPDX-License-Identifier: BSD-3-Clause
#include "core/window.h"

#include <gtest/gtest.h>

namespace lrp {
namespace {

TEST(Window, PowerComplementaryAcrossTheCell) {
    for (int i = 0; i <= 1000; ++i) {
        float t = i / 1000.0f;
        float a, b;
        window_pair(t, a, b);
        EXPECT_NEAR(a * a + b * b, 1.0f, 2e-6f) << "t = " << t;
        EXPECT_NEAR(a, window_1d(t), 2e-6f);
        EXPECT_NEAR(b, window_1d(1.0f - t), 2e-6f);
        EXPECT_NEAR(b, window_1d(t - 1.0f), 2e-6f);
    }
}

TEST(Window, ShapeSupportAndSymmetry) {
    EXPECT_FLOAT_EQ(window_1d(0.0f), 1.0f);
    EXPECT_EQ(window_1d(1.0f), 0.0f);
    EXPECT_EQ(window_1d(-1.5f), 0.0f);
    for (int i = 1; i < 100; ++i) {
        float t = i / 100.0f;
        EXPECT_FLOAT_EQ(window_1d(t), window_1d(-t));
        EXPECT_LT(window_1d(t), window_1d(t - 0.01f));  // decreasing away from the centre
    }
    // C1 at the support's edge: the slope tends to 0.
    EXPECT_LT((window_1d(0.999f) - window_1d(1.0f)) / 0.001f, 0.01f);
}

TEST(Window, IntegralMatchesSimpsonRule) {
    const int n = 2000;
    double h = 2.0 / n, s = 0;
    for (int i = 0; i <= n; ++i) {
        double w = window_1d(float(-1.0 + i * h));
        s += w * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    EXPECT_NEAR(window_integral(), s * h / 3, 1e-5);
    // The squared window integrates to one cell: what makes the sum of squares exactly 1.
    double s2 = 0;
    for (int i = 0; i <= n; ++i) {
        double w = window_1d(float(-1.0 + i * h));
        s2 += w * w * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
    }
    EXPECT_NEAR(s2 * h / 3, 1.0, 1e-5);
}

}  // namespace
}  // namespace lrp
