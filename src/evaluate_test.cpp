// SPDX-License-Identifier: BSD-3-Clause
#include "evaluate.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>

#include "analysis.h"
#include "render.h"
#include "synthetic.h"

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
        float a = evaluate_channel(m, 0, EvalParams{5}, x, y);
        EXPECT_EQ(a, evaluate_channel(m, 0, EvalParams{5}, x, y));
        EXPECT_NE(a, evaluate_channel(m, 0, EvalParams{6}, x, y));
    }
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
            double v = evaluate_channel(m, 0, EvalParams{uint32_t(seed)}, x, y) - m.channels[0].mean;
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
            s += std::fabs(evaluate_channel(m, 0, EvalParams{1}, x + 0.01, 3.0) -
                           evaluate_channel(m, 0, EvalParams{1}, x, 3.0));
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
    v.params.seed = 3;
    const int w = 200, h = 150;
    std::vector<float> full(size_t(w) * h), region(size_t(70) * 40), one(full.size());
    render_reference(m, v, 0, 0, w, h, full.data(), 64);
    // The same pixels as a region (other origin, other tiling).
    View shifted = v;
    shifted.origin_x = 37;
    shifted.origin_y = 81;
    render_reference(m, shifted, 0, 0, 70, 40, region.data(), 16);
    for (int j = 0; j < 40; ++j)
        for (int i = 0; i < 70; ++i)
            ASSERT_EQ(region[size_t(j) * 70 + i], full[size_t(j + 81) * w + i + 37]) << i << "," << j;
    tbb::task_arena single(1);
    single.execute([&] { render_reference(m, v, 0, 0, w, h, one.data(), 32); });
    EXPECT_EQ(one, full);
}

}  // namespace
}  // namespace lrp
