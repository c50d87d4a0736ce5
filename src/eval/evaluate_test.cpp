// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/evaluate.h>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <ostream>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include "src/eval/value_table.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

const Model& bandpass_model() {
    static const Model m = [] {
        Image im = test::filtered_noise(256, 9, 0.3, 0.08, test::oriented_bandpass);
        Model out;
        std::string err;
        AnalysisOptions opt;
        opt.structure = 0;  // random phase only: the statistics below are those of eq. (1)
        EXPECT_TRUE(analyze(im, opt, out, err)) << err;
        return out;
    }();
    return m;
}

TEST(Evaluate, PureFunctionOfModelSeedAndPosition) {
    const Model& m = bandpass_model();
    for (int i = 0; i < 100; ++i) {
        double x = i * 7.31, y = -i * 3.1;
        float a = evaluate_channel(m, prepare_eval(m, EvalParams{5}), 0, x, y);
        EXPECT_EQ(a, evaluate_channel(m, prepare_eval(m, EvalParams{5}), 0, x, y));
        EXPECT_NE(a, evaluate_channel(m, prepare_eval(m, EvalParams{6}), 0, x, y));
    }
}

TEST(Evaluate, APlanIsForItsModelOnly) {
    // A plan's tables are indexed by its model's strata and rasters: plan_fits() tells, and the
    // evaluators assert it where assertions are on (Debug, the sanitizer builds).
    const Model& m = bandpass_model();
    Model other = m;
    other.channels[0].strata.pop_back();
    const EvalPlan plan = prepare_eval(m, EvalParams{5});
    EXPECT_TRUE(plan_fits(m, plan));
    EXPECT_FALSE(plan_fits(other, plan));
    EXPECT_TRUE(plan_fits(other, EvalPlan{}));  // a default plan fits every model
#ifdef NDEBUG
    GTEST_SKIP() << "assertions are off in this build (NDEBUG)";
#else
    EXPECT_DEATH(evaluate_channel(other, plan, 0, 1.0, 2.0), "assertion failed: .*prepare_evals");
#endif
}

TEST(Evaluate, VarianceIsStationaryAcrossTheCell) {
    // Ensemble over seeds at fixed points: because sum_i w_i^2 = 1, the variance is the model's
    // at a cell centre, on a cell edge and in between (a radial window would swing here).
    const Model& m = bandpass_model();
    const double expected = m.channels[0].variance;
    const float d = m.channels[0].strata[0].delta;
    for (double frac : {0.0, 0.25, 0.5, 0.75}) {
        double x = (10 + 0.5 + frac) * d, y = (4 + 0.5 + frac) * d;
        double s = 0, s2 = 0;
        const int n = 6000;
        for (int seed = 0; seed < n; ++seed) {
            double v = evaluate_channel(m, prepare_eval(m, EvalParams{uint32_t(seed)}), 0, x, y) - m.channels[0].mean;
            s += v, s2 += v * v;
        }
        double var = s2 / n - (s / n) * (s / n);
        EXPECT_NEAR(var / expected, 1.0, 0.06) << "fraction " << frac;
        EXPECT_NEAR(s / n, 0.0, 4 * std::sqrt(expected / n));
    }
}

TEST(Evaluate, PrecisionHoldsFarFromTheOrigin) {
    // Phases are relative to cell centres, so the signal is as smooth at 1e8 as near 0: the
    // difference between neighbours 0.01 apart is of the same size.
    const Model& m = bandpass_model();
    auto roughness = [&](double x0) {
        double s = 0;
        for (int i = 0; i < 400; ++i) {
            double x = x0 + i * 1.37;
            s += std::fabs(evaluate_channel(m, prepare_eval(m, EvalParams{1}), 0, x + 0.01, 3.0) -
                           evaluate_channel(m, prepare_eval(m, EvalParams{1}), 0, x, 3.0));
        }
        return s / 400;
    };
    double near = roughness(0.0), far = roughness(1.0e8);
    EXPECT_GT(far, 0.5 * near);
    EXPECT_LT(far, 2.0 * near);
}

TEST(Render, RegionEqualsCropAtAnyThreadCount) {
    const Model& m = bandpass_model();
    View v;
    v.plan = prepare_eval(m, EvalParams{3});
    v.aovs.height = v.aovs.gradient = true;
    const int w = 200, h = 150, nc = int(view_channels(m, v));
    ASSERT_EQ(nc, 4);
    std::vector<float> full(size_t(w) * h * nc), region(size_t(70) * 40 * nc), one(full.size());
    render_reference(m, v, 0, 0, w, h, full.data(), 64);
    // The same pixels as a region (other origin, other tiling).
    View shifted = v;
    shifted.origin_x = 37;
    shifted.origin_y = 81;
    render_reference(m, shifted, 0, 0, 70, 40, region.data(), 16);
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 70 * nc; ++i)
            ASSERT_EQ(region[size_t(j) * 70 * nc + i], full[size_t(j + 81) * w * nc + i + 37 * nc]) << i << "," << j;
    tbb::task_arena single(1);
    single.execute([&] { render_reference(m, v, 0, 0, w, h, one.data(), 32); });
    EXPECT_EQ(one, full);
}

// Eq. M21: the analytic gradient of the height against central differences of the reference's
// value, every layer, point-sampled and prefiltered (1, 3, 12, 40 texture units), with and
// without turbulence, grey and colour (the index channel): relative RMS error within 1e-3.
// `histogram`: the value goes through its value table (eq. M22). The central differences are
// taken on models without one (grey) or where the height does not go through one (the colour
// model's index): a table's cubic pieces have second derivatives that jump at its knots, which
// the differences' error does not resolve at any step float rounding allows. The chain rule
// through the table is tested exactly (GradientChain below), and the table's slope against its
// own differences (src/eval/value_table_test.cpp).
struct GradientCase {
    const char* name;
    bool colour;
    double r;
    bool histogram;
};
// gtest prints a parameter in the test's description: its name, not its bytes.
void PrintTo(const GradientCase& c, std::ostream* os) { *os << c.name; }

class Gradient : public ::testing::TestWithParam<GradientCase> {};

Model gradient_model(const GradientCase& c) {
    return test::analysed(
        c.colour ? test::palette_texture(96, 3) : test::filtered_noise(96, 4, 0.3, 0.08, test::oriented_bandpass), c.r,
        c.histogram);
}

TEST_P(Gradient, MatchesCentralDifferences) {
    const GradientCase& c = GetParam();
    const Model m = gradient_model(c);
    // Steps of 1e-2 and 5e-3 texture units, extrapolated: truncation O(h^4), rounding (float
    // values near 1e-7 sigma) under 1e-4 of the gradient.
    const double h = 1e-2, sigma = std::sqrt(double(m.channels[0].variance));
    float out[3];
    for (double footprint : {0.0, 1.0, 3.0, 12.0, 40.0})
        for (Layer layer : {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All})
            for (float turbulence : {0.0f, 5.0f}) {
                const Footprint fp{float(footprint), float(footprint)};
                const EvalPlan plan = prepare_eval(m, EvalParams{11, layer, turbulence, fp});
                double err2 = 0, ref2 = 0;
                for (int i = 0; i < 400; ++i) {
                    const double x = -400.0 + 2.003 * i, y = 250.0 - 1.37 * i;
                    HeightSample s, xp, xm, yp, ym;
                    evaluate(m, plan, x, y, out, &s);
                    // The value does not depend on whether the gradient is asked.
                    float alone[3];
                    evaluate(m, plan, x, y, alone);
                    for (uint32_t k = 0; k < m.output_channels(); ++k) ASSERT_EQ(alone[k], out[k]);
                    auto differences = [&](double step, double& dx, double& dy) {
                        evaluate(m, plan, x + step, y, out, &xp);
                        evaluate(m, plan, x - step, y, out, &xm);
                        evaluate(m, plan, x, y + step, out, &yp);
                        evaluate(m, plan, x, y - step, out, &ym);
                        dx = (double(xp.height) - xm.height) / (2 * step);
                        dy = (double(yp.height) - ym.height) / (2 * step);
                    };
                    // Richardson's extrapolation of two central differences: its error is
                    // O(h^4), where one difference's O(h^2) reaches 1e-3 on the shifted structure
                    // under turbulence (narrow fades read through a warp: large third derivatives).
                    double dx, dy, dx2, dy2;
                    differences(h, dx, dy);
                    differences(0.5 * h, dx2, dy2);
                    dx = (4.0 * dx2 - dx) / 3.0, dy = (4.0 * dy2 - dy) / 3.0;
                    err2 += (s.dx - dx) * (s.dx - dx) + (s.dy - dy) * (s.dy - dy);
                    ref2 += double(s.dx) * s.dx + double(s.dy) * s.dy;
                }
                const double rms = std::sqrt(ref2 / 800), rel = ref2 > 0 ? std::sqrt(err2 / ref2) : 0.0;
                std::printf(
                    "[gradient] %-9s footprint %4.0f layer %d turbulence %.0f: relative RMS error %.2e "
                    "(gradient RMS %.3g)\n",
                    c.name, footprint, int(layer), double(turbulence), rel, rms);
                // Where the footprint leaves the layer flat (gradient under 1e-4 sigma per unit)
                // the differences are float noise: the error is then bounded absolutely.
                if (rms < 1e-4 * sigma)
                    EXPECT_LE(std::sqrt(err2 / 800), 1e-4 * sigma) << c.name << " footprint " << footprint;
                else
                    EXPECT_LE(rel, 1e-3) << c.name << " footprint " << footprint << " layer " << int(layer);
            }
}

// The height of a grey model is its value (through its value table, with the chain rule); of a
// colour model, its index channel.
class GradientChain : public ::testing::TestWithParam<GradientCase> {};
TEST_P(GradientChain, HeightIsTheValueOrTheIndex) {
    const GradientCase& c = GetParam();
    const Model m = gradient_model(c);
    const EvalPlan plan = prepare_eval(m, EvalParams{2});
    for (int i = 0; i < 100; ++i) {
        const double x = 3.7 * i, y = -1.9 * i;
        float out[3], g[2];
        HeightSample s;
        evaluate(m, plan, x, y, out, &s);
        const float value = evaluate_channel(m, plan, 0, x, y, g);
        if (const ValueTable* t = c.colour ? nullptr : output_table(m, plan, 0)) {
            // Eq. M22 and the chain rule: the table's value and slope at the channel's value.
            float slope;
            EXPECT_EQ(s.height, table_value(value_lookup(*t), value, &slope));
            EXPECT_EQ(s.dx, slope * g[0]);
            EXPECT_EQ(s.dy, slope * g[1]);
            continue;
        }
        EXPECT_EQ(s.height, value);
        EXPECT_EQ(s.dx, g[0]);
        EXPECT_EQ(s.dy, g[1]);
        if (!c.colour) {
            EXPECT_EQ(s.height, out[0]);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Models, Gradient,
                         ::testing::Values(GradientCase{"grey_r0", false, 0.0, false},
                                           GradientCase{"grey_r03", false, 0.3, false},
                                           GradientCase{"colour", true, 0.3, true}),
                         [](const auto& info) { return std::string(info.param.name); });
INSTANTIATE_TEST_SUITE_P(Models, GradientChain,
                         ::testing::Values(GradientCase{"grey_r0", false, 0.0, false},
                                           GradientCase{"grey_hist_r0", false, 0.0, true},
                                           GradientCase{"grey_hist_r03", false, 0.3, true},
                                           GradientCase{"colour", true, 0.3, true}),
                         [](const auto& info) { return std::string(info.param.name); });

// Eq. M20: no filter for pixels at most one texture unit wide; beyond, the variance a box of s
// adds to the example's own pixel.
TEST(Footprint, PixelFootprintIsTheVarianceBeyondTheExamplePixel) {
    EXPECT_FALSE(pixel_footprint(1.0, 0.5).active());
    const Footprint f = pixel_footprint(2.0, 16.0);
    EXPECT_FLOAT_EQ(f.x * f.x, 3.0f);
    EXPECT_FLOAT_EQ(f.y * f.y, 255.0f);
    EXPECT_EQ(pixel_footprint(1.0, 3.0).x, 0.0f);
}

}  // namespace
}  // namespace lrp
