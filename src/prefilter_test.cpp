// SPDX-License-Identifier: BSD-3-Clause
#include "prefilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "analysis.h"
#include "palette.h"
#include "synthetic.h"

namespace lrp {
namespace {

Model analysed(const Image& im, double r) {
    AnalysisOptions opt;
    opt.structure = r;
    Model m;
    std::string err;
    EXPECT_TRUE(analyze(im, opt, m, err)) << err;
    return m;
}

TEST(Prefilter, ResponseIsTheGaussianOfTheBoxVariance) {
    EXPECT_EQ(footprint_attenuation(Footprint{}, 0.3f, -0.2f), 1.0f);
    EXPECT_EQ(footprint_attenuation(Footprint{2, 2}, 0.0f, 0.0f), 1.0f);
    // exp(-2 pi^2 sigma^2 f^2) with sigma^2 = w^2 / 12, per axis.
    for (float f : {0.05f, 0.125f, 0.25f})
        EXPECT_NEAR(footprint_attenuation(Footprint{2, 4}, f, f),
                    std::exp(-2 * M_PI * M_PI * (4.0 / 12 + 16.0 / 12) * f * f), 1e-6);
    // Its main lobe follows the box's sinc: within 0.03 up to half the box's first zero.
    for (float f = 0; f <= 0.25f; f += 0.01f) {
        const double sinc = f == 0 ? 1.0 : std::sin(M_PI * f * 2) / (M_PI * f * 2);
        EXPECT_NEAR(footprint_attenuation(Footprint{2, 0}, f, 0.0f), sinc, 0.03) << f;
    }
    // Negligible responses are exactly 0, so that both engines skip the same cosines.
    EXPECT_EQ(footprint_attenuation(Footprint{8, 8}, 0.31f, 0.27f), 0.0f);
    EXPECT_GT(footprint_attenuation(Footprint{8, 8}, 0.1f, 0.1f), 0.0f);
}

// The footprint-free params are the point-sampled texture, bit for bit.
TEST(Prefilter, NoFootprintChangesNothing) {
    const Model m = analysed(test::palette_texture(96, 2), 0.3);
    EvalParams p{3, Layer::All};
    const EvalParams q = prefiltered_params(m, p, 0.0, 0.0);
    EXPECT_EQ(q.residual_variance[0], 0.0f);
    for (int i = 0; i < 200; ++i) {
        float a[3], b[3];
        evaluate(m, p, 3.7 * i, 1.3 * i, a);
        evaluate(m, q, 3.7 * i, 1.3 * i, b);
        for (int c = 0; c < 3; ++c) ASSERT_EQ(a[c], b[c]);
    }
}

// Eq. M17: a prefiltered value is the filtered texture: the point-sampled texture averaged with
// the Gaussian weights (supersampled over +-3 sigma), up to the windows' variation.
TEST(Prefilter, PrefilteredValueIsTheFilteredTexture) {
    const Model m = analysed(test::filtered_noise(128, 4, 0.3, 0.08, test::oriented_bandpass), 0.3);
    for (double w : {1.0, 3.0}) {
        const EvalParams point{5, Layer::All};
        const EvalParams box = prefiltered_params(m, point, w, w);
        const double sigma = w / std::sqrt(12.0);
        double err2 = 0, var = 0, mean = 0;
        const int points = 300, sub = 25;
        std::vector<double> avg(points);
        for (int i = 0; i < points; ++i) {
            const double x = 17.3 * i + 0.5, y = 9.1 * i + 100.25;
            double s = 0, ws = 0;
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    const double dx = 6 * sigma * ((a + 0.5) / sub - 0.5), dy = 6 * sigma * ((b + 0.5) / sub - 0.5);
                    const double g = std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
                    s += g * evaluate_channel(m, 0, point, x + dx, y + dy), ws += g;
                }
            avg[i] = s / ws;
            const double d = evaluate_channel(m, 0, box, x, y) - avg[i];
            err2 += d * d;
            mean += avg[i];
        }
        mean /= points;
        for (double a : avg) var += (a - mean) * (a - mean);
        const double rel = std::sqrt(err2 / var);
        std::printf("[prefilter] footprint %.0f px: RMS(prefiltered - supersampled filter) / std = %.3f\n", w,
                    rel);
        EXPECT_LT(rel, 0.05) << w;
    }
}

// Eq. M18: the residual variance is what the box removed from each channel.
TEST(Prefilter, ResidualVarianceIsTheVarianceRemoved) {
    const Model m = analysed(test::palette_texture(128, 5), 0.3);
    for (double w : {2.0, 6.0}) {
        const EvalParams point{1, Layer::All};
        const EvalParams box = prefiltered_params(m, point, w, w);
        for (uint32_t c = 0; c < 2; ++c) {
            double s0 = 0, q0 = 0, s1 = 0, q1 = 0;
            const int n = 20000;
            for (int i = 0; i < n; ++i) {
                const double x = 7.31 * (i % 150) + 0.37 * (i / 150), y = 6.77 * (i / 150) + 0.11 * i;
                const double a = evaluate_channel(m, c, point, x, y), b = evaluate_channel(m, c, box, x, y);
                s0 += a, q0 += a * a, s1 += b, q1 += b * b;
            }
            const double removed = (q0 / n - (s0 / n) * (s0 / n)) - (q1 / n - (s1 / n) * (s1 / n));
            std::printf("[prefilter] box %.0f px channel %u: residual %.4f, measured removed %.4f\n", w,
                        c, box.residual_variance[c], removed);
            EXPECT_NEAR(box.residual_variance[c], removed, 0.1 * removed + 0.005);
        }
    }
}

// Eq. M18: the expected palette colour is the mean colour of Gaussian (index, coordinate).
TEST(Prefilter, ExpectedPaletteColourIsTheMonteCarloMean) {
    const Model m = analysed(test::palette_texture(96, 7), 0.0);
    ASSERT_TRUE(m.palette.present());
    std::mt19937 rng(3);
    std::normal_distribution<double> g;
    for (auto [i, v, vi, vv] : {std::array<float, 4>{0.1f, 0.3f, 0.05f, 0.2f},
                                std::array<float, 4>{-0.6f, -1.5f, 0.3f, 1.0f},
                                std::array<float, 4>{0.9f, 2.5f, 0.01f, 0.0f},
                                std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.5f}}) {
        float e[3];
        expected_palette_colour(m.palette, i, v, vi, vv, e);
        double acc[3] = {0, 0, 0};
        const int n = 400000;
        for (int k = 0; k < n; ++k) {
            float rgb[3];
            palette_colour(m.palette, float(i + std::sqrt(vi) * g(rng)), float(v + std::sqrt(vv) * g(rng)), rgb);
            for (int c = 0; c < 3; ++c) acc[c] += rgb[c];
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], acc[c] / n, 2e-3) << i << " " << v << " " << c;
    }
    float a[3], b[3];
    palette_colour(m.palette, 0.2f, 0.4f, a);
    expected_palette_colour(m.palette, 0.2f, 0.4f, 0.0f, 0.0f, b);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]);
}

}  // namespace
}  // namespace lrp
