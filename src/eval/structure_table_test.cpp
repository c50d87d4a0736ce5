// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/structure_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include "src/eval/palette_eval.h"
#include "src/core/constants.h"
#include "src/eval/prefilter.h"
#include "src/eval/structure_value.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

// `image` analysed with structure r = 0.3.
Model structured(const Image& image) {
    AnalysisOptions opt;
    opt.structure = 0.3;
    Model m;
    std::string err;
    EXPECT_TRUE(analyze(image, opt, m, err)) << err;
    EXPECT_TRUE(m.channels[0].structure.present());
    return m;
}

// A grey band-pass example of n x n pixels, structured.
Model structured(int n, uint32_t seed) {
    return structured(test::filtered_noise(n, seed, 0.3, 0.08, test::oriented_bandpass));
}

// The filtered n_R exactly: the Fourier series of the period's samples, each coefficient times
// K(f) (eq. M17), in double precision, at (x, y).
struct FourierSeries {
    int w, h;
    std::vector<std::complex<double>> c;  // DFT / (w h), [ky * w + kx]
    double value(Footprint fp, double x, double y) const {
        std::complex<double> sum = 0;
        for (int ky = 0; ky < h; ++ky)
            for (int kx = 0; kx < w; ++kx) {
                // A Nyquist bin of an even count holds e^{i pi n} at the samples: its frequency's
                // sign does not matter there.
                const int sx = kx <= w / 2 ? kx : kx - w, sy = ky <= h / 2 ? ky : ky - h;
                const double fx = double(sx) / w, fy = double(sy) / h;
                const double k = std::exp(-double(kFilterExponent) * (fp.x * fp.x * fx * fx + fp.y * fp.y * fy * fy));
                sum += c[size_t(ky) * w + kx] * k * std::polar(1.0, 2 * kPiD * (fx * (x - 0.5) + fy * (y - 0.5)));
            }
        return sum.real();
    }
};

FourierSeries series(const std::vector<float>& period, int w, int h) {
    FourierSeries s{w, h, std::vector<std::complex<double>>(size_t(w) * h)};
    for (int ky = 0; ky < h; ++ky)
        for (int kx = 0; kx < w; ++kx) {
            std::complex<double> sum = 0;
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    sum += double(period[size_t(y) * w + x]) *
                           std::polar(1.0, -2 * kPiD * (double(kx) * x / w + double(ky) * y / h));
            s.c[size_t(ky) * w + kx] = sum / double(w * h);
        }
    return s;
}

// Eq. M11: the structure at the texel centres is the raster's samples, exactly (Catmull-Rom
// interpolates); between them it is C1 and bounded by its neighbours' range plus Catmull-Rom's
// overshoot.
TEST(StructureTable, RasterIsTheStructureAtTexelCentres) {
    const Model m = structured(64, 3);
    const Structure& st = m.channels[0].structure;
    ASSERT_EQ(st.samples_x, m.input_width);
    for (uint32_t y = 0; y < m.input_height; ++y)
        for (uint32_t x = 0; x < m.input_width; ++x)
            ASSERT_EQ(structure_value(st, m.input_width, m.input_height, x + 0.5, y + 0.5),
                      st.samples[size_t(y) * m.input_width + x]);
    // Periodic: a whole period away is the same bits.
    EXPECT_EQ(structure_value(st, m.input_width, m.input_height, 10.3 + 640.0, 7.9 - 128.0),
              structure_value(st, m.input_width, m.input_height, 10.3, 7.9));
}

// Eq. M19: the table is the Gaussian-filtered n_R; between samples the Catmull-Rom interpolation
// stays close to the exact series. A raster of a size with a prime factor (61) gets tables of
// 2-3-5-smooth sizes: they still follow the series of its samples.
class StructureTableSize : public ::testing::TestWithParam<int> {};

TEST_P(StructureTableSize, FollowsTheFilteredFourierSeries) {
    const Model m = structured(GetParam(), 5);
    const Structure& st = m.channels[0].structure;
    const int w = int(m.input_width), h = int(m.input_height);
    const FourierSeries fs = series(st.samples, w, h);
    const double sigma = std::sqrt(double(m.channels[0].variance));
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-300.0, 300.0);
    std::vector<double> xs(300), ys(300);
    for (int i = 0; i < 300; ++i) xs[i] = u(rng), ys[i] = u(rng);
    // The raster's own interpolation (no footprint) against the series of its samples: what
    // Catmull-Rom between texels gives up to the band-limited interpolant.
    double unfiltered = 0;
    for (int i = 0; i < 300; ++i)
        unfiltered = std::max(unfiltered, std::fabs(structure_table_value(raster_of(st, w, h), xs[i], ys[i]) -
                                                    fs.value(Footprint{}, xs[i], ys[i])));
    for (float width : {2.0f, 6.0f, 20.0f, 200.0f}) {
        const Footprint fp{width, width};
        const std::vector<StructureTable> t = make_structure_tables(st, m.input_width, m.input_height, {fp}, {true});
        ASSERT_TRUE(t[0].present());
        double sum2 = 0, err2 = 0, worst = 0;
        for (int i = 0; i < 300; ++i) {
            const double exact = fs.value(fp, xs[i], ys[i]), got = structure_table_value(raster_of(t[0]), xs[i], ys[i]);
            sum2 += exact * exact, err2 += (got - exact) * (got - exact);
            worst = std::max(worst, std::fabs(got - exact));
        }
        const double rms = std::sqrt(sum2 / 300), err = std::sqrt(err2 / 300);
        // Exact at the samples.
        double at_samples = 0;
        for (uint32_t s = 0; s < t[0].nx; s += 3) {
            const double x = 0.5 + s * double(w) / t[0].nx, y = 0.5 + (s % t[0].ny) * double(h) / t[0].ny;
            at_samples =
                std::max(at_samples, std::fabs(structure_table_value(raster_of(t[0]), x, y) - fs.value(fp, x, y)));
        }
        const bool capped = t[0].nx < std::ceil(8.0 * w / width);
        std::printf(
            "[table] footprint %6.1f: %u x %u samples%s, rms %.4g, error rms %.3g (%.2g relative), max %.3g, "
            "at samples %.3g; unfiltered raster max %.3g; channel sigma %.3g\n",
            double(width), t[0].nx, t[0].ny, capped ? " (the raster's)" : "", rms, err, err / std::max(rms, 1e-30),
            worst, at_samples, unfiltered, sigma);
        // kissfft in float: exact to 1e-5 of sigma at fast radices; a prime count (61) goes
        // through its generic butterfly, O(n) operations per output, to 1e-4.
        EXPECT_LE(at_samples, (w == 61 ? 1e-4 : 1e-5) * sigma);
        if (capped) {
            // A table of the raster's spacing (footprints under 8 texels): between samples no
            // farther from the filtered series than the raster itself is from its own.
            EXPECT_LE(worst, unfiltered);
        } else {
            // 8 samples per footprint width: at most 1e-3 of the channel's sigma anywhere (60 dB
            // below the texture's contrast), and within 0.1% RMS of what the filter leaves where
            // that is a tenth of sigma.
            EXPECT_LE(worst, 1e-3 * sigma);
            if (rms >= 0.1 * sigma) {
                EXPECT_LE(err, 1e-3 * rms);
            }
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Sizes, StructureTableSize, ::testing::Values(64, 61));

// A footprint much wider than the period leaves n_R's mean only: a flat table, of that mean.
TEST(StructureTable, FootprintWiderThanThePeriodLeavesTheMean) {
    const Model m = structured(64, 7);
    const Structure& st = m.channels[0].structure;
    double mean = 0;
    for (float v : st.samples) mean += v;
    mean /= double(st.samples.size());
    const std::vector<StructureTable> t =
        make_structure_tables(st, m.input_width, m.input_height, {Footprint{5000, 5000}}, {true});
    ASSERT_EQ(t[0].nx, 8U);
    for (double x : {-1e4, 3.3, 77.7, 1e5})
        EXPECT_NEAR(structure_table_value(raster_of(t[0]), x, 0.25 * x), mean, 1e-6);
}

// Point samples read the model's raster; every footprint reads a filtered table, no larger than
// the raster (it holds no finer detail) and 8 samples per footprint width where that is fewer.
TEST(StructureTable, EveryFootprintReadsAFilteredTable) {
    const Model m = structured(64, 3);
    const Structure& st = m.channels[0].structure;
    EXPECT_FALSE(structure_table_wanted(st, Footprint{}));
    EXPECT_TRUE(structure_table_wanted(st, Footprint{0.1f, 0.1f}));
    EXPECT_FALSE(prepare_eval(m, EvalParams{}).structure_table[0]);
    for (float w : {0.5f, 4.0f, 16.0f}) {
        EvalParams params;
        params.footprint = {w, w};
        const EvalPlan p = prepare_eval(m, params);
        ASSERT_TRUE(p.structure_table[0]);
        EXPECT_EQ(p.structure_table[0]->nx,
                  std::min<uint32_t>(64, std::max<uint32_t>(8, uint32_t(std::ceil(8 * 64 / w)))));
        EXPECT_FALSE(p.structure_left_out[0]);
    }
}

// Eq. M19: where the shift grid's cells are smaller than the footprint and the
// filter leaves under 1e-3 of the variance, the shifted structure is left out (its variance in
// the residual); the unshifted layer keeps its table.
TEST(StructureTable, ShiftedStructureUnderCoarseFootprintsIsLeftOut) {
    const Model m = structured(test::palette_texture(64, 5));
    const double w = 4.0 * m.input_width;
    const Footprint fp{float(w), float(w)};
    const EvalPlan all = prepare_eval(m, EvalParams{2, Layer::All, 0.0f, fp});
    const EvalPlan plain = prepare_eval(m, EvalParams{2, Layer::Structure, 0.0f, fp});
    for (uint32_t c = 0; c < 2; ++c) {
        ASSERT_TRUE(m.channels[c].structure.present());
        EXPECT_TRUE(all.structure_left_out[c]);
        EXPECT_FALSE(all.structure_table[c]);
        // The unshifted layer keeps n_R filtered, here its period's mean (a table of it, or left
        // out where that is exactly 0).
        EXPECT_NEAR(evaluate_channel(m, plain, c, 77.7, 12.3), m.channels[c].mean,
                    1e-5 * std::sqrt(double(m.channels[c].variance)));
        // The residual holds the whole structure variance, and the noise's (all of it: every
        // stratum is left out at this footprint).
        double noise = 0;
        for (float a : m.channels[c].amplitude) noise += 0.5 * double(a) * a;
        EXPECT_GT(double(all.residual_variance[c]), noise);
    }
    // The value: the mean, then the expected palette colour under the whole variance.
    float rgb[3], expected[3];
    evaluate(m, all, 123.4, -567.8, rgb);
    expected_palette_colour(m.palette, coordinate_lookups(m, all), m.channels[0].mean, m.channels[1].mean,
                            all.residual_variance[0], all.residual_variance[1], expected);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb[k], expected[k]);
}

}  // namespace
}  // namespace lrp
