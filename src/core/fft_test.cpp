// SPDX-License-Identifier: BSD-3-Clause
// Fft2d against kiss_fftnd, the transform it replaced: the same bits, so models analysed before
// and after are the same bytes.
#include "src/core/fft.h"

#include <gtest/gtest.h>
#include <kiss_fftnd.h>

#include <cmath>
#include <cstring>
#include <random>

namespace lrp {
namespace {

std::vector<Complex> random_array(int w, int h, uint32_t seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> g;
    std::vector<Complex> v(size_t(w) * h);
    for (Complex& c : v) c = Complex(g(rng), g(rng));
    return v;
}

std::vector<Complex> reference(const std::vector<Complex>& in, int w, int h, bool inverse) {
    const int dims[2] = {h, w};
    kiss_fftnd_cfg cfg = kiss_fftnd_alloc(dims, 2, inverse ? 1 : 0, nullptr, nullptr);
    std::vector<Complex> out(in.size());
    kiss_fftnd(cfg, reinterpret_cast<const kiss_fft_cpx*>(in.data()), reinterpret_cast<kiss_fft_cpx*>(out.data()));
    kiss_fft_free(cfg);
    return out;
}

TEST(Fft2d, SameBitsAsKissFftnd) {
    // Sizes of 2, 3 and 5, widths over and under the column block, odd and square.
    const int sizes[][2] = {{1, 1}, {7, 5}, {16, 16}, {17, 9}, {45, 64}, {96, 100}, {250, 36}};
    for (const auto& s : sizes)
        for (bool inverse : {false, true}) {
            const std::vector<Complex> in = random_array(s[0], s[1], uint32_t(s[0] * 131 + s[1]));
            const std::vector<Complex> want = reference(in, s[0], s[1], inverse);
            std::vector<Complex> got(in.size());
            Fft2d(s[0], s[1], inverse).transform(in.data(), got.data());
            EXPECT_EQ(0, std::memcmp(want.data(), got.data(), want.size() * sizeof(Complex)))
                << s[0] << "x" << s[1] << (inverse ? " inverse" : " forward");
        }
}

TEST(Fft2d, InPlaceIsOutOfPlace) {
    const std::vector<Complex> in = random_array(60, 27, 3);
    std::vector<Complex> out(in.size()), same = in;
    const Fft2d fft(60, 27, false);
    fft.transform(in.data(), out.data());
    fft.transform(same.data(), same.data());
    EXPECT_EQ(0, std::memcmp(out.data(), same.data(), out.size() * sizeof(Complex)));
}

TEST(Fft2d, InverseUndoesForwardTimesTheSize) {
    const int w = 30, h = 48;
    const std::vector<Complex> in = random_array(w, h, 9);
    std::vector<Complex> spec(in.size()), back(in.size());
    Fft2d(w, h, false).transform(in.data(), spec.data());
    Fft2d(w, h, true).transform(spec.data(), back.data());
    // The DC bin is the sum, and the round trip is the input times w h.
    Complex sum(0, 0);
    for (const Complex& c : in) sum += c;
    EXPECT_NEAR(std::abs(spec[0] - sum), 0.0, 1e-3);
    for (size_t i = 0; i < in.size(); ++i) EXPECT_NEAR(std::abs(back[i] / float(w * h) - in[i]), 0.0, 1e-5) << i;
}

}  // namespace
}  // namespace lrp
