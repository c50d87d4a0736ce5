// SPDX-License-Identifier: BSD-3-Clause
// Gaussianisation (eq. M22): the Gaussian values, and the table that takes them back.
#include "src/analysis/histogram_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <random>

#include "src/analysis/random_phase_fit.h"
#include "src/eval/value_table.h"
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

TEST(NormalQuantile, InvertsTheCdf) {
    for (double p : {1e-12, 1e-6, 0.001, 0.02425, 0.3, 0.5, 0.7, 0.97575, 0.999, 1 - 1e-9}) {
        const double x = normal_quantile(p);
        EXPECT_NEAR(0.5 * std::erfc(-x / std::sqrt(2.0)), p, 1e-14 + 1e-12 * p) << p;
    }
    EXPECT_EQ(normal_quantile(0.5), 0.0);
    EXPECT_TRUE(std::isinf(normal_quantile(0.0)) && normal_quantile(0.0) < 0);
    EXPECT_TRUE(std::isinf(normal_quantile(1.0)) && normal_quantile(1.0) > 0);
}

// A skewed example (log-normal, 8-bit-like codes): the Gaussian values have mean 0 and
// variance near 1, and the table gives every value back.
TEST(Gaussianise, GivesTheValuesBackThroughTheTable) {
    std::mt19937 rng(3);
    std::normal_distribution<double> g;
    std::vector<float> v(20000);
    for (float& x : v) x = float(std::round(255.0 * std::min(1.0, 0.05 * std::exp(g(rng)))) / 255.0);
    const Gaussianised out = gaussianise(v);
    double mean = 0, var = 0, err = 0, err2 = 0;
    for (float x : out.values) mean += x;
    mean /= double(v.size());
    for (float x : out.values) var += (x - mean) * (x - mean);
    var /= double(v.size());
    const ValueLookup l = value_lookup(out.table);
    float lo = v[0], hi = v[0];
    std::vector<float> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
    for (size_t i = 0; i < v.size(); ++i) {
        // Relative to the interval the value stands for: half the gaps to its neighbours.
        const size_t k = size_t(std::lower_bound(sorted.begin(), sorted.end(), v[i]) - sorted.begin());
        const double below = k ? v[i] - sorted[k - 1] : 0.0, above = k + 1 < sorted.size() ? sorted[k + 1] - v[i] : 0.0;
        const double half = 0.5 * std::max(below, above);
        const double e = table_value(l, out.values[i]) - v[i];
        err = std::max(err, std::fabs(e) / half), err2 += e * e;
        lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
    }
    const double rms = std::sqrt(err2 / double(v.size())) * 255.0;
    std::printf(
        "[gaussianise] mean %.4f variance %.4f, error back: RMS %.3f codes, largest %.3f of the value's half "
        "interval\n",
        mean, var, rms, err);
    EXPECT_NEAR(mean, 0.0, 0.01);
    EXPECT_NEAR(var, 1.0, 0.05);
    // Rounding to codes alone has an RMS error of 0.29 codes: the table adds less than that.
    EXPECT_LE(rms, 0.29);
    EXPECT_EQ(out.table.y.front(), lo);
    EXPECT_EQ(out.table.y.back(), hi);
}

// One or two distinct values (a mask): the table stays monotone and finite, validates, and
// maps each value's Gaussian value back to exactly that value.
TEST(Gaussianise, FewDistinctValuesKeepThem) {
    for (int distinct : {1, 2}) {
        std::vector<float> v(1000);
        for (size_t i = 0; i < v.size(); ++i) v[i] = distinct == 1 ? 0.25f : (i % 7 == 0 ? 0.9f : 0.1f);
        const Gaussianised out = gaussianise(v);
        ASSERT_GE(out.table.y.size(), 2u);
        ASSERT_TRUE(out.table.z_lo < out.table.z_hi);
        for (size_t k = 0; k < out.table.y.size(); ++k) {
            ASSERT_TRUE(std::isfinite(out.table.y[k]));
            if (k) {
                ASSERT_GE(out.table.y[k], out.table.y[k - 1]);
            }
        }
        const ValueLookup l = value_lookup(out.table);
        for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(table_value(l, out.values[i]), v[i]) << distinct << " " << i;
    }
}

// Eq. M24: an example that is itself a monotone map of a Gaussian field (a log-normal field)
// needs no correction: its Gaussianised version is that field, whose spectrum already gives the
// example's. The factors, weighted by the energy of their bins, are 1 within 5%; a linear table
// gives 1 within 1e-3.
TEST(SpectrumCorrection, ATranslatedGaussianFieldNeedsNone) {
    const int side = 512, n = 64;
    const Image field = test::filtered_noise(side, 9, 0.0, 1.0, test::oriented_bandpass);
    double m = 0, v = 0;
    for (float x : field.pixels) m += x;
    m /= double(field.pixels.size());
    for (float x : field.pixels) v += (x - m) * (x - m);
    const double sd = std::sqrt(v / double(field.pixels.size()));
    for (bool linear : {true, false}) {
        std::vector<float> y(field.pixels.size());
        for (size_t i = 0; i < y.size(); ++i) {
            const double g = (field.pixels[i] - m) / sd;
            y[i] = float(linear ? 0.3 + 0.1 * g : std::exp(0.7 * g));
        }
        const Gaussianised gz = gaussianise(y);
        auto psd = [&](const std::vector<float>& s) {
            double a = 0, b = 0;
            for (float x : s) a += x;
            a /= double(s.size());
            std::vector<float> z(s.size());
            for (size_t i = 0; i < s.size(); ++i) z[i] = float(s[i] - a), b += double(z[i]) * z[i];
            return example_psd(z, side, side, n, b / double(s.size()));
        };
        const std::vector<double> target = psd(y), gaussian = psd(gz.values);
        const std::vector<double> f = spectrum_correction(gz.table, target, gaussian, n);
        double num = 0, den = 0;
        for (size_t i = 1; i < f.size(); ++i) num += gaussian[i] * std::fabs(f[i] - 1.0), den += gaussian[i];
        std::printf("[spectrum correction] %s table: energy-weighted mean |factor - 1| = %.4f\n",
                    linear ? "linear" : "exponential", num / den);
        EXPECT_LE(num / den, linear ? 1e-3 : 0.05);
    }
}

// Few levels (6, equally often): the Gaussianised values have unit variance (their mean-rank
// quantiles alone have 0.84), each still maps back to its own value.
TEST(Gaussianise, FewLevelsHaveUnitVariance) {
    std::vector<float> v(6000);
    for (size_t i = 0; i < v.size(); ++i) v[i] = 0.2f * float((i * 7919) % 6);
    const Gaussianised out = gaussianise(v);
    double m = 0, q = 0;
    for (float g : out.values) m += g, q += double(g) * g;
    m /= double(v.size());
    const double var = q / double(v.size()) - m * m;
    std::printf("[gaussianise] 6 levels: variance %.4f\n", var);
    EXPECT_NEAR(var, 1.0, 0.01);
    const ValueLookup l = value_lookup(out.table);
    for (size_t i = 0; i < v.size(); ++i) ASSERT_EQ(table_value(l, out.values[i]), v[i]) << i;
}

// The mean and variance of a table under N(0, 1), by the trapezoid rule on [-9, 9].
void table_moments(const ValueTable& t, double& mean, double& var) {
    const ValueLookup l = value_lookup(t);
    double m = 0, q = 0;
    for (int i = 0; i <= 18000; ++i) {
        const double z = -9.0 + 0.001 * i, w = 0.001 * std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI);
        const double f = table_value(l, float(z));
        m += w * f, q += w * f * f;
    }
    mean = m, var = q - m * m;
}

// A weakened table: the table at strength 1, linear in z at 0 (the Gaussian of the table's
// moments), monotone, and of the table's mean and variance at every strength.
TEST(WeakenedTable, BlendsTowardsTheGaussianKeepingMeanAndVariance) {
    std::vector<float> v(20000);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& x : v) x = u(rng) < 0.2f ? 0.05f * u(rng) : 0.6f + 0.3f * u(rng);  // mortar and brick
    const ValueTable t = gaussianise(v).table;
    double m0, v0;
    table_moments(t, m0, v0);
    for (double a : {1.0, 0.7, 0.4, 0.0}) {
        const ValueTable w = weakened_table(t, a);
        ASSERT_EQ(w.y.size(), t.y.size());
        for (size_t k = 1; k < w.y.size(); ++k) ASSERT_GE(w.y[k], w.y[k - 1]) << a << " " << k;
        double m, var;
        table_moments(w, m, var);
        EXPECT_NEAR(m, m0, 0.01 * std::sqrt(v0)) << a;
        EXPECT_NEAR(var, v0, 0.01 * v0) << a;
        if (a == 1.0) {
            EXPECT_EQ(w.y, t.y);
        }
        if (a == 0.0) {
            // Linear: equal steps between knots.
            const double step = double(w.y[1]) - double(w.y[0]);
            for (size_t k = 2; k < w.y.size(); ++k) ASSERT_NEAR(double(w.y[k]) - double(w.y[k - 1]), step, 1e-4);
        }
    }
}

// The cost of a table to the spectrum (eq. M24): none for a linear table of a Gaussian field's
// own spectrum (h is linear: every autocovariance is reached), more for a bimodal table of a
// peaked spectrum than for the same table weakened.
TEST(TableSpectrumCost, BimodalTablesCostAPeakedSpectrum) {
    const int side = 256, n = 32;
    // A peaked spectrum: a sum of a few plane waves plus a little noise.
    std::vector<float> y(size_t(side) * side);
    std::mt19937 rng(5);
    std::normal_distribution<float> g(0.0f, 0.2f);
    for (int j = 0; j < side; ++j)
        for (int i = 0; i < side; ++i)
            y[size_t(j) * side + i] = float(std::cos(2 * M_PI * i / 16.0) + std::cos(2 * M_PI * j / 16.0)) + g(rng);
    double m = 0, q = 0;
    for (float x : y) m += x;
    m /= double(y.size());
    for (float& x : y) x = float(x - m), q += double(x) * x;
    const std::vector<double> target = example_psd(y, side, side, n, q / double(y.size()));
    ValueTable linear, step;  // the identity, a soft sign
    linear.z_lo = step.z_lo = -4, linear.z_hi = step.z_hi = 4;
    for (int k = 0; k < 65; ++k) {
        const double z = -4.0 + 0.125 * k;
        linear.y.push_back(float(z)), step.y.push_back(float(std::tanh(4.0 * z)));
    }
    const double c_linear = table_spectrum_cost(linear, target, n);
    const double c_step = table_spectrum_cost(step, target, n);
    const double c_half = table_spectrum_cost(weakened_table(step, 0.5), target, n);
    std::printf("[table cost] linear %.3f dB, soft sign %.3f dB, at half strength %.3f dB\n", c_linear, c_step, c_half);
    EXPECT_LE(c_linear, 0.05);
    EXPECT_GE(c_step, c_linear + 0.5);
    EXPECT_LT(c_half, c_step);
}

}  // namespace
}  // namespace lrp
