// SPDX-License-Identifier: BSD-3-Clause
// The point evaluator (lrp/engine.h): the reference's values at points in any order, under
// footprint levels; the golden vectors at their exact footprints; the same bits whatever the
// batch, its order, the level's first user or the instruction-set path.
#include <lrp/engine.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include <lrp/analysis.h>

#include "tests/support/golden_check.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

double sigma_of(const Model& m) {
    double v = 0;
    for (const Channel& ch : m.channels) v = std::max(v, double(ch.variance));
    return std::sqrt(v);
}

// Points scattered over a wide area (origins up to 1e6), footprints from none to 60 texture units.
void scatter(size_t n, uint32_t seed, std::vector<double>& xy, std::vector<Footprint>& fps) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    xy.resize(2 * n), fps.resize(n);
    for (size_t i = 0; i < n; ++i) {
        const double base = i % 3 == 0 ? 1.0e6 : i % 3 == 1 ? -300.0 : 0.0;
        xy[2 * i] = base + 500.0 * u(rng), xy[2 * i + 1] = -base + 500.0 * u(rng);
        const double w = i % 4 == 0 ? 0.0 : std::exp2(-3.0 + 9.0 * u(rng));
        fps[i] = {float(w * (0.5 + u(rng))), float(w * (0.5 + u(rng)))};
    }
}

class PointEngine : public ::testing::TestWithParam<bool> {};

// Every point equals evaluate() under its level's plan within 1e-4 of sigma (values, heights)
// and of the gradient's RMS, on every layer, with turbulence.
TEST_P(PointEngine, MatchesTheReferenceAtEachLevel) {
    const bool colour = GetParam();
    const Image im =
        colour ? test::palette_texture(128, 5) : test::filtered_noise(128, 6, 0.3, 0.08, test::oriented_bandpass);
    const Model m = test::analysed(im, 0.3, true);
    const uint32_t nc = m.output_channels();
    const double tol = 1e-4 * sigma_of(m), tol0 = 1e-4 * std::sqrt(double(m.channels[0].variance));
    std::vector<double> xy;
    std::vector<Footprint> fps;
    scatter(600, 3, xy, fps);
    for (Layer layer : {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All})
        for (float turbulence : {0.0f, 4.0f}) {
            PointEvaluator points(m, EvalParams{21, layer, turbulence, {}});
            const size_t n = fps.size();
            std::vector<float> out(n * nc);
            std::vector<HeightSample> hs(n);
            points.evaluate(n, xy.data(), fps.data(), out.data(), hs.data());
            double worst = 0, worst_h = 0, g2 = 0, worst_g = 0;
            int levels_seen = 0;
            std::vector<bool> seen(kPointLevels, false);
            for (size_t i = 0; i < n; ++i) {
                const int level = point_footprint_level(fps[i]);
                if (!seen[level]) seen[level] = true, ++levels_seen;
                float ref[4];
                HeightSample rh;
                evaluate(m, points.plan(level), xy[2 * i], xy[2 * i + 1], ref, &rh);
                for (uint32_t c = 0; c < nc; ++c) worst = std::max(worst, double(std::fabs(ref[c] - out[i * nc + c])));
                worst_h = std::max(worst_h, double(std::fabs(rh.height - hs[i].height)));
                const double dg = std::max(double(std::fabs(rh.dx - hs[i].dx)), double(std::fabs(rh.dy - hs[i].dy)));
                worst_g = std::max(worst_g, dg);
                g2 += double(rh.dx) * rh.dx + double(rh.dy) * rh.dy;
            }
            const double g_rms = std::sqrt(g2 / (2.0 * n));
            EXPECT_LE(worst, tol) << int(layer) << " " << turbulence;
            EXPECT_LE(worst_h, tol0) << int(layer) << " " << turbulence;
            if (g_rms > 0) {
                EXPECT_LE(worst_g, 1e-4 * g_rms) << int(layer) << " " << turbulence;
            }
            EXPECT_GT(levels_seen, 20);  // the scatter reaches many levels
            std::printf(
                "[points] %s layer %d turbulence %.0f: max |value| %.3g sigma, height %.3g, gradient %.3g "
                "RMS, %d levels\n",
                colour ? "colour" : "grey", int(layer), turbulence, worst / sigma_of(m), worst_h / sigma_of(m),
                worst_g / g_rms, levels_seen);
        }
}

// A point's bits depend on nothing but the point: batch size, order, another evaluator whose
// levels were prepared in another order, concurrent threads, or asking for the height.
TEST_P(PointEngine, SameBitsWhateverTheBatch) {
    const bool colour = GetParam();
    const Image im =
        colour ? test::palette_texture(96, 8) : test::filtered_noise(96, 2, 0.4, 0.1, test::pink_isotropic);
    const Model m = test::analysed(im, 0.3, true);
    const uint32_t nc = m.output_channels();
    std::vector<double> xy;
    std::vector<Footprint> fps;
    scatter(333, 11, xy, fps);
    // And a cluster, as a ray tracer's tile sends them: its cells are shared by many points, so
    // they are drawn once for the batch, while one point at a time draws its own.
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int k = 0; k < 400; ++k) {
        xy.push_back(-37.0 + 14.0 * u(rng)), xy.push_back(51.0 + 14.0 * u(rng));
        fps.push_back(k % 2 ? Footprint{} : Footprint{0.7f, 0.7f});
    }
    const size_t n = fps.size();
    const EvalParams params{5, Layer::All, 2.0f, {}};
    PointEvaluator a(m, params);
    std::vector<float> whole(n * nc);
    std::vector<HeightSample> hw(n);
    a.evaluate(n, xy.data(), fps.data(), whole.data(), hw.data());
    // No height: the same values.
    std::vector<float> plain(n * nc);
    a.evaluate(n, xy.data(), fps.data(), plain.data());
    EXPECT_EQ(plain, whole);
    // Reversed, one at a time, and in 4 threads on a fresh evaluator.
    PointEvaluator b(m, params);
    std::vector<float> one(n * nc);
    std::vector<HeightSample> ho(n);
    for (size_t k = n; k-- > 0;) b.evaluate(1, &xy[2 * k], &fps[k], &one[k * nc], &ho[k]);
    EXPECT_EQ(one, whole);
    PointEvaluator c(m, params);
    std::vector<float> threaded(n * nc);
    std::vector<HeightSample> ht(n);
    std::vector<std::thread> threads;
    for (int t = 0; t < 4; ++t)
        threads.emplace_back([&, t] {
            for (size_t k = size_t(t) * 7; k < n; k += 28) {
                const size_t e = std::min(n, k + 7);
                c.evaluate(e - k, &xy[2 * k], &fps[k], &threaded[k * nc], &ht[k]);
            }
        });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(threaded, whole);
    for (size_t i = 0; i < n; ++i) {
        EXPECT_EQ(ho[i].height, hw[i].height);
        EXPECT_EQ(ho[i].dx, hw[i].dx);
        EXPECT_EQ(ht[i].dy, hw[i].dy);
    }
    // Every instruction-set path this CPU runs: the same bits.
    std::string err;
    for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) {
        if (int(isa) > int(best_isa())) continue;
        ASSERT_TRUE(set_kernel_isa(isa, err)) << err;
        std::vector<float> got(n * nc);
        std::vector<HeightSample> hg(n);
        a.evaluate(n, xy.data(), fps.data(), got.data(), hg.data());
        EXPECT_EQ(got, whole) << isa_name(isa);
        for (size_t i = 0; i < n; ++i) EXPECT_EQ(hg[i].dx, hw[i].dx) << isa_name(isa);
    }
    ASSERT_TRUE(set_kernel_isa(best_isa(), err));
}

INSTANTIATE_TEST_SUITE_P(Models, PointEngine, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "colour" : "grey"; });

TEST(PointLevels, LadderRoundTripsAndSnapsToTheNearest) {
    EXPECT_EQ(point_footprint_level({}), 0);
    EXPECT_EQ(point_footprint_level({std::nanf(""), 1.0f}), 0);
    EXPECT_EQ(point_footprint_level({0.2f, 0.2f}), 0);  // below the first level's lower half-step
    for (int k = 1; k < kPointLevels; ++k) {
        const Footprint f = point_level_footprint(k);
        EXPECT_EQ(point_footprint_level(f), k);
        // A hair either side of the half-steps goes to the nearer level.
        const float up = float(std::exp2(0.49 / kPointLevelSteps)), down = float(std::exp2(-0.49 / kPointLevelSteps));
        EXPECT_EQ(point_footprint_level({f.x * up, f.y * up}), k);
        if (k > 1) {
            EXPECT_EQ(point_footprint_level({f.x * down, f.y * down}), k);
        }
    }
    EXPECT_EQ(point_footprint_level({1e30f, 1e30f}), kPointLevels - 1);
    // The RMS of the axes: an anisotropic footprint of 1 x 0 is the level of 1 / sqrt(2).
    EXPECT_EQ(point_footprint_level({1.0f, 0.0f}), point_footprint_level({0.70710678f, 0.70710678f}));
}

// The golden vectors at their own footprints (evaluate_points with each view's plan).
class GoldenPoints : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenPoints, PointPathMatchesTheStoredValues) {
    Model m;
    test::GoldenFile f;
    test::load_golden(LRP_GOLDEN_DIR, GetParam(), m, f);
    test::PlanCache plans(m);
    std::vector<test::GoldenPoint> got = f.points;
    for (test::GoldenPoint& p : got) {
        float out[4];
        HeightSample h;
        const double xy[2] = {p.x, p.y};
        evaluate_points(m, plans.get(f.seed, p), 1, xy, out, &h);
        p.out.assign(out, out + m.output_channels());
        p.height = h;
    }
    test::expect_golden("points", GetParam(), m, f, got, 1e-4, 1e-4, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Models, GoldenPoints, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace lrp
