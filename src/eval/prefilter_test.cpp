// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/prefilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include <lrp/analysis.h>
#include "src/eval/random_phase.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

using test::analysed;

// The prepared view of (seed, layer) under a footprint of w x w texture units.
EvalPlan plan(const Model& m, uint32_t seed, Layer layer, double w = 0) {
    EvalParams p{seed, layer};
    p.footprint = {float(w), float(w)};
    return prepare_eval(m, p);
}

TEST(Prefilter, ResponseIsTheGaussianOfTheBoxVariance) {
    EXPECT_EQ(footprint_attenuation(Footprint{}, 0.3f, -0.2f), 1.0f);
    EXPECT_EQ(footprint_attenuation(Footprint{2, 2}, 0.0f, 0.0f), 1.0f);
    // exp(-2 pi^2 sigma^2 f^2) with sigma^2 = w^2 / 12, per axis.
    for (float f : {0.05f, 0.125f, 0.25f})
        EXPECT_NEAR(footprint_attenuation(Footprint{2, 4}, f, f),
                    std::exp(-2 * kPiD * kPiD * (4.0 / 12 + 16.0 / 12) * f * f), 1e-6);
    // Its main lobe follows the box's sinc: within 0.03 up to half the box's first zero.
    for (float f = 0; f <= 0.25f; f += 0.01f) {
        const double sinc = f == 0 ? 1.0 : std::sin(kPiD * f * 2) / (kPiD * f * 2);
        EXPECT_NEAR(footprint_attenuation(Footprint{2, 0}, f, 0.0f), sinc, 0.03) << f;
    }
    // Negligible responses are exactly 0, so that both engines skip the same cosines.
    EXPECT_EQ(footprint_attenuation(Footprint{8, 8}, 0.31f, 0.27f), 0.0f);
    EXPECT_GT(footprint_attenuation(Footprint{8, 8}, 0.1f, 0.1f), 0.0f);
}

// A plan without a footprint is the point-sampled texture, bit for bit, and a default plan.
TEST(Prefilter, NoFootprintChangesNothing) {
    const Model m = analysed(test::palette_texture(96, 2), 0.3);
    EvalPlan p;
    p.params = EvalParams{3, Layer::All};
    const EvalPlan q = plan(m, 3, Layer::All);
    EXPECT_EQ(q.residual_variance[0], 0.0f);
    for (uint32_t c = 0; c < kMaxChannels; ++c) {
        EXPECT_FALSE(q.structure_table[c] || q.entry_attenuation[c]);
        EXPECT_EQ(q.skipped_strata[c], 0u);
    }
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
        const EvalPlan point = plan(m, 5, Layer::All), box = plan(m, 5, Layer::All, w);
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
                    s += g * evaluate_channel(m, point, 0, x + dx, y + dy), ws += g;
                }
            avg[i] = s / ws;
            const double d = evaluate_channel(m, box, 0, x, y) - avg[i];
            err2 += d * d;
            mean += avg[i];
        }
        mean /= points;
        for (double a : avg) var += (a - mean) * (a - mean);
        const double rel = std::sqrt(err2 / var);
        std::printf("[prefilter] footprint %.0f px: RMS(prefiltered - supersampled filter) / std = %.3f\n", w, rel);
        EXPECT_LT(rel, 0.05) << w;
    }
}

// Eq. M18: the residual variance is what the box removed from each channel.
TEST(Prefilter, ResidualVarianceIsTheVarianceRemoved) {
    const Model m = analysed(test::palette_texture(128, 5), 0.3);
    for (double w : {2.0, 6.0}) {
        const EvalPlan point = plan(m, 1, Layer::All), box = plan(m, 1, Layer::All, w);
        for (uint32_t c = 0; c < 2; ++c) {
            double s0 = 0, q0 = 0, s1 = 0, q1 = 0;
            const int n = 20000;
            for (int i = 0; i < n; ++i) {
                const double x = 7.31 * (i % 150) + 0.37 * (i / 150), y = 6.77 * (i / 150) + 0.11 * i;
                const double a = evaluate_channel(m, point, c, x, y), b = evaluate_channel(m, box, c, x, y);
                s0 += a, q0 += a * a, s1 += b, q1 += b * b;
            }
            const double removed = (q0 / n - (s0 / n) * (s0 / n)) - (q1 / n - (s1 / n) * (s1 / n));
            std::printf("[prefilter] box %.0f px channel %u: residual %.4f, measured removed %.4f\n", w, c,
                        box.residual_variance[c], removed);
            EXPECT_NEAR(box.residual_variance[c], removed, 0.1 * removed + 0.005);
        }
    }
}

// Eq. M19: a stratum whose cells are smaller than the footprint is left out when what the
// footprint leaves of it is below 1e-3 of the channel's variance, and all of its variance goes
// to the residual; the engines skip it as if it were absent.
TEST(Prefilter, UnresolvedStrataAreLeftOut) {
    const Model m = analysed(test::palette_texture(128, 5), 0.0);
    const Channel& ch = m.channels[0];
    int left_out = 0, kept_unresolved = 0;
    for (const Stratum& st : ch.strata)
        for (double r : {0.9, 1.01, 2.0, 4.0, 8.0}) {
            const Footprint fp{float(r * st.delta), float(r * st.delta)};
            double kept = 0;
            for (uint32_t k = st.first; k < st.first + st.count; ++k)
                for (uint32_t e = 0; e < m.table_size; ++e) {
                    const float* f = &ch.frequency[(size_t(k) * m.table_size + e) * 2];
                    const double h = std::exp(-double(kFilterExponent) * fp.x * fp.x * (f[0] * f[0] + f[1] * f[1]));
                    kept += 0.5 * ch.amplitude[k] * ch.amplitude[k] * (h < 1e-3 ? 0.0 : h * h) / m.table_size;
                }
            const bool expected = kept == 0 || (r > 1 && kept < 1e-3 * ch.variance);
            EXPECT_EQ(stratum_skipped(m, ch, st, fp, entry_attenuation(m, ch, fp)), expected)
                << st.delta << " " << r << " " << kept;
            left_out += expected && kept > 0;
            kept_unresolved += !expected && r > 1;
        }
    EXPECT_GT(left_out, 0);  // the rule is exercised both ways
    EXPECT_GT(kept_unresolved, 0);
    EXPECT_FALSE(stratum_skipped(m, ch, ch.strata.back(), Footprint{}, entry_attenuation(m, ch, Footprint{})));

    // A footprint that leaves out the finest stratum: its whole variance in the residual, and
    // the value is the other strata's.
    const Stratum& fine = ch.strata.back();
    float w = fine.delta;
    while (!stratum_skipped(m, ch, fine, Footprint{w, w}, entry_attenuation(m, ch, Footprint{w, w}))) w *= 1.25f;
    const EvalPlan p = plan(m, 1, Layer::Noise, w);
    double skipped = 0;
    for (uint32_t s = 0; s < ch.strata.size(); ++s)
        if ((p.skipped_strata[0] >> s) & 1U)
            for (uint32_t k = ch.strata[s].first; k < ch.strata[s].first + ch.strata[s].count; ++k)
                skipped += 0.5 * ch.amplitude[k] * ch.amplitude[k];
    EXPECT_GT(skipped, 0.0);
    EXPECT_GE(double(p.residual_variance[0]), skipped * (1 - 1e-6));
    for (int i = 0; i < 50; ++i) {
        const double x = 13.7 * i, y = 5.3 * i;
        float rest = 0;
        for (uint32_t s = 0; s < ch.strata.size(); ++s)
            if (!((p.skipped_strata[0] >> s) & 1U)) rest += stratum_value(m, ch, 0, s, 1, x, y, p.params.footprint);
        EXPECT_EQ(random_phase_value(m, ch, 0, 1, x, y, p.params.footprint, p.skipped_strata[0]), rest);
        EXPECT_EQ(evaluate_channel(m, p, 0, x, y), ch.mean + rest);
    }
}

}  // namespace
}  // namespace lrp
