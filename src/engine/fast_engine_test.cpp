// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/engine.h>

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <ostream>
#include <cstdio>
#include <thread>
#include <vector>

#include <lrp/analysis.h>
#include "src/eval/value_table.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

// `histogram`: a grey model with its value table (eq. M22). The engines are compared on the
// Gaussian values (the model without its table), and the model's output must be, bit for bit,
// the table applied to them: the gradient through the table's slope amplifies the engines'
// float differences by the table's curvature, which says nothing about the engines.
struct Case {
    const char* name;
    bool colour;
    double r;
    bool histogram = false;
};
// gtest prints a parameter in the test's description: its name, not its bytes.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

double sigma_of(const Model& m) {
    double v = 0;
    for (const Channel& ch : m.channels) v = std::max(v, double(ch.variance));
    return std::sqrt(v);
}

class FastEngine : public ::testing::TestWithParam<Case> {};

// The fast engine gives the reference's values within 1e-4 of the noise's standard deviation,
// and the reference's gradient within 1e-4 of the gradient's, for every layer, grey and colour,
// with and without turbulence, point-sampled and prefiltered.
TEST_P(FastEngine, MatchesTheReferenceOnEveryLayer) {
    const Case& c = GetParam();
    const Image im =
        c.colour ? test::palette_texture(128, 5) : test::filtered_noise(128, 6, 0.3, 0.08, test::oriented_bandpass);
    AnalysisOptions opt;
    opt.structure = c.r;
    opt.histogram = c.histogram || c.colour;
    Model mapped;
    std::string err;
    ASSERT_TRUE(analyze(im, opt, mapped, err)) << err;
    Model m = mapped;
    if (!c.colour) m.channels[0].histogram = ValueTable{};
    ASSERT_EQ(mapped.channels[0].histogram.present(), c.histogram);
    const uint32_t colours = m.output_channels();
    const double tol = 1e-4 * sigma_of(m);
    // Point samples at 0.75 texture units per pixel, and prefiltered coarse views (MIP levels,
    // eq. M17): at 3 units some cells are evaluated per pixel, at 12 the structure is read from a
    // table per shift cell, at 40 all cells and the table per pixel (M19).
    for (double scale : {0.75, 3.0, 12.0, 40.0})
        for (Layer layer : {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All})
            for (float turbulence : {0.0f, 4.0f}) {
                if (scale > 1 && scale < 12 && turbulence > 0) continue;  // 12, 40: tables with turbulence
                View v;
                v.origin_x = -77.25;
                v.origin_y = 1.0e5;
                v.scale_x = v.scale_y = scale;
                v.plan = prepare_eval(m, EvalParams{9, layer, turbulence, pixel_footprint(scale, scale)});
                v.aovs.height = v.aovs.gradient = true;
                const int w = 150, h = 90, nc = int(view_channels(m, v));
                std::vector<float> ref(size_t(w) * h * nc), fast(ref.size());
                render_reference(m, v, 0, 0, w, h, ref.data());
                render_fast(m, v, 0, 0, w, h, fast.data());
                if (c.histogram) {
                    View vm = v;
                    vm.plan = prepare_eval(mapped, v.plan.params);
                    std::vector<float> out(fast.size());
                    render_fast(mapped, vm, 0, 0, w, h, out.data());
                    const ValueLookup t = value_lookup(*output_table(mapped, vm.plan, 0));
                    for (size_t p = 0; p < size_t(w) * h; ++p) {
                        float slope;
                        const float value = table_value(t, fast[p * nc], &slope);
                        ASSERT_EQ(out[p * nc], value) << p;
                        ASSERT_EQ(out[p * nc + 1], table_value(t, fast[p * nc + 1])) << p;
                        ASSERT_EQ(out[p * nc + 2], slope * fast[p * nc + 2]) << p;
                        ASSERT_EQ(out[p * nc + 3], slope * fast[p * nc + 3]) << p;
                    }
                }
                double worst = 0, worst_height = 0, worst_gradient = 0, g2 = 0;
                size_t mismatched_colours = 0;
                for (size_t p = 0; p < size_t(w) * h; ++p) {
                    const float *a = &ref[p * nc], *b = &fast[p * nc];
                    double d = 0;
                    for (uint32_t k = 0; k < colours; ++k) d = std::max(d, double(std::fabs(a[k] - b[k])));
                    // A colour pixel whose index lies within float noise of a threshold may pick
                    // the neighbouring colour in one engine: count those instead of their difference.
                    if (c.colour && d > 1e-2)
                        ++mismatched_colours;
                    else
                        worst = std::max(worst, d);
                    worst_height = std::max(worst_height, double(std::fabs(a[colours] - b[colours])));
                    for (int k = 1; k <= 2; ++k) {
                        worst_gradient = std::max(worst_gradient, double(std::fabs(a[colours + k] - b[colours + k])));
                        g2 += double(a[colours + k]) * a[colours + k];
                    }
                }
                const double gradient_sd = std::sqrt(g2 / (2.0 * w * h));
                std::printf(
                    "[fast] %-10s scale %5.2f layer %d turbulence %.0f: max |fast - ref| = %.3g, height %.3g "
                    "(tolerance %.3g), gradient %.3g (tolerance %.3g)%s\n",
                    c.name, scale, int(layer), double(turbulence), worst, worst_height, tol, worst_gradient,
                    1e-4 * gradient_sd,
                    c.colour ? (" colour flips " + std::to_string(mismatched_colours)).c_str() : "");
                EXPECT_LE(worst, tol) << c.name << " layer " << int(layer);
                EXPECT_LE(worst_height, tol) << c.name << " layer " << int(layer);
                EXPECT_LE(worst_gradient, 1e-4 * gradient_sd) << c.name << " layer " << int(layer);
                EXPECT_LE(mismatched_colours, size_t(w) * h / 1000);
            }
}

INSTANTIATE_TEST_SUITE_P(Models, FastEngine,
                         ::testing::Values(Case{"grey_r0", false, 0.0}, Case{"grey_r03", false, 0.3},
                                           Case{"grey_hist_r03", false, 0.3, true}, Case{"colour_r03", true, 0.3}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(FastEngineDeterminism, RegionEqualsCropAtAnyThreadCountAndTile) {
    const Image im = test::filtered_noise(128, 8, 0.3, 0.08, test::pink_isotropic);
    Model m;
    std::string err;
    ASSERT_TRUE(analyze(im, AnalysisOptions{}, m, err)) << err;
    View v;
    v.plan = prepare_eval(m, EvalParams{4});
    const int w = 200, h = 130;
    std::vector<float> full(size_t(w) * h), region(size_t(61) * 47), one(full.size()), other(full.size());
    render_fast(m, v, 0, 0, w, h, full.data(), 64);
    View shifted = v;
    shifted.origin_x = 33;
    shifted.origin_y = 70;
    render_fast(m, shifted, 0, 0, 61, 47, region.data(), 16);
    for (int j = 0; j < 47; ++j)
        for (int i = 0; i < 61; ++i)
            ASSERT_EQ(region[size_t(j) * 61 + i], full[size_t(j + 70) * w + i + 33]) << i << "," << j;
    tbb::task_arena single(1);
    single.execute([&] { render_fast(m, v, 0, 0, w, h, one.data(), 32); });
    EXPECT_EQ(one, full);
    render_fast(m, v, 0, 0, w, h, other.data(), 40);
    EXPECT_EQ(other, full);
}

// Hosts bring their own threads (the plugin's tiles under a renderer): blocks of one shared
// prepared view, a colour model filtered under a footprint (tables, K, palette), rendered by 8
// std::threads at once give what one thread gives. Without TBB, so that ThreadSanitizer sees
// every hand-over (tools/sanitize.sh tsan runs it).
TEST(FastEngineThreads, ConcurrentBlocksOfOneViewAreWhatOneThreadGives) {
    AnalysisOptions opt;
    opt.structure = 0.3;
    Model m;
    std::string err;
    ASSERT_TRUE(analyze(test::palette_texture(96, 3), opt, m, err)) << err;
    View v;
    v.scale_x = v.scale_y = 6.0;
    v.plan = prepare_eval(m, EvalParams{5, Layer::All, 2.0f, pixel_footprint(6.0, 6.0)});
    v.aovs.height = v.aovs.gradient = true;
    const int side = 48, blocks = 16, nc = int(view_channels(m, v));
    const size_t block_floats = size_t(side) * side * nc;
    std::vector<float> serial(block_floats * blocks), threaded(serial.size());
    for (int b = 0; b < blocks; ++b)
        render_fast_block(m, v, b * side, (b % 3) * side, side, side, &serial[b * block_floats], size_t(side) * nc);
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&, t] {
            for (int b = t; b < blocks; b += 8)
                render_fast_block(m, v, b * side, (b % 3) * side, side, side, &threaded[b * block_floats],
                                  size_t(side) * nc);
        });
    for (std::thread& th : threads) th.join();
    EXPECT_EQ(threaded, serial);
}

// The same on prefiltered views (MIP levels: per-pixel strata, structure tables per shift cell
// and per pixel), of a colour model, with the height and its gradient: a region of pixels
// [x0, x0 + 61) equals the crop of a larger render, at any tile size.
TEST(FastEngineDeterminism, PrefilteredRegionEqualsCropAtAnyTile) {
    AnalysisOptions opt;
    opt.structure = 0.3;
    Model m;
    std::string err;
    ASSERT_TRUE(analyze(test::palette_texture(128, 5), opt, m, err)) << err;
    for (double scale : {3.0, 12.0, 40.0}) {
        View v;
        v.scale_x = v.scale_y = scale;
        v.plan = prepare_eval(m, EvalParams{4, Layer::All, 0.0f, pixel_footprint(scale, scale)});
        v.aovs.height = v.aovs.gradient = true;
        const int w = 150, h = 90, nc = int(view_channels(m, v));
        std::vector<float> full(size_t(w) * h * nc), region(size_t(61) * 47 * nc), other(full.size());
        render_fast(m, v, 0, 0, w, h, full.data(), 64);
        render_fast(m, v, 33, 20, 61, 47, region.data(), 16);
        for (int j = 0; j < 47; ++j)
            for (int i = 0; i < 61 * nc; ++i)
                ASSERT_EQ(region[size_t(j) * 61 * nc + i], full[size_t(j + 20) * w * nc + 33 * nc + i]) << scale;
        render_fast(m, v, 0, 0, w, h, other.data(), 40);
        EXPECT_EQ(other, full) << scale;
    }
}

}  // namespace
}  // namespace lrp
