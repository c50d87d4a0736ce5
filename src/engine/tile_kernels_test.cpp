// SPDX-License-Identifier: BSD-3-Clause
#include "engine/tile_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <lrp/engine.h>

#include "core/constants.h"
#include "core/hash.h"

namespace lrp {
namespace {

// Runs `body` once per instruction-set path this CPU has, then restores the best.
template <class Body>
void for_each_isa(Body body) {
    for (Isa isa : {Isa::Sse2, Isa::Avx2, Isa::Avx512}) {
        std::string err;
        if (!set_kernel_isa(isa, err)) continue;
        body(isa);
    }
    std::string err;
    set_kernel_isa(best_isa(), err);
}

// cosine_draws: core/hash.h's cosine_draw() bit for bit, for any key and count, on every path.
TEST(TileKernels, DrawsEqualTheScalarDraw) {
    std::mt19937 rng(5);
    for_each_isa([&](Isa isa) {
        for (uint32_t count : {1U, 7U, 9U, 50U, 64U}) {
            const uint32_t key = uint32_t(rng());
            std::vector<uint32_t> table(count);
            std::vector<float> jx(count), jy(count), ph(count);
            cosine_draws(key, count, table.data(), jx.data(), jy.data(), ph.data());
            for (uint32_t j = 0; j < count; ++j) {
                const CosineDraw d = cosine_draw(key, j);
                ASSERT_EQ(d.table, table[j]) << isa_name(isa);
                ASSERT_EQ(d.jitter_x, jx[j]) << isa_name(isa);
                ASSERT_EQ(d.jitter_y, jy[j]) << isa_name(isa);
                ASSERT_EQ(d.phase, ph[j]) << isa_name(isa);
            }
        }
    });
}

TEST(TileKernels, PhasorsMatchLibm) {
    std::vector<float> p(20001), c(p.size()), s(p.size());
    for (size_t i = 0; i < p.size(); ++i) p[i] = -50.0f + 0.005f * float(i) + 1e-4f * float(i % 7);
    for_each_isa([&](Isa isa) {
        phasors(p.data(), c.data(), s.data(), int(p.size()));
        double worst = 0;
        for (size_t i = 0; i < p.size(); ++i) {
            const double r = double(p[i]) - std::nearbyint(double(p[i]));
            worst = std::max(worst, std::fabs(c[i] - std::cos(kTwoPiD * r)));
            worst = std::max(worst, std::fabs(s[i] - std::sin(kTwoPiD * r)));
        }
        std::printf("[kernels] %s: phasor max error %.3g\n", isa_name(isa), worst);
        EXPECT_LT(worst, 1e-6);
    });
}

// cell_factors_slope: the factors of cell_factors bit for bit, and their derivatives
// amp (w' + 2 pi i f w) e^{i theta} (eq. M21) against the same in double.
TEST(TileKernels, FactorSlopesAreTheDerivative) {
    const int terms = 5, stride = 32;
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> amp(terms), freq(terms), phase(terms), w(stride), dw(stride), off(stride);
    for (int j = 0; j < terms; ++j) amp[j] = 1 + u(rng), freq[j] = 0.5f * u(rng), phase[j] = 0.5f + 0.5f * u(rng);
    for (int c = 0; c < stride; ++c) w[c] = 0.5f + 0.5f * u(rng), dw[c] = u(rng), off[c] = 20 * u(rng);
    std::vector<float> re(terms * stride), im(re.size()), re2(re.size()), im2(re.size()), dre(re.size()), dim(re.size());
    for_each_isa([&](Isa) {
        cell_factors(terms, stride, amp.data(), freq.data(), phase.data(), w.data(), off.data(), re.data(), im.data());
        cell_factors_slope(terms, stride, amp.data(), freq.data(), phase.data(), w.data(), dw.data(), off.data(),
                           re2.data(), im2.data(), dre.data(), dim.data());
        EXPECT_EQ(re, re2);
        EXPECT_EQ(im, im2);
        double worst = 0;
        for (int j = 0; j < terms; ++j)
            for (int c = 0; c < stride; ++c) {
                const double th = kTwoPiD * (double(freq[j]) * off[c] + phase[j]);
                const std::complex<double> d = double(amp[j]) *
                                               std::complex<double>(dw[c], kTwoPiD * freq[j] * w[c]) *
                                               std::polar(1.0, th);
                worst = std::max(worst, std::abs(d - std::complex<double>(dre[j * stride + c], dim[j * stride + c])));
            }
        EXPECT_LT(worst, 2e-5);
    });
}

// cell_direct_gradient: the sum of cell_direct bit for bit, and its derivatives in double.
TEST(TileKernels, DirectGradientIsTheDerivative) {
    const int terms = 7, n = 48;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> amp(terms), fx(terms), fy(terms), ph(terms), ox(n), oy(n);
    for (int j = 0; j < terms; ++j) amp[j] = 1 + u(rng), fx[j] = 0.5f * u(rng), fy[j] = 0.5f * u(rng), ph[j] = 0.5f + 0.5f * u(rng);
    for (int p = 0; p < n; ++p) ox[p] = 6 * u(rng), oy[p] = 6 * u(rng);
    std::vector<float> a(n), b(n), gx(n), gy(n);
    for_each_isa([&](Isa) {
        cell_direct(terms, n, amp.data(), fx.data(), fy.data(), ph.data(), ox.data(), oy.data(), a.data());
        cell_direct_gradient(terms, n, amp.data(), fx.data(), fy.data(), ph.data(), ox.data(), oy.data(), b.data(),
                             gx.data(), gy.data());
        EXPECT_EQ(a, b);
        double worst = 0;
        for (int p = 0; p < n; ++p) {
            double ex = 0, ey = 0;
            for (int j = 0; j < terms; ++j) {
                const double s = -kTwoPiD * amp[j] * std::sin(kTwoPiD * (double(fx[j]) * ox[p] + double(fy[j]) * oy[p] + ph[j]));
                ex += fx[j] * s, ey += fy[j] * s;
            }
            worst = std::max({worst, std::fabs(ex - gx[p]), std::fabs(ey - gy[p])});
        }
        EXPECT_LT(worst, 2e-5);
    });
}

// accumulate_terms_gradient: the value plane of accumulate_terms bit for bit, and the gradient
// planes as the sums they stand for.
TEST(TileKernels, AccumulateGradientKeepsTheValue) {
    const int terms = 6, rows = 7, cols = 32, stride = cols + 16, bstride = 16;
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    auto fill = [&](int n) {
        std::vector<float> v(n);
        for (float& x : v) x = u(rng);
        return v;
    };
    const std::vector<float> ar = fill(terms * cols), ai = fill(terms * cols), axr = fill(terms * cols),
                             axi = fill(terms * cols), br = fill(terms * bstride), bi = fill(terms * bstride),
                             byr = fill(terms * bstride), byi = fill(terms * bstride);
    for_each_isa([&](Isa) {
        std::vector<float> v1(size_t(stride) * rows, 0.5f), v2 = v1, gx(v1.size(), 0.0f), gy(v1.size(), 0.0f);
        accumulate_terms(v1.data(), stride, rows, cols, terms, ar.data(), ai.data(), br.data(), bi.data(), bstride);
        const TermFactors f{ar.data(), ai.data(), axr.data(), axi.data(), br.data(), bi.data(), byr.data(), byi.data(), bstride};
        accumulate_terms_gradient(v2.data(), gx.data(), gy.data(), stride, rows, cols, terms, f);
        EXPECT_EQ(v1, v2);
        double worst = 0;
        for (int r = 0; r < rows; ++r)
            for (int c = 0; c < cols; ++c) {
                double ex = 0, ey = 0;
                for (int j = 0; j < terms; ++j) {
                    ex += double(axr[j * cols + c]) * br[j * bstride + r] - double(axi[j * cols + c]) * bi[j * bstride + r];
                    ey += double(ar[j * cols + c]) * byr[j * bstride + r] - double(ai[j * cols + c]) * byi[j * bstride + r];
                }
                worst = std::max({worst, std::fabs(ex - gx[r * stride + c]), std::fabs(ey - gy[r * stride + c])});
            }
        EXPECT_LT(worst, 1e-5);
    });
}

}  // namespace
}  // namespace lrp
