// SPDX-License-Identifier: BSD-3-Clause
// The evaluator contract (docs/changing-the-method.md, "The contract"), held by the CPU engines on
// every golden model, the stress models included: for each layer, at 1, 4, 16 and 64 texture
// units per pixel (filtered, eq. M20), near the origin and far from it, with turbulence where
// the model has it, the fast engine's renders and the point evaluator (at each pixel centre,
// under its level's plan) against the reference: values within 1e-4 of the texture's standard
// deviation, heights of the height's, gradients within 1e-4 of their RMS, or where a grey
// model's value table is steeper the bound its slopes imply (table_bound()).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <lrp/engine.h>

#include "src/eval/value_table.h"
#include "tests/support/golden_check.h"

namespace lrp {
namespace {

using test::has_output_table;
using test::table_bound;
using test::TableBound;

constexpr double kTolerance = 1e-4;

struct Worst {
    double value = 0, gradient = 0;            // shares of each pixel's tolerance (<= 1 passes)
    double value_sigma = 0, gradient_rms = 0;  // in the plain units, for the record
};

// got against ref (w x h pixels of nc floats: colours, height, gradient), each pixel's tolerance
// from the plain one and the table's bound at the reference's Gaussian value there.
void compare(const Model& m, const EvalPlan& plan, const View& v, int w, int h, const std::vector<float>& ref,
             const std::vector<float>& got, double sigma, double sigma_height, Worst& worst) {
    const uint32_t colours = m.output_channels(), nc = colours + 3;
    double g2 = 0;
    for (size_t p = 0; p < size_t(w) * h; ++p)
        for (uint32_t c = colours + 1; c < nc; ++c) g2 += double(ref[p * nc + c]) * ref[p * nc + c];
    const double grms = std::sqrt(g2 / (2.0 * w * h)) + 1e-30;
    // The table's bound needs the reference's Gaussian value and its gradient's RMS.
    std::vector<float> z, gz;
    double delta_g = 0;
    if (has_output_table(m)) {
        double zg2 = 0;
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i) {
                float g[2];
                z.push_back(evaluate_channel(m, plan, 0, v.origin_x + (i + 0.5) * v.scale_x,
                                             v.origin_y + (j + 0.5) * v.scale_y, g));
                gz.push_back(std::hypot(g[0], g[1]));
                zg2 += double(g[0]) * g[0] + double(g[1]) * g[1];
            }
        delta_g = kTolerance * std::sqrt(zg2 / (2.0 * w * h));
    }
    const double delta = kTolerance * std::sqrt(double(m.channels[0].variance));
    for (size_t p = 0; p < size_t(w) * h; ++p) {
        const TableBound b =
            z.empty() ? TableBound{} : table_bound(output_table(m, plan, 0), z[p], gz[p], delta, delta_g);
        for (uint32_t c = 0; c <= colours; ++c) {
            const double d = std::fabs(double(got[p * nc + c]) - ref[p * nc + c]);
            const double unit = c < colours ? sigma : sigma_height;
            worst.value = std::max(worst.value, d / std::max(kTolerance * unit, b.value));
            worst.value_sigma = std::max(worst.value_sigma, d / unit);
        }
        for (uint32_t c = colours + 1; c < nc; ++c) {
            const double d = std::fabs(double(got[p * nc + c]) - ref[p * nc + c]);
            worst.gradient = std::max(worst.gradient, d / std::max(kTolerance * grms, b.gradient));
            worst.gradient_rms = std::max(worst.gradient_rms, d / grms);
        }
    }
}

class Contract : public ::testing::TestWithParam<std::string> {};

TEST_P(Contract, FastEngineAndPointsMatchTheReference) {
    Model m;
    std::string error;
    ASSERT_TRUE(read_model(std::string(LRP_GOLDEN_DIR) + "/" + GetParam() + ".lrp", m, error)) << error;
    const int w = 48, h = 32;
    const float sigma_t = m.turbulence.strata.empty() ? 0.0f : 3.0f;
    const test::TextureSigma unit = test::texture_sigma(m, 192);
    const double sigma = unit.value, sigma_height = unit.height;
    Worst fast, points;
    for (const View& v : test::contract_views(m, sigma_t)) {
        const Layer layer = v.plan.params.layer;
        const double scale = v.scale_x;
        const uint32_t nc = view_channels(m, v);
        std::vector<float> ref(size_t(w) * h * nc), got(ref.size());
        render_reference(m, v, 0, 0, w, h, ref.data());
        render_fast(m, v, 0, 0, w, h, got.data());
        compare(m, v.plan, v, w, h, ref, got, sigma, sigma_height, fast);
        // The point evaluator at the pixel centres, against evaluate() under its level's plan.
        const PointEvaluator pe(m, EvalParams{m.seed, layer, sigma_t, {}});
        const Footprint fp = pixel_footprint(scale, scale);
        const EvalPlan& level = pe.plan(point_footprint_level(fp));
        View lv = v;
        lv.plan = level;
        std::vector<double> xy;
        std::vector<Footprint> fps(size_t(w) * h, fp);
        for (int j = 0; j < h; ++j)
            for (int i = 0; i < w; ++i)
                xy.insert(xy.end(), {v.origin_x + (i + 0.5) * scale, v.origin_y + (j + 0.5) * scale});
        const uint32_t colours = m.output_channels();
        std::vector<float> out(size_t(w) * h * colours);
        std::vector<HeightSample> hs(size_t(w) * h);
        pe.evaluate(size_t(w) * h, xy.data(), fps.data(), out.data(), hs.data());
        render_reference(m, lv, 0, 0, w, h, ref.data());
        for (size_t p = 0; p < size_t(w) * h; ++p) {
            for (uint32_t c = 0; c < colours; ++c) got[p * nc + c] = out[p * colours + c];
            got[p * nc + colours] = hs[p].height, got[p * nc + colours + 1] = hs[p].dx;
            got[p * nc + colours + 2] = hs[p].dy;
        }
        compare(m, level, lv, w, h, ref, got, sigma, sigma_height, points);
    }
    std::printf(
        "[contract] %-24s fast: values %.2e sigma, gradients %.2e RMS (%.3g, %.3g of the tolerance); "
        "points: %.2e, %.2e (%.3g, %.3g)\n",
        GetParam().c_str(), fast.value_sigma, fast.gradient_rms, fast.value, fast.gradient, points.value_sigma,
        points.gradient_rms, points.value, points.gradient);
    EXPECT_LE(fast.value, 1.0) << "fast engine, values";
    EXPECT_LE(fast.gradient, 1.0) << "fast engine, gradients";
    EXPECT_LE(points.value, 1.0) << "point evaluator, values";
    EXPECT_LE(points.gradient, 1.0) << "point evaluator, gradients";
}

INSTANTIATE_TEST_SUITE_P(Models, Contract, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace lrp
