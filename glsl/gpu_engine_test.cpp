// SPDX-License-Identifier: BSD-3-Clause
// The GLSL mirror on a real OpenGL driver (Mesa's llvmpipe in CI): the golden vectors, renders of
// every layer against the reference evaluator, unfiltered and at 4 and 16 texture units per pixel,
// and bit-identical blocks across tilings and runs. Without a usable EGL device the tests skip,
// unless LRP_REQUIRE_GPU is set (ctest sets it where the build expects one): then they fail.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <map>

#include "glsl/gpu_engine.h"
#include "tests/support/golden_check.h"

namespace lrp {
namespace {

GpuEngine* engine() {
    static GpuEngine* e = nullptr;
    static std::string error;
    static bool tried = false;
    if (!tried) {
        tried = true;
        auto* g = new GpuEngine;
        if (g->open(-1, error))
            e = g;
        else
            delete g;
    }
    if (!e) {
        if (std::getenv("LRP_REQUIRE_GPU")) ADD_FAILURE() << "no GPU device: " << error;
    }
    return e;
}

#define LRP_NEED_GPU()         \
    GpuEngine* gpu = engine(); \
    if (!gpu) GTEST_SKIP() << "no usable EGL device on this machine"

class GoldenGpu : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenGpu, MatchesTheStoredValues) {
    LRP_NEED_GPU();
    Model m;
    test::GoldenFile f;
    test::load_golden(LRP_GOLDEN_DIR, GetParam(), m, f);
    test::PlanCache plans(m);
    std::vector<test::GoldenPoint> got = f.points;
    // One upload per view (layer, footprint, turbulence), the view's points in one dispatch.
    std::map<std::tuple<int, float, float>, std::vector<size_t>> views;
    for (size_t i = 0; i < got.size(); ++i)
        views[{int(got[i].layer), got[i].footprint, got[i].turbulence}].push_back(i);
    std::string error;
    for (const auto& [key, index] : views) {
        View v;
        v.plan = plans.get(f.seed, got[index[0]]);
        v.aovs.height = v.aovs.gradient = true;
        ASSERT_TRUE(gpu->set_view(m, v, error)) << error;
        std::vector<double> xy;
        for (size_t i : index) xy.insert(xy.end(), {got[i].x, got[i].y});
        const uint32_t nc = view_channels(m, v), colours = m.output_channels();
        std::vector<float> out(index.size() * nc);
        ASSERT_TRUE(gpu->evaluate_points(xy, out.data(), error)) << error;
        for (size_t n = 0; n < index.size(); ++n) {
            const float* o = &out[n * nc];
            got[index[n]].out.assign(o, o + colours);
            got[index[n]].height = {o[colours], o[colours + 1], o[colours + 2]};
        }
    }
    test::expect_golden("gpu", GetParam(), m, f, got, 1e-4, 1e-4, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Models, GoldenGpu, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

// Every layer of every golden model (the stress models too), with turbulence where the model has
// it, at 1, 4, 16 and 64 texture units per pixel (filtered: the footprint of eq. M20), 64 x 48
// pixels near the origin and far from it (no fp64 in the shader: positions are two floats),
// against render_reference(): values within 1e-4 of the texture's standard deviation (issue
// #15) and heights of the height's (a colour model's index channel), gradients within 1e-4 of their RMS (the contract, issue #27; measured
// in docs/glsl.md).
constexpr double kGradientTolerance = 1e-4;
class GpuRenders : public ::testing::TestWithParam<std::string> {};

TEST_P(GpuRenders, EveryLayerAndFootprintMatchesTheReference) {
    LRP_NEED_GPU();
    Model m;
    std::string error;
    ASSERT_TRUE(read_model(std::string(LRP_GOLDEN_DIR) + "/" + GetParam() + ".lrp", m, error)) << error;
    const int w = 64, h = 48;
    const float sigma_t = m.turbulence.strata.empty() ? 0.0f : 3.0f;
    const test::TextureSigma unit = test::texture_sigma(m, 256);
    const double sigma = unit.value, sigma_height = unit.height;
    double all_worst = 0, all_gworst = 0;
    for (const View& v : test::contract_views(m, sigma_t)) {
        const Layer layer = v.plan.params.layer;
        const double scale = v.scale_x, origin = v.origin_x;
        const uint32_t nc = view_channels(m, v), colours = m.output_channels();
        std::vector<float> ref(size_t(w) * h * nc), got(ref.size());
        render_reference(m, v, 0, 0, w, h, ref.data());
        ASSERT_TRUE(gpu->set_view(m, v, error)) << error;
        ASSERT_TRUE(gpu->render(0, 0, w, h, got.data(), error)) << error;
        double worst = 0, sum2 = 0, g2 = 0, gworst = 0;
        for (size_t p = 0; p < size_t(w) * h; ++p) {
            for (uint32_t c = 0; c <= colours; ++c) {
                const double d =
                    std::fabs(double(got[p * nc + c]) - ref[p * nc + c]) / (c < colours ? sigma : sigma_height);
                worst = std::max(worst, d), sum2 += d * d;
            }
            for (uint32_t c = colours + 1; c < nc; ++c) g2 += double(ref[p * nc + c]) * ref[p * nc + c];
        }
        const double grms = std::sqrt(g2 / (2.0 * w * h)) + 1e-30;
        for (size_t p = 0; p < size_t(w) * h; ++p)
            for (uint32_t c = colours + 1; c < nc; ++c)
                gworst = std::max(gworst, std::fabs(double(got[p * nc + c]) - ref[p * nc + c]) / grms);
        const double rms = std::sqrt(sum2 / (double(w) * h * (colours + 1)));
        all_worst = std::max(all_worst, worst), all_gworst = std::max(all_gworst, gworst);
        if (worst > 1e-4 || gworst > kGradientTolerance)
            std::printf(
                "gpu %-20s origin %g layer %d scale %4.0f: max %.2e rms %.2e sigma, gradient max "
                "%.2e RMS\n",
                GetParam().c_str(), origin, int(layer), scale, worst, rms, gworst);
        EXPECT_LE(worst, 1e-4) << GetParam() << " origin " << origin << " layer " << int(layer) << " scale " << scale;
        EXPECT_LE(gworst, kGradientTolerance)
            << GetParam() << " origin " << origin << " layer " << int(layer) << " scale " << scale;
    }
    std::printf("gpu %-24s 3 origins x 4 layers x 4 scales: values max %.2e sigma, gradients max %.2e RMS\n",
                GetParam().c_str(), all_worst, all_gworst);
}

INSTANTIATE_TEST_SUITE_P(Models, GpuRenders, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

// A view rendered whole, in blocks of another size, and again: the same bits.
TEST(GpuEngine, BlocksAndRunsGiveTheSameBits) {
    LRP_NEED_GPU();
    Model m;
    std::string error;
    ASSERT_TRUE(read_model(std::string(LRP_GOLDEN_DIR) + "/colour_hist_auto.lrp", m, error)) << error;
    View v;
    v.origin_x = -300.5, v.origin_y = 77.0;
    v.scale_x = v.scale_y = 2.0;
    v.plan = prepare_eval(m, EvalParams{m.seed, Layer::All, 0.0f, pixel_footprint(2.0, 2.0)});
    v.aovs.height = v.aovs.gradient = true;
    const int w = 300, h = 270;
    const uint32_t nc = view_channels(m, v);
    std::vector<float> whole(size_t(w) * h * nc), again(whole.size()), blocks(whole.size()), part;
    ASSERT_TRUE(gpu->set_view(m, v, error)) << error;
    ASSERT_TRUE(gpu->render(0, 0, w, h, whole.data(), error)) << error;
    ASSERT_TRUE(gpu->render(0, 0, w, h, again.data(), error)) << error;
    EXPECT_EQ(std::memcmp(whole.data(), again.data(), whole.size() * sizeof(float)), 0);
    for (int y0 = 0; y0 < h; y0 += 37)
        for (int x0 = 0; x0 < w; x0 += 53) {
            const int bw = std::min(53, w - x0), bh = std::min(37, h - y0);
            part.resize(size_t(bw) * bh * nc);
            ASSERT_TRUE(gpu->render(x0, y0, bw, bh, part.data(), error)) << error;
            for (int j = 0; j < bh; ++j)
                std::memcpy(&blocks[(size_t(y0 + j) * w + x0) * nc], &part[size_t(j) * bw * nc], size_t(bw) * nc * 4);
        }
    EXPECT_EQ(std::memcmp(whole.data(), blocks.data(), whole.size() * sizeof(float)), 0);
}

}  // namespace
}  // namespace lrp
