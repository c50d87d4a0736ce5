// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/window.h"

#include <gtest/gtest.h>

#include <cmath>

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

// Eq. M12b: the shift fade's weights keep n^2 + f^2 + 2 rho n f = 1 for copies correlated by rho
// (weights summing to 1 at rho = 1, the window pair itself at rho = 0, plateaus outside the
// band), and their derivatives are those of the weights (central differences).
TEST(ShiftFade, KeepsTheVarianceOfCorrelatedCopies) {
    const float inverse = 1.0f / 0.25f;
    for (float rho : {0.0f, 0.3f, 0.72f, 1.0f})
        for (int i = 0; i <= 400; ++i) {
            const float t = float(i) / 400.0f;
            float n, f, dn, df, n1, f1;
            shift_window_pair_derivative(t, inverse, rho, n, f, dn, df);
            shift_window_pair(t, inverse, rho, n1, f1);
            EXPECT_EQ(n, n1);
            EXPECT_EQ(f, f1);
            const double var = double(n) * n + double(f) * f + 2.0 * rho * n * f;
            EXPECT_NEAR(var, 1.0, 2e-6) << "rho " << rho << " t " << t;
            if (rho == 0.0f) {
                float wn, wf;
                const float s = (t - 0.5f) * inverse + 0.5f;
                if (s > 0.0f && s < 1.0f) {
                    window_pair(s, wn, wf);
                    EXPECT_EQ(n, wn);
                    EXPECT_EQ(f, wf);
                }
            }
            if (rho == 1.0f) {
                EXPECT_NEAR(n + f, 1.0f, 2e-6);
            }
            const double h = 1e-3;
            if (std::fabs(t - 0.375) > 2 * h && std::fabs(t - 0.625) > 2 * h) {  // off the band's ends
                float na, fa, nb, fb;
                shift_window_pair(float(t + h), inverse, rho, na, fa);
                shift_window_pair(float(t - h), inverse, rho, nb, fb);
                EXPECT_NEAR(dn, (na - nb) / (2 * h), 2e-2);
                EXPECT_NEAR(df, (fa - fb) / (2 * h), 2e-2);
            }
        }
}

}  // namespace
}  // namespace lrp
