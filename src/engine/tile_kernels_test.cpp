// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/tile_kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

#include <lrp/engine.h>

#include "src/core/constants.h"
#include "src/core/hash.h"
#include "src/eval/grid.h"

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

// window_grid: eval/grid.h's neighbourhood() per axis bit for bit (cell, fraction, weights and
// their derivatives per texture unit), on every path, for positions near and far from the origin,
// on either side of it, on cell centres and borders.
TEST(TileKernels, WindowGridIsTheNeighbourhood) {
    std::mt19937 rng(8);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (double side : {1.0, 5.263, 12.129, 37.5}) {
        std::vector<double> pos;
        for (double base : {0.0, -3.0e3, 7.1e5, -4.0e7})
            for (int i = 0; i < 40; ++i) pos.push_back(base + 60.0 * u(rng));
        for (int i = -3; i <= 3; ++i) pos.push_back(side * (i + 0.5)), pos.push_back(side * i);  // centres, borders
        const int n = int(pos.size());
        for_each_isa([&](Isa isa) {
            for (bool slopes : {false, true}) {
                std::vector<int32_t> k(n);
                std::vector<float> t(n), wn(n), wf(n), dn(n), df(n);
                window_grid(n, pos.data(), side, float(1.0 / side), k.data(), t.data(), wn.data(), wf.data(),
                            slopes ? dn.data() : nullptr, slopes ? df.data() : nullptr);
                for (int i = 0; i < n; ++i) {
                    const Neighbourhood nb = neighbourhood(pos[i], 0.0, side, side, slopes);
                    ASSERT_EQ(nb.gx.k, k[i]) << isa_name(isa) << " " << pos[i];
                    ASSERT_EQ(nb.gx.t, t[i]) << isa_name(isa) << " " << pos[i];
                    ASSERT_EQ(nb.wx[0], wn[i]) << isa_name(isa) << " " << pos[i];
                    ASSERT_EQ(nb.wx[1], wf[i]) << isa_name(isa) << " " << pos[i];
                    if (slopes) {
                        ASSERT_EQ(nb.dwx[0], dn[i]) << isa_name(isa) << " " << pos[i];
                        ASSERT_EQ(nb.dwx[1], df[i]) << isa_name(isa) << " " << pos[i];
                    }
                }
            }
        });
    }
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
    std::vector<float> re(terms * stride), im(re.size()), re2(re.size()), im2(re.size()), dre(re.size()),
        dim(re.size());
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
                const std::complex<double> d =
                    double(amp[j]) * std::complex<double>(dw[c], kTwoPiD * freq[j] * w[c]) * std::polar(1.0, th);
                worst = std::max(worst, std::abs(d - std::complex<double>(dre[j * stride + c], dim[j * stride + c])));
            }
        EXPECT_LT(worst, 2e-5);
    });
}

// row_factors: each row's factor is weight e^{2 pi i f (offset_a + (r - anchor_a) step)} within a
// few roundings (double reference), the slope variant keeps the values bit for bit, and every
// path gives the same bits. Segments as row_segments() makes them: anchors inside, before and
// after their rows, 4 rows back and 3 forward at most.
TEST(TileKernels, RowFactorsAreTheTurnedAnchors) {
    const int terms = 21, jstride = 32, rows = 19;
    const float step = 0.75f;
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> freq(jstride, 0.0f), w(rows), dw(rows);
    for (int j = 0; j < terms; ++j) freq[j] = 0.5f * u(rng);
    for (int r = 0; r < rows; ++r) w[r] = 0.5f + 0.5f * u(rng), dw[r] = u(rng);
    // Rows 0-1 step from an anchor 2 rows before the run; 2-9 from 6; 10-17 from 14; 18 from 22.
    std::vector<RowSegment> seg = {{0, 2, -2, 0}, {2, 10, 6, 0}, {10, 18, 14, 0}, {18, 19, 22, 0}};
    for (RowSegment& a : seg) a.offset = -7.3f + step * float(a.anchor) + 1e-3f * u(rng);
    const size_t n = size_t(rows) * jstride;
    std::vector<float> first_re, first_dre;
    for_each_isa([&](Isa isa) {
        std::vector<float> re(n), im(n), re2(n), im2(n), dre(n), dim(n);
        row_factors(terms, jstride, freq.data(), step, int(seg.size()), seg.data(), w.data(), nullptr, re.data(),
                    im.data(), nullptr, nullptr);
        row_factors(terms, jstride, freq.data(), step, int(seg.size()), seg.data(), w.data(), dw.data(), re2.data(),
                    im2.data(), dre.data(), dim.data());
        EXPECT_EQ(re, re2) << isa_name(isa);
        EXPECT_EQ(im, im2) << isa_name(isa);
        double worst = 0, worst_slope = 0;
        for (const RowSegment& a : seg)
            for (int r = a.begin; r < a.end; ++r)
                for (int j = 0; j < terms; ++j) {
                    const double o = double(a.offset) + double(r - a.anchor) * step;
                    const std::complex<double> z = std::polar(1.0, kTwoPiD * freq[j] * o);
                    const size_t at = size_t(r) * jstride + j;
                    worst = std::max(worst, std::abs(double(w[r]) * z - std::complex<double>(re[at], im[at])));
                    const std::complex<double> d = std::complex<double>(dw[r], kTwoPiD * freq[j] * w[r]) * z;
                    worst_slope = std::max(worst_slope, std::abs(d - std::complex<double>(dre[at], dim[at])));
                }
        std::printf("[kernels] %s: row factors max error %.3g, slopes %.3g\n", isa_name(isa), worst, worst_slope);
        // The arguments reach 4.5 cycles, whose float rounding alone is 1.5e-6 radians.
        EXPECT_LT(worst, 3e-6);
        EXPECT_LT(worst_slope, 2e-5);
        if (first_re.empty()) first_re = re, first_dre = dre;
        EXPECT_EQ(re, first_re) << isa_name(isa) << ": the paths differ";
        EXPECT_EQ(dre, first_dre) << isa_name(isa) << ": the paths differ";
    });
}

// cell_direct_gradient: the sum of cell_direct bit for bit, and its derivatives in double.
TEST(TileKernels, DirectGradientIsTheDerivative) {
    const int terms = 7, n = 48;
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<float> amp(terms), fx(terms), fy(terms), ph(terms), ox(n), oy(n);
    for (int j = 0; j < terms; ++j)
        amp[j] = 1 + u(rng), fx[j] = 0.5f * u(rng), fy[j] = 0.5f * u(rng), ph[j] = 0.5f + 0.5f * u(rng);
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
                const double s =
                    -kTwoPiD * amp[j] * std::sin(kTwoPiD * (double(fx[j]) * ox[p] + double(fy[j]) * oy[p] + ph[j]));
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
                             axi = fill(terms * cols), br = fill(8 * bstride), bi = fill(8 * bstride),
                             byr = fill(8 * bstride), byi = fill(8 * bstride);
    for_each_isa([&](Isa) {
        std::vector<float> v1(size_t(stride) * rows, 0.5f), v2 = v1, gx(v1.size(), 0.0f), gy(v1.size(), 0.0f);
        accumulate_terms(v1.data(), stride, rows, cols, terms, ar.data(), ai.data(), br.data(), bi.data(), bstride);
        const TermFactors f{ar.data(), ai.data(),  axr.data(), axi.data(), br.data(),
                            bi.data(), byr.data(), byi.data(), bstride};
        accumulate_terms_gradient(v2.data(), gx.data(), gy.data(), stride, rows, cols, terms, f);
        EXPECT_EQ(v1, v2);
        double worst = 0;
        for (int r = 0; r < rows; ++r)
            for (int c = 0; c < cols; ++c) {
                double ex = 0, ey = 0;
                for (int j = 0; j < terms; ++j) {
                    ex += double(axr[j * cols + c]) * br[r * bstride + j] -
                          double(axi[j * cols + c]) * bi[r * bstride + j];
                    ey += double(ar[j * cols + c]) * byr[r * bstride + j] -
                          double(ai[j * cols + c]) * byi[r * bstride + j];
                }
                worst = std::max({worst, std::fabs(ex - gx[r * stride + c]), std::fabs(ey - gy[r * stride + c])});
            }
        EXPECT_LT(worst, 1e-5);
    });
}

}  // namespace
}  // namespace lrp
