// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/analysis.h>
#include <lrp/engine.h>
#include "src/analysis/random_phase_fit.h"
#include "src/analysis/texture_statistics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <lrp/model.h>
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

// Eq. M22: by default the channel describes the Gaussianised example (mean 0, variance 1) and
// its table spans the example's range, from its minimum to its maximum.
TEST(Analysis, HistogramModelsTheGaussianisedExample) {
    Image im = test::filtered_noise(200, 4, 0.25, 0.07, test::pink_isotropic);
    for (float& v : im.pixels) v = v * v * 4.0f;  // skewed, non-negative
    Model m;
    std::string err;
    AnalysisOptions opt;
    opt.structure = 0.3;
    ASSERT_TRUE(analyze(im, opt, m, err)) << err;
    const Channel& ch = m.channels[0];
    ASSERT_TRUE(ch.histogram.present());
    EXPECT_EQ(ch.histogram.y.size(), kValueTableKnots);
    EXPECT_NEAR(ch.mean, 0.0, 1e-3);
    EXPECT_NEAR(ch.variance, 1.0, 0.01);
    const auto range = std::minmax_element(im.pixels.begin(), im.pixels.end());
    EXPECT_EQ(ch.histogram.y.front(), *range.first);
    EXPECT_EQ(ch.histogram.y.back(), *range.second);
    std::string why;
    EXPECT_TRUE(validate_model(m, why)) << why;
}

TEST(Analysis, ModelCarriesTheInputsMeanVarianceAndBudget) {
    Image im = test::filtered_noise(200, 4, 0.25, 0.07, test::pink_isotropic);
    Model m;
    std::string err;
    AnalysisOptions opt;
    opt.cosines = 50;
    opt.structure = 0;
    opt.histogram = false;  // the example's own values (with a table: its Gaussianised ones)
    ASSERT_TRUE(analyze(im, opt, m, err)) << err;
    const Channel& ch = m.channels[0];
    EXPECT_FALSE(ch.histogram.present());
    EXPECT_NEAR(ch.mean, 0.25, 1e-5);
    EXPECT_NEAR(ch.variance, 0.07 * 0.07, 1e-6);
    double energy = 0, amp = 0;
    for (const Stratum& s : ch.strata) energy += s.energy;
    for (float a : ch.amplitude) amp += 0.5 * double(a) * a;  // eq. M3: Var = sum A^2 / 2
    EXPECT_NEAR(energy / ch.variance, 1.0, 1e-4);
    EXPECT_NEAR(amp / ch.variance, 1.0, 1e-4);
    EXPECT_EQ(ch.amplitude.size(), 50u);
    EXPECT_EQ(ch.strata.size(), 4u);
    EXPECT_EQ(m.welch_block, 64u);
    // Strata are equal-energy shares.
    for (const Stratum& s : ch.strata) EXPECT_NEAR(s.energy / ch.variance, 0.25, 0.05);
    // Higher-PSD strata have fewer bins and larger windows.
    for (size_t s = 1; s < ch.strata.size(); ++s) {
        EXPECT_GE(ch.strata[s].bins, ch.strata[s - 1].bins);
        EXPECT_LE(ch.strata[s].delta, ch.strata[s - 1].delta);
    }
}

// The structure holds r of the energy as a raster of the example's size; the random phase gets
// all J cosines and carries what the shifted structure does not show, so the texture carries the
// example's variance (measured on renders of 4 seeds). At r = 1 there is no noise: the copies
// show the statistics of the part of the example they read, here 0.85 of the variance (this
// band-pass sample's centre varies less than its borders), which is the example's, not checked here.
TEST(Analysis, StructureHoldsItsShareOfTheEnergy) {
    Image im = test::filtered_noise(128, 4, 0.25, 0.07, test::oriented_bandpass);
    for (double r : {0.1, 0.3, 0.5, 1.0}) {
        Model m;
        std::string err;
        AnalysisOptions opt;
        opt.cosines = 50;
        opt.structure = r;
        opt.histogram = false;
        ASSERT_TRUE(analyze(im, opt, m, err)) << err;
        const Channel& ch = m.channels[0];
        const Structure& st = ch.structure;
        ASSERT_TRUE(st.present());
        EXPECT_EQ(st.samples_x, 128u);
        EXPECT_EQ(st.samples.size(), size_t(128) * 128);
        EXPECT_GE(st.energy / ch.variance, r - 2e-3);  // R holds at least r of the energy
        EXPECT_GT(st.region_fraction, 0.0f);
        EXPECT_TRUE(m.shift.present());
        if (r == 1.0) {
            EXPECT_TRUE(ch.strata.empty());
        } else {
            EXPECT_EQ(ch.amplitude.size(), 50u);
        }
        double var = 0;
        for (uint32_t seed = 1; seed <= 4; ++seed) {
            View view;
            view.plan = prepare_eval(m, EvalParams{seed});
            std::vector<float> out(size_t(512) * 512);
            render_fast(m, view, 0, 0, 512, 512, out.data());
            double mean = 0, sum2 = 0;
            for (float v : out) mean += v;
            mean /= double(out.size());
            for (float v : out) sum2 += (v - mean) * (v - mean);
            var += sum2 / double(out.size()) / 4.0;
        }
        std::printf("[analysis] r = %.1f: structure %.3f of the variance, rendered variance %.3f of it\n", r,
                    st.energy / ch.variance, var / ch.variance);
        if (r < 1.0) {
            EXPECT_NEAR(var / ch.variance, 1.0, 0.05) << "r = " << r;
        }
    }
}

// The size budget: a raster that does not fit is made coarser, the random phase taking the
// detail it misses, and the summary says so.
TEST(Analysis, BudgetCoarsensTheRaster) {
    // Broadband (1 / f^2): a raster of every other texel misses real detail.
    const Image im = test::filtered_noise(256, 4, 0.2, 0.05, test::pink_isotropic);
    AnalysisOptions opt;
    opt.structure = 1.0;
    opt.max_kb = 50;
    Model m;
    std::string err, note, budget;
    ASSERT_TRUE(analyze(im, opt, m, err, &note, &budget)) << err;
    const Structure& st = m.channels[0].structure;
    EXPECT_LT(st.samples_x, 256u);
    EXPECT_LE(double(encode_model(m).size()), 50.0 * 1024);
    EXPECT_FALSE(m.channels[0].strata.empty());  // the detail the raster misses
    EXPECT_NE(budget.find("structure raster every"), std::string::npos) << budget;
    EXPECT_GT(st.relative_error, 0.01f);
}

TEST(Analysis, IsDeterministic) {
    Image im = test::filtered_noise(64, 8, 0.5, 0.1, test::oriented_bandpass);
    Model a, b;
    std::string err;
    ASSERT_TRUE(analyze(im, AnalysisOptions{}, a, err));
    ASSERT_TRUE(analyze(im, AnalysisOptions{}, b, err));
    EXPECT_EQ(encode_model(a), encode_model(b));
}

TEST(Analysis, DeltaRuleFollowsTheWindowBandwidth) {
    // Eq. M5: Delta = N sqrt(J_S / |S|_eff) / c^2, so 4x the bins halves Delta.
    EXPECT_NEAR(stratum_delta(256, 12, 4000, 1.0f) / stratum_delta(256, 12, 1000, 1.0f), 0.5, 1e-6);
    EXPECT_NEAR(stratum_delta(256, 12, 1000, 2.0f) / stratum_delta(256, 12, 1000, 1.0f), 2.0, 1e-6);
    EXPECT_EQ(stratum_delta(256, 12, 1, 1.0f), 256.0f);  // clamped to the block size
    EXPECT_EQ(stratum_delta(256, 1, 1e9, 1.0f), 2.0f);   // and to 2 px
    EXPECT_EQ(analysis_block_size(512, 512), 256);
    EXPECT_EQ(analysis_block_size(300, 1000), 128);
    EXPECT_EQ(analysis_block_size(16, 16), 8);
}

TEST(Analysis, BadImagesAreRefusedWithAReason) {
    Model m;
    std::string err;
    Image small(15, 40, 1);
    EXPECT_FALSE(analyze(small, AnalysisOptions{}, m, err));
    EXPECT_NE(err.find("smaller"), std::string::npos);

    Image flat(64, 64, 1);
    for (float& p : flat.pixels) p = 0.7f;
    EXPECT_FALSE(analyze(flat, AnalysisOptions{}, m, err));
    EXPECT_NE(err.find("constant"), std::string::npos);

    Image nan = test::filtered_noise(64, 1, 0.5, 0.1, test::oriented_bandpass);
    nan.at(10, 20) = std::numeric_limits<float>::quiet_NaN();
    EXPECT_FALSE(analyze(nan, AnalysisOptions{}, m, err));
    EXPECT_NE(err.find("(10, 20)"), std::string::npos);
    nan.at(10, 20) = std::numeric_limits<float>::infinity();
    EXPECT_FALSE(analyze(nan, AnalysisOptions{}, m, err));

    Image ok = test::filtered_noise(64, 1, 0.5, 0.1, test::oriented_bandpass);
    AnalysisOptions zero;
    zero.cosines = 0;
    EXPECT_FALSE(analyze(ok, zero, m, err));
    AnalysisOptions huge;
    huge.cosines = 100000;
    EXPECT_FALSE(analyze(ok, huge, m, err));
    EXPECT_NE(err.find("cosines"), std::string::npos);
    for (double r : {-0.01, 1.01}) {
        AnalysisOptions bad_r;
        bad_r.structure = r;
        EXPECT_FALSE(analyze(ok, bad_r, m, err));
        EXPECT_NE(err.find("[0, 1]"), std::string::npos);
    }
}

TEST(Analysis, ColourInputIsReducedToLuminance) {
    Image grey = test::filtered_noise(64, 2, 0.5, 0.1, test::oriented_bandpass);
    Image rgb(64, 64, 3);
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) rgb.at(x, y, c) = grey.at(x, y);
    Model a, b;
    std::string err;
    ASSERT_TRUE(analyze(grey, AnalysisOptions{}, a, err));
    ASSERT_TRUE(analyze(rgb, AnalysisOptions{}, b, err));
    EXPECT_NEAR(a.channels[0].variance, b.channels[0].variance, 1e-6 * a.channels[0].variance);
    EXPECT_NEAR(a.channels[0].mean, b.channels[0].mean, 1e-6);
}

}  // namespace
}  // namespace lrp

namespace lrp {
namespace {

// A stationary texture: white noise smoothed by a 5-tap box along each axis, then thresholded
// here and there (edges for the statistics to see).
std::vector<float> blotches(int w, int h, uint32_t seed) {
    std::vector<float> noise(size_t(w) * h), out(noise.size());
    uint32_t s = seed;
    for (float& v : noise) s = s * 1664525u + 1013904223u, v = float(s >> 8) / 16777216.0f;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double sum = 0;
            for (int d = -2; d <= 2; ++d)
                sum += noise[size_t(y) * w + size_t(std::clamp(x + d, 0, w - 1))] +
                       noise[size_t(std::clamp(y + d, 0, h - 1)) * w + size_t(x)];
            out[size_t(y) * w + x] = sum / 10.0 > 0.55 ? 1.0f : float(sum / 10.0);
        }
    return out;
}

TEST(TextureStatistics, WindowsAreTheWholeUpTo1024AndEstimateItPast) {
    // Up to kStatisticsWindow a side: the same numbers as the whole image.
    const std::vector<float> small = blotches(300, 200, 3);
    const std::vector<double> scales = statistics_scales(300, 200);
    const TextureStatistics whole = texture_statistics(small, 300, 200, scales);
    const TextureStatistics same = texture_statistics_windowed(small, 300, 200, scales);
    EXPECT_EQ(same.envelope, whole.envelope);
    EXPECT_EQ(same.coupling, whole.coupling);
    EXPECT_EQ(same.marginal, whole.marginal);
    // Past it (2 x 1 windows of 600 x 240): close to the whole image's statistics, far closer than
    // to another texture's (the same noise, unthresholded).
    const int w = 2 * kStatisticsWindow + 152, h = 240;
    const std::vector<float> wide = blotches(w, h, 5);
    const std::vector<double> s = statistics_scales(w, h);
    const TextureStatistics a = texture_statistics(wide, w, h, s), b = texture_statistics_windowed(wide, w, h, s);
    std::vector<float> soft = wide;
    for (float& v : soft) v = v >= 1.0f ? 0.55f : v;
    const TextureStatistics other = texture_statistics(soft, w, h, s);
    EXPECT_NE(b.envelope, a.envelope);
    EXPECT_LT(statistics_distance(a, b), 0.2 * statistics_distance(a, other));
    // A flat window (the last third here) is left out: the statistics stay finite, those of the
    // textured windows.
    std::vector<float> flat = wide;
    for (int y = 0; y < h; ++y)
        for (int x = 2 * w / 3; x < w; ++x) flat[size_t(y) * w + x] = 0.5f;
    const TextureStatistics f = texture_statistics_windowed(flat, w, h, s);
    for (const auto* v : {&f.envelope, &f.coupling, &f.marginal})
        for (const double x : *v) ASSERT_TRUE(std::isfinite(x));
    EXPECT_LT(statistics_distance(f, b), 0.2 * statistics_distance(a, other));
}

}  // namespace
}  // namespace lrp
