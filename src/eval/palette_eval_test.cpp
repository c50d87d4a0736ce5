// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/palette_eval.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>

#include <lrp/analysis.h>

#include "src/core/constants.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

Model palette_model() {
    AnalysisOptions opt;
    opt.structure = 0;
    Model m;
    std::string err;
    EXPECT_TRUE(analyze(test::palette_texture(96, 7), opt, m, err)) << err;
    return m;
}

// Eq. M18: the expected palette colour is the mean colour of Gaussian (index, coordinate).
TEST(PaletteEval, ExpectedPaletteColourIsTheMonteCarloMean) {
    const Model m = palette_model();
    ASSERT_TRUE(m.palette.present());
    std::mt19937 rng(3);
    std::normal_distribution<double> g;
    for (auto [i, v, vi, vv] :
         {std::array<float, 4>{0.1f, 0.3f, 0.05f, 0.2f}, std::array<float, 4>{-0.6f, -1.5f, 0.3f, 1.0f},
          std::array<float, 4>{0.9f, 2.5f, 0.01f, 0.0f}, std::array<float, 4>{0.0f, 0.0f, 0.0f, 0.5f}}) {
        float e[3];
        expected_palette_colour(m.palette, CoordinateLookups{}, i, v, vi, vv, e);
        double acc[3] = {0, 0, 0};
        const int n = 400000;
        for (int k = 0; k < n; ++k) {
            float rgb[3];
            palette_colour(m.palette, CoordinateLookups{}, float(i + std::sqrt(vi) * g(rng)),
                           float(v + std::sqrt(vv) * g(rng)), rgb);
            for (int c = 0; c < 3; ++c) acc[c] += rgb[c];
        }
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], acc[c] / n, 2e-3) << i << " " << v << " " << c;
    }
    float a[3], b[3];
    palette_colour(m.palette, CoordinateLookups{}, 0.2f, 0.4f, a);
    expected_palette_colour(m.palette, CoordinateLookups{}, 0.2f, 0.4f, 0.0f, 0.0f, b);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a[c], b[c]);
}

// The float closed form (normal CDF by Abramowitz & Stegun 7.1.26) against the same formula in
// double with std::erfc.
TEST(PaletteEval, ExpectedPaletteColourMatchesTheDoubleClosedForm) {
    const Model m = palette_model();
    const Palette& p = m.palette;
    ASSERT_TRUE(p.present());
    auto cdf = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
    auto pdf = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * kPiD); };
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0;
    const int n = 2000;
    std::vector<float> is(n), vs(n), r(n), g(n), b(n);
    const float vi = 0.07f, vv = 0.4f;
    for (int k = 0; k < n; ++k) {
        is[k] = float(-1.5 + 3 * u(rng)), vs[k] = float(-4 + 8 * u(rng));
        double acc[3] = {0, 0, 0}, below = 0;
        const double si = std::sqrt(double(vi)), sv = std::sqrt(double(vv));
        for (size_t c = 0; c <= p.threshold.size(); ++c) {
            const double upto = c < p.threshold.size() ? cdf((p.threshold[c] - is[k]) / si) : 1.0;
            const double share = std::max(upto - below, 0.0);
            below = std::max(below, upto);
            const double a = p.v_min[c], bb = p.v_max[c], za = (a - vs[k]) / sv, zb = (bb - vs[k]) / sv;
            const double e = a * cdf(za) + bb * (1 - cdf(zb)) + vs[k] * (cdf(zb) - cdf(za)) + sv * (pdf(za) - pdf(zb));
            for (int j = 0; j < 3; ++j) acc[j] += share * (p.colour[3 * c + j] + e * p.variation[3 * c + j]);
        }
        float rgb[3];
        expected_palette_colour(p, CoordinateLookups{}, is[k], vs[k], vi, vv, rgb);
        for (int j = 0; j < 3; ++j) worst = std::max(worst, std::fabs(rgb[j] - acc[j]));
    }
    std::printf("[prefilter] expected colour, float vs double closed form: max difference %.3g\n", worst);
    EXPECT_LE(worst, 5e-6);
}

}  // namespace
}  // namespace lrp
