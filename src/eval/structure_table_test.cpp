// SPDX-License-Identifier: BSD-3-Clause
#include "eval/structure_table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include "eval/palette_eval.h"
#include "core/constants.h"
#include "eval/prefilter.h"
#include "eval/structure_value.h"
#include "synthetic.h"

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
                const int sx = kx <= w / 2 ? kx : kx - w, sy = ky <= h / 2 ? ky : ky - h;
                if (2 * std::abs(sx) == w || 2 * std::abs(sy) == h) continue;  // Nyquist: K ~ 0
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

TEST(StructureTable, PeriodIsTheReferenceStructureAtTexelCentres) {
    const Model m = structured(64, 3);
    const Structure& st = m.channels[0].structure;
    const std::vector<float> period = structure_period(st, m.input_width, m.input_height, m.input_width, m.input_height);
    double worst = 0;
    for (uint32_t y = 0; y < m.input_height; ++y)
        for (uint32_t x = 0; x < m.input_width; ++x)
            worst = std::max(worst, double(std::fabs(period[size_t(y) * m.input_width + x] -
                                                     structure_value(st, m.input_width, m.input_height, x + 0.5, y + 0.5))));
    EXPECT_LE(worst, 1e-5 * std::sqrt(m.channels[0].variance));
}

// Eq. M19: the table is the Gaussian-filtered n_R; between samples the Catmull-Rom interpolation
// stays close to the exact series.
// An example of a prime size (61) has its period sampled at 64 points (period_samples): the
// table still follows the series of its texel-centre samples.
class StructureTableSize : public ::testing::TestWithParam<int> {};

TEST_P(StructureTableSize, FollowsTheFilteredFourierSeries) {
    const Model m = structured(GetParam(), 5);
    const Structure& st = m.channels[0].structure;
    const int w = int(m.input_width), h = int(m.input_height);
    const FourierSeries fs = series(structure_period(st, m.input_width, m.input_height, w, h), w, h);
    const uint32_t mx = period_samples(m.input_width), my = period_samples(m.input_height);
    const std::vector<float> period = structure_period(st, m.input_width, m.input_height, mx, my);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-300.0, 300.0);
    for (float width : {2.0f, 6.0f, 20.0f, 200.0f}) {
        const Footprint fp{width, width};
        const std::vector<StructureTable> t =
            make_structure_tables(period, mx, my, m.input_width, m.input_height, {fp}, {true});
        ASSERT_TRUE(t[0].present());
        double sum2 = 0, err2 = 0, worst = 0;
        for (int i = 0; i < 300; ++i) {
            const double x = u(rng), y = u(rng);
            const double exact = fs.value(fp, x, y), got = structure_table_value(t[0], x, y);
            sum2 += exact * exact, err2 += (got - exact) * (got - exact);
            worst = std::max(worst, std::fabs(got - exact));
        }
        const double rms = std::sqrt(sum2 / 300), err = std::sqrt(err2 / 300);
        // Exact at the samples (when the period was sampled at the texel centres, as the series:
        // another sampling of n_R is another band-limited interpolant of it).
        double at_samples = 0;
        for (uint32_t s = 0; s < t[0].nx; s += 3) {
            const double x = 0.5 + s * double(w) / t[0].nx, y = 0.5 + (s % t[0].ny) * double(h) / t[0].ny;
            at_samples = std::max(at_samples, std::fabs(structure_table_value(t[0], x, y) - fs.value(fp, x, y)));
        }
        std::printf("[table] footprint %6.1f: %u x %u samples, rms %.4g, error rms %.3g (%.2g relative), max %.3g, "
                    "at samples %.3g; channel sigma %.3g\n",
                    double(width), t[0].nx, t[0].ny, rms, err, err / std::max(rms, 1e-30), worst, at_samples,
                    std::sqrt(double(m.channels[0].variance)));
        if (mx == m.input_width && my == m.input_height) {
            EXPECT_LE(at_samples, 1e-5 * std::sqrt(m.channels[0].variance));
        }
        // Invisible: at most 1e-3 of the channel's sigma anywhere (60 dB below the texture's
        // contrast), and within 0.1% RMS of what the filter leaves where that is a tenth of sigma.
        const double sigma = std::sqrt(double(m.channels[0].variance));
        EXPECT_LE(worst, 1e-3 * sigma);
        if (rms >= 0.1 * sigma) {
            EXPECT_LE(err, 1e-3 * rms);
        }
    }
}

INSTANTIATE_TEST_SUITE_P(Sizes, StructureTableSize, ::testing::Values(64, 61));

// A footprint much wider than the period leaves n_R's mean only: a flat table, of that mean.
TEST(StructureTable, FootprintWiderThanThePeriodLeavesTheMean) {
    const Model m = structured(64, 7);
    const Structure& st = m.channels[0].structure;
    const std::vector<float> period = structure_period(st, m.input_width, m.input_height, m.input_width, m.input_height);
    double mean = 0;
    for (float v : period) mean += v;
    mean /= double(period.size());
    const std::vector<StructureTable> t =
        make_structure_tables(period, m.input_width, m.input_height, m.input_width, m.input_height,
                              {Footprint{5000, 5000}}, {true});
    ASSERT_EQ(t[0].nx, 8U);
    for (double x : {-1e4, 3.3, 77.7, 1e5}) EXPECT_NEAR(structure_table_value(t[0], x, 0.25 * x), mean, 1e-6);
}

// Tables are used where blocks are narrow against the footprint, never for point samples.
TEST(StructureTable, WantedForCoarseFootprintsOnly) {
    const Model m = structured(64, 3);
    const Structure& st = m.channels[0].structure;
    const double block = double(m.input_width) / st.blocks_x;
    EXPECT_FALSE(structure_table_wanted(st, m.input_width, m.input_height, Footprint{}));
    EXPECT_FALSE(structure_table_wanted(st, m.input_width, m.input_height,
                                        Footprint{float(block / 8.5), float(block / 8.5)}));
    EXPECT_TRUE(structure_table_wanted(st, m.input_width, m.input_height,
                                       Footprint{float(block / 7.5), float(block / 7.5)}));
    const double w = std::min(block, m.input_width / 4.0);  // within the half-period shift cells
    EvalParams params;
    params.footprint = {float(w), float(w)};
    const EvalPlan p = prepare_eval(m, params);
    ASSERT_TRUE(p.structure_table[0]);
    EXPECT_TRUE(p.structure_table[0]->present());
    EXPECT_FALSE(p.structure_left_out[0]);
}

// Eq. M19: where the shift grid's half-period cells are smaller than the footprint and the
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
        EXPECT_FALSE(plain.structure_left_out[c]);
        ASSERT_TRUE(plain.structure_table[c]);
        // The residual holds the whole structure variance, and the noise's (all of it: every
        // stratum is left out at this footprint).
        double noise = 0;
        for (float a : m.channels[c].amplitude) noise += 0.5 * double(a) * a;
        EXPECT_GT(double(all.residual_variance[c]), noise);
    }
    // The value: the mean, then the expected palette colour under the whole variance.
    float rgb[3], expected[3];
    evaluate(m, all, 123.4, -567.8, rgb);
    expected_palette_colour(m.palette, coordinate_lookups(m, all), m.channels[0].mean, m.channels[1].mean, all.residual_variance[0],
                            all.residual_variance[1], expected);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb[k], expected[k]);
}

}  // namespace
}  // namespace lrp
