// SPDX-License-Identifier: BSD-3-Clause
// Structure preservation (issue #3): the structure layer reproduces the example as r grows, is
// periodic until shifted, and turbulence keeps the texture's orientation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <ostream>
#include <cstdio>
#include <string>

#include <lrp/analysis.h>
#include "tests/support/fidelity.h"
#include "tests/support/examples.h"
#include "tests/support/metrics.h"
#include <lrp/model.h>
#include "src/analysis/spectral_distance.h"
#include "src/core/window.h"
#include "src/eval/structure_value.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

Image crop(const Image& im, int x0, int y0, int w, int h) {
    Image out(w, h, 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) out.at(x, y) = im.at(x0 + x, y0 + y, 0);
    return out;
}

Model analyse(const Image& im, double r, unsigned cosines = 50) {
    AnalysisOptions opt;
    opt.cosines = cosines;
    opt.structure = r;
    Model m;
    std::string err;
    EXPECT_TRUE(analyze(im, opt, m, err)) << err;
    return m;
}

struct Texture {
    const char* name;
    Image (*make)();
};

Image brick() { return test::bundled_example("brick.png"); }
Image grass() { return test::bundled_example("grass.png"); }
Image gravel() { return test::bundled_example("gravel.png"); }
Image bandpass() { return test::filtered_noise(256, 41, 0.3, 0.08, test::oriented_bandpass); }
Image cosines() { return test::cosine_sum(256, 42); }
void PrintTo(const Texture& t, std::ostream* os) { *os << t.name; }

class StructurePsnr : public ::testing::TestWithParam<Texture> {};

// PSNR of n_R (layer "structure", one period at the best-matching position) against the input
// rises with r and reaches 35 dB at r = 1 (supplement fig. 8).
TEST_P(StructurePsnr, RisesWithRAndReproducesTheInputAtR1) {
    // 256 x 256 crops of the bundled 512^2 photographs: the same content, a quarter of the work.
    const Image full = GetParam().make();
    ASSERT_GT(full.width, 0);
    const Image input = full.width > 256 ? crop(full, 0, 0, 256, 256) : full;
    const std::vector<float> y = test::channel0(input);
    double previous = -1e9, first = 0;
    for (double r : {0.1, 0.3, 0.5, 1.0}) {
        const Model m = analyse(input, r);
        const Structure& st = m.channels[0].structure;
        std::vector<float> out = test::render_channel0(m, EvalParams{0, Layer::Structure}, input.width, input.height);
        int dx = 0, dy = 0;
        const double psnr = test::best_psnr_db(y, out, input.width, input.height, 2, &dx, &dy);
        std::printf(
            "[structure] %-8s r=%.1f |R|=%.3f%% raster %ux%u (%zu levels) error %.3f PSNR %.2f dB "
            "at (%d,%d) model %.1f KB\n",
            GetParam().name, r, 100.0 * st.region_fraction, st.samples_x, st.samples_y, st.levels.size(),
            double(st.relative_error), psnr, dx, dy, double(encode_model(m).size()) / 1024.0);
        EXPECT_GE(psnr, previous) << "r = " << r;  // equal when R does not grow
        if (r == 0.1) first = psnr;
        previous = psnr;
        if (r == 1.0) {
            EXPECT_GE(psnr, 35.0);
            EXPECT_GT(psnr, first + 10.0);
            EXPECT_EQ(dx, 0);  // n_R is aligned with the example: pixel (i, j) at (i + .5, j + .5)
            EXPECT_EQ(dy, 0);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Textures, StructurePsnr,
                         ::testing::Values(Texture{"brick", brick}, Texture{"grass", grass}, Texture{"gravel", gravel},
                                           Texture{"bandpass", bandpass}, Texture{"cosines", cosines}),
                         [](const auto& info) { return std::string(info.param.name); });

class Periodicity : public ::testing::TestWithParam<Texture> {};

// A 128^2 example rendered at 512^2: n_R repeats with the example's period; random shifting
// breaks it (maximum normalised autocorrelation at lags >= 48 px). The examples are broadband
// ones: a structure made of a few sinusoids (a narrow band-pass, bricks) correlates with itself
// at lags >= 48 px inside one shifted copy, and that periodicity is the texture's own.
TEST_P(Periodicity, ShiftingBreaksTheRepetition) {
    const Image full = GetParam().make();
    ASSERT_GT(full.width, 0);
    const Image small = crop(full, 0, 0, 128, 128);
    const Model m = analyse(small, 0.3);
    const std::vector<float> plain = test::render_channel0(m, EvalParams{3, Layer::Structure}, 512, 512);
    const std::vector<float> shifted = test::render_channel0(m, EvalParams{3, Layer::StructureShift}, 512, 512);
    const double a_plain = test::max_autocorrelation(plain, 512, 512, 48);
    const double a_shift = test::max_autocorrelation(shifted, 512, 512, 48);
    std::printf(
        "[periodicity] %-8s max autocorrelation at lags >= 48: structure %.3f, "
        "structure+shift %.3f\n",
        GetParam().name, a_plain, a_shift);
    EXPECT_GE(a_plain, 0.9);
    EXPECT_LE(a_shift, 0.35);
    // Shifting keeps the structure's variance (decorrelated copies, weights with sum w^2 = 1).
    EXPECT_NEAR(image_variance(shifted.data(), shifted.size()) / image_variance(plain.data(), plain.size()), 1.0, 0.15);
}

// Issue #26: random shifting at r = 1 is made of crisp copies of the example. A 156 px example
// (a crop of brick.png) rendered over 312 x 312 px: every shift cell whose interior (the cell less
// its fade bands) lies inside the render matches the example at some whole-texel offset at
// >= 35 dB. (The structure of cosine blocks it replaced read its 4 px blocks between their
// samples at the cells' offsets and came out as a maze of stripes.)
TEST(ShiftedStructure, IsMadeOfCrispCopiesOfTheExample) {
    const Image input = crop(brick(), 100, 60, 156, 156);
    const Model m = analyse(input, 1.0);
    ASSERT_TRUE(m.shift.present());
    const int n = 312;
    const std::vector<float> out = test::render_channel0(m, EvalParams{9, Layer::StructureShift}, n, n);
    const std::vector<float> y = test::channel0(input);
    const double cell = m.shift.cell_x, fade = 0.5 * double(m.shift.fade_x) * cell;
    ASSERT_EQ(m.shift.cell_x, m.shift.cell_y);  // no lattice in this crop: square cells
    const auto range = std::minmax_element(y.begin(), y.end());
    const double peak = double(*range.second) - double(*range.first);
    double worst = 1e9;
    int cells = 0;
    const ShiftFrame f = shift_frame(m);
    for (int row = 0; (row + 1) * cell <= n; ++row) {
        // The row's stagger, as the shift grid draws it.
        const double stagger = shift_row_offset(f, 9, row);
        for (int col = -1; (col + 1) * cell + stagger <= n; ++col) {
            const int x0 = int(std::ceil(col * cell + stagger + fade)), x1 = int((col + 1) * cell + stagger - fade);
            const int y0 = int(std::ceil(row * cell + fade)), y1 = int((row + 1) * cell - fade);
            if (x0 < 0 || x1 > n || x1 - x0 < 8 || y1 - y0 < 8) continue;
            // The best whole-texel offset into the example, within 2 texels of the cell's
            // displacement (pixel (i, j) reads the example at (i + 1/2, j + 1/2) + d).
            double dx, dy;
            shift_displacement(f, 9, col, row, stagger, dx, dy);
            double best = 0;
            for (int ey = -2; ey <= 2; ++ey)
                for (int ex = -2; ex <= 2; ++ex) {
                    const int ox = x0 + int(dx) + ex, oy = y0 + int(dy) + ey;
                    if (ox < 0 || oy < 0 || ox + (x1 - x0) > input.width || oy + (y1 - y0) > input.height) continue;
                    double se = 0;
                    for (int j = y0; j < y1; ++j)
                        for (int i = x0; i < x1; ++i) {
                            const double d =
                                out[size_t(j) * n + i] - y[size_t(oy + j - y0) * input.width + ox + i - x0];
                            se += d * d;
                        }
                    const double mse = se / double((x1 - x0) * (y1 - y0));
                    best = std::max(best, 10.0 * std::log10(peak * peak / std::max(mse, 1e-20)));
                }
            worst = std::min(worst, best);
            ++cells;
        }
    }
    std::printf("[shift] %d cell interiors of %.0f px cells, worst PSNR against the example %.1f dB\n", cells, cell,
                worst);
    EXPECT_GE(cells, 4);
    EXPECT_GE(worst, 35.0);
}

// Eq. M12b: where neighbouring copies cross-fade, the blend has the variance one copy has there.
// A quilted fabric's copies line up on its lattice (whole tiles), so they nearly agree in the
// fades (which lie on its seams), and a power-complementary fade (the correlation taken as 0)
// brightens every seam.
TEST(ShiftedStructure, FadesKeepTheVarianceOfCorrelatedCopies) {
    const Model m = analyse(test::bundled_example("textures/fabric_quilted_grey_96.png"), 1.0);
    ASSERT_TRUE(m.shift.present());
    ASSERT_EQ(m.shift.lattice_rank, 2U);
    const Structure& st = m.channels[0].structure;
    // In the fades of 16 x 16 cells at 4 seeds: the mean square of the blend over that of the
    // copy of the largest weight alone.
    auto ratio = [&](const ShiftFrame& f) {
        double blend = 0, single = 0;
        for (uint32_t seed = 0; seed < 4; ++seed)
            for (double y = 0.25; y < 16.0 * f.cell_y; y += 0.5)
                for (double x = 0.25; x < 16.0 * f.cell_x; x += 0.5) {
                    const ShiftCells c = shift_cells(f, seed, x, y, false);
                    int b = c.wy[0] >= c.wy[1] ? 0 : 1;
                    int a = c.wx[b][0] >= c.wx[b][1] ? 0 : 1;
                    const float w = c.wy[b] * c.wx[b][a];
                    if (w >= 1.0f) continue;  // inside a cell
                    double dx, dy;
                    shift_displacement(f, seed, c.col[b] + a, c.row + b, c.stagger[b], dx, dy);
                    const double one = structure_value(st, m.input_width, m.input_height, x + dx, y + dy);
                    const double v = shifted_structure_value(st, f, seed, x, y);
                    blend += v * v, single += one * one;
                }
        return blend / single;
    };
    const ShiftFrame f = shift_frame(m);
    ShiftFrame decorrelated = f;
    decorrelated.correlation_x = decorrelated.correlation_y = 0.0f;
    const double kept = ratio(f), power = ratio(decorrelated);
    std::printf(
        "[shift] fabric: copies correlated %.2f x %.2f; in the fades, the blend's variance over one "
        "copy's %.3f (%.3f with a power-complementary fade)\n",
        double(m.shift.correlation_x), double(m.shift.correlation_y), kept, power);
    EXPECT_GT(m.shift.correlation_x, 0.5f);
    EXPECT_GT(m.shift.correlation_y, 0.5f);
    EXPECT_NEAR(kept, 1.0, 0.1);
    EXPECT_GT(power, 1.2);  // what the correlation corrects
}

INSTANTIATE_TEST_SUITE_P(Textures, Periodicity, ::testing::Values(Texture{"gravel", gravel}, Texture{"grass", grass}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(Turbulence, ZeroIsIdenticalAndPositiveKeepsOrientation) {
    const Image input = bandpass();  // oriented: PSD bumps at +-(0.08, 0.05)
    const Model m = analyse(input, 0.5);
    const int n = 512;
    EvalParams none{5, Layer::StructureShift};
    EvalParams zero = none;
    zero.turbulence = 0.0f;
    EvalParams some = none;
    some.turbulence = 6.0f;  // about the feature size of a 0.094 cycle/px pattern
    const std::vector<float> a = test::render_channel0(m, none, n, n);
    const std::vector<float> b = test::render_channel0(m, zero, n, n);
    const std::vector<float> c = test::render_channel0(m, some, n, n);
    EXPECT_EQ(a, b);
    double diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff += std::fabs(a[i] - c[i]);
    EXPECT_GT(diff / a.size(), 0.1 * std::sqrt(image_variance(a.data(), a.size())));
    const WelchOptions wo{64, 32, true, false};
    const double ta = test::psd_orientation_deg(welch_psd(a.data(), n, n, wo), 64);
    const double tc = test::psd_orientation_deg(welch_psd(c.data(), n, n, wo), 64);
    double moved = std::fabs(ta - tc);
    moved = std::min(moved, 180.0 - moved);
    std::printf("[turbulence] orientation %.2f deg without, %.2f deg with sigma = 6 (moved %.2f)\n", ta, tc, moved);
    EXPECT_LT(moved, 10.0);
}

}  // namespace
}  // namespace lrp
