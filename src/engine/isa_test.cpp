// SPDX-License-Identifier: BSD-3-Clause
// The instruction-set dispatcher: each path this CPU has renders the same bits, and the palette
// and value-table row kernels equal their scalar twins on each.
#include <lrp/engine.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

#include <lrp/analysis.h>

#include "src/engine/palette_kernels.h"
#include "src/engine/value_kernels.h"
#include "src/eval/palette_eval.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

using test::analysed;

std::vector<float> render(const Model& m, double scale, Layer layer, float turbulence) {
    View v;
    v.origin_x = -31.25, v.origin_y = 4.0e4;
    v.scale_x = v.scale_y = scale;
    v.plan = prepare_eval(m, EvalParams{7, layer, turbulence, pixel_footprint(scale, scale)});
    v.aovs.height = v.aovs.gradient = true;
    const int w = 97, h = 61;
    std::vector<float> out(size_t(w) * h * view_channels(m, v));
    render_fast(m, v, 0, 0, w, h, out.data());
    return out;
}

TEST(Isa, NamesAndLimits) {
    EXPECT_STREQ(isa_name(Isa::Avx512), "avx512");
    EXPECT_STREQ(isa_name(Isa::Avx2), "avx2");
#if defined(__x86_64__)
    EXPECT_STREQ(isa_name(Isa::Sse2), "sse2");
#else
    EXPECT_STREQ(isa_name(Isa::Sse2), "portable");  // the one path of other CPUs (docs/building.md)
    EXPECT_EQ(best_isa(), Isa::Sse2);
#endif
    std::string err;
    EXPECT_TRUE(set_kernel_isa(Isa::Sse2, err));  // every CPU runs the baseline
    EXPECT_EQ(kernel_isa(), Isa::Sse2);
    if (best_isa() != Isa::Avx512) {
        EXPECT_FALSE(set_kernel_isa(Isa::Avx512, err));
        EXPECT_NE(err.find("cannot run"), std::string::npos) << err;
        EXPECT_EQ(kernel_isa(), Isa::Sse2);  // unchanged
    }
    EXPECT_TRUE(set_kernel_isa(best_isa(), err));
    std::printf("[isa] this CPU's best path: %s\n", isa_name(best_isa()));
}

// Point-sampled and prefiltered views (per-cell, direct, per-pixel and tabled paths), every
// layer, turbulence, values and gradients: the same bits on every path.
TEST(Isa, EveryPathRendersTheSameBits) {
    int paths = 0;
    std::string unused;
    for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) paths += set_kernel_isa(isa, unused);
    set_kernel_isa(best_isa(), unused);
    if (paths < 2) GTEST_SKIP() << "one kernel path on this CPU (" << isa_name(best_isa()) << "): nothing to compare";
    const Model grey = analysed(test::filtered_noise(128, 6, 0.3, 0.08, test::oriented_bandpass), 0.3);
    const Model colour = analysed(test::palette_texture(128, 5), 0.3);
    int compared = 0;
    for (const Model* m : {&grey, &colour})
        for (double scale : {0.75, 3.0, 12.0, 40.0})
            for (Layer layer : {Layer::Noise, Layer::StructureShift, Layer::All})
                for (float turbulence : {0.0f, 4.0f}) {
                    std::string err;
                    ASSERT_TRUE(set_kernel_isa(best_isa(), err));
                    const std::vector<float> best = render(*m, scale, layer, turbulence);
                    for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) {
                        if (isa == best_isa() || !set_kernel_isa(isa, err)) continue;
                        ASSERT_EQ(render(*m, scale, layer, turbulence), best)
                            << isa_name(isa) << " scale " << scale << " layer " << int(layer);
                        ++compared;
                    }
                }
    std::string err;
    set_kernel_isa(best_isa(), err);
    std::printf("[isa] %d renders compared bit for bit against %s\n", compared, isa_name(best_isa()));
    EXPECT_GT(compared, 0);
}

// The row kernels (engine/palette_kernels.h) equal the scalar palette functions (eval) bit for
// bit on every path, for rows of any length and offset, with the coordinate clamped (no value
// tables) and through its value tables (eq. M22; smoothed under a footprint, M23).
TEST(Isa, PaletteRowsEqualTheScalarTwins) {
    for (bool tables : {false, true}) {
        AnalysisOptions opt;
        opt.structure = 0;
        opt.histogram = tables;
        Model m;
        std::string err;
        ASSERT_TRUE(analyze(test::palette_texture(96, 7), opt, m, err)) << err;
        ASSERT_EQ(m.palette.coordinate.empty(), !tables);
        const Palette& p = m.palette;
        std::mt19937 rng(8);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        const int n = 2000;
        std::vector<float> is(n), vs(n), r(n), g(n), b(n);
        for (int k = 0; k < n; ++k) is[k] = float(-1.5 + 3 * u(rng)), vs[k] = float(-4 + 8 * u(rng));
        for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) {
            if (!set_kernel_isa(isa, err)) continue;
            for (auto [vi, vv] : {std::pair<float, float>{0.0f, 0.0f}, {0.07f, 0.4f}, {0.0f, 0.3f}, {0.2f, 0.0f}})
                for (int len : {1, 5, 16, 37, n / 2}) {
                    // The lookups a view with this residual variance on v reads.
                    EvalPlan plan;
                    std::vector<ValueTable> smoothed;
                    for (const ValueTable& t : p.coordinate) smoothed.push_back(smoothed_value_table(t, vv));
                    if (tables && vv > 0) plan.coordinate_tables = std::make_shared<std::vector<ValueTable>>(smoothed);
                    const CoordinateLookups lookups = coordinate_lookups(m, plan);
                    ASSERT_EQ(lookups.present, tables);
                    expected_palette_colours(p, lookups, len, is.data() + len, vs.data() + len, vi, vv, r.data(),
                                             g.data(), b.data());
                    for (int k = 0; k < len; ++k) {
                        float rgb[3];
                        expected_palette_colour(p, lookups, is[len + k], vs[len + k], vi, vv, rgb);
                        ASSERT_EQ(rgb[0], r[k]) << isa_name(isa) << " tables " << tables;
                        ASSERT_EQ(rgb[1], g[k]);
                        ASSERT_EQ(rgb[2], b[k]);
                    }
                }
        }
        set_kernel_isa(best_isa(), err);
    }
}

// The value-table row kernel (engine/value_kernels.h) equals table_value() (eval) bit for bit on
// every path, values and slopes, for rows of any length, over the table's whole domain and
// beyond it (the flat ends), for a grey model's table and its smoothed twin under a footprint.
TEST(Isa, ValueTableRowsEqualTheScalarTwin) {
    const Model m = analysed(test::filtered_noise(96, 3, 0.3, 0.08, test::oriented_bandpass), 0.0);
    ASSERT_FALSE(m.channels[0].histogram.y.empty());
    const ValueTable& table = m.channels[0].histogram;
    const ValueTable smoothed = smoothed_value_table(table, 0.3);
    std::mt19937 rng(4);
    const int n = 3000;
    std::vector<float> z(n), out(n), slope(n), plain(n);
    for (const ValueTable* t : {&table, &smoothed}) {
        const ValueLookup l = value_lookup(*t);
        std::uniform_real_distribution<float> u(t->z_lo - 1.0f, t->z_hi + 1.0f);
        for (float& v : z) v = u(rng);
        z[0] = t->z_lo, z[1] = t->z_hi;  // the ends exactly
        std::string err;
        for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) {
            if (!set_kernel_isa(isa, err)) continue;
            for (int len : {1, 7, 16, 45, n}) {
                table_values(l, len, z.data(), out.data(), slope.data());
                table_values(l, len, z.data(), plain.data(), nullptr);
                for (int k = 0; k < len; ++k) {
                    float d = 0;
                    const float v = table_value(l, z[k], &d);
                    ASSERT_EQ(v, out[k]) << isa_name(isa) << " z " << z[k];
                    ASSERT_EQ(v, plain[k]) << isa_name(isa);
                    ASSERT_EQ(d, slope[k]) << isa_name(isa) << " z " << z[k];
                }
            }
        }
        set_kernel_isa(best_isa(), err);
    }
}

}  // namespace
}  // namespace lrp
