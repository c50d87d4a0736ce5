// SPDX-License-Identifier: BSD-3-Clause
#include "tests/support/synthetic.h"

#include <gtest/gtest.h>

#include <lrp/analysis.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "src/core/fft.h"
#include "src/core/hash.h"

namespace lrp::test {

std::vector<float> white_noise(int w, int h, uint32_t seed) {
    std::vector<float> v(size_t(w) * h);
    for (size_t i = 0; i < v.size(); ++i) {
        uint32_t a = hash_u32(uint32_t(i) * 2U + hash_u32(seed));
        uint32_t b = hash_u32(a ^ 0x68e31da4U);
        double u1 = (double(a >> 8) + 0.5) / 16777216.0, u2 = double(b >> 8) / 16777216.0;
        v[i] = float(std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2));
    }
    return v;
}

namespace {

double freq(int k, int n) { return double(k <= n / 2 ? k : k - n) / n; }

void normalise(Image& im, double mean, double sigma) {
    double m = 0, v = 0;
    for (float p : im.pixels) m += p;
    m /= double(im.pixels.size());
    for (float p : im.pixels) v += (p - m) * (p - m);
    v /= double(im.pixels.size());
    double s = sigma / std::sqrt(v);
    for (float& p : im.pixels) p = float(mean + (p - m) * s);
}

}  // namespace

Image filtered_noise(int n, uint32_t seed, double mean, double sigma, double (*shape)(double, double)) {
    std::vector<float> wn = white_noise(n, n, seed);
    std::vector<Complex> a(size_t(n) * n), b(a.size());
    for (size_t i = 0; i < a.size(); ++i) a[i] = Complex(wn[i], 0.f);
    Fft2d(n, false).transform(a.data(), b.data());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) b[size_t(y) * n + x] *= float(std::sqrt(shape(freq(x, n), freq(y, n))));
    Fft2d(n, true).transform(b.data(), a.data());
    Image im(n, n, 1);
    for (size_t i = 0; i < a.size(); ++i) im.pixels[i] = a[i].real();
    normalise(im, mean, sigma);
    return im;
}

double oriented_bandpass(double fx, double fy) {
    auto bump = [](double dx, double dy) { return std::exp(-(dx * dx + dy * dy) / (2 * 0.015 * 0.015)); };
    return bump(fx - 0.08, fy - 0.05) + bump(fx + 0.08, fy + 0.05);
}

double pink_isotropic(double fx, double fy) {
    const double f0 = 1.0 / 64;
    double f2 = fx * fx + fy * fy;
    return f2 == 0 ? 0 : 1.0 / (f2 + f0 * f0);
}

Image cosine_sum(int n, uint32_t seed) {
    const double f[3][2] = {{0.0625, 0.0}, {0.031, 0.117}, {-0.19, 0.083}};
    const double amp[3] = {0.10, 0.06, 0.04};
    double phase[3];
    for (int k = 0; k < 3; ++k) phase[k] = hash_unit(hash_u32(seed * 3U + uint32_t(k)));
    Image im(n, n, 1);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            double v = 0.4;
            for (int k = 0; k < 3; ++k) v += amp[k] * std::cos(2 * M_PI * (f[k][0] * x + f[k][1] * y + phase[k]));
            im.at(x, y) = float(v);
        }
    return im;
}

namespace {

double ring(double fx, double fy) {
    const double r = std::sqrt(fx * fx + fy * fy) - 0.03;
    return std::exp(-r * r / (2 * 0.01 * 0.01));
}
double low(double fx, double fy) {
    const double r2 = fx * fx + fy * fy;
    return r2 == 0 ? 0 : std::exp(-r2 / (2 * 0.01 * 0.01));
}

}  // namespace

Image palette_texture(int n, uint32_t seed) {
    const Image a = filtered_noise(n, seed, 0.0, 1.0, ring);
    const Image s = filtered_noise(n, seed + 1000, 0.0, 1.0, low);
    const float colours[4][3] = {
        {0.02f, 0.03f, 0.12f}, {0.05f, 0.25f, 0.60f}, {0.60f, 0.50f, 0.30f}, {0.50f, 0.06f, 0.04f}};
    std::vector<float> sorted = a.pixels;
    std::sort(sorted.begin(), sorted.end());
    const float q[3] = {sorted[sorted.size() * 3 / 10], sorted[sorted.size() * 55 / 100],
                        sorted[sorted.size() * 8 / 10]};
    Image out(n, n, 3);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float v = a.at(x, y);
            const int k = (v > q[0]) + (v > q[1]) + (v > q[2]);
            const float shade = 1.0f + 0.15f * s.at(x, y);
            for (int c = 0; c < 3; ++c) out.at(x, y, c) = colours[k][c] * shade;
        }
    return out;
}

Image spot_noise(const Image& input, int n, uint32_t seed) {
    const int w = input.width, h = input.height;
    if (n < w || n < h) throw std::invalid_argument("spot_noise: grid smaller than the input");
    double mean = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) mean += input.at(x, y, 0);
    mean /= double(w) * h;
    // ADSN: mean + (white noise) (*) (input - mean) / sqrt(w h), a periodic convolution on n^2.
    std::vector<Complex> spot(size_t(n) * n, Complex(0, 0)), s_hat(spot.size());
    const float norm = float(1.0 / std::sqrt(double(w) * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) spot[size_t(y) * n + x] = Complex(float(input.at(x, y, 0) - mean) * norm, 0.f);
    Fft2d fwd(n, false), inv(n, true);
    fwd.transform(spot.data(), s_hat.data());
    std::vector<float> wn = white_noise(n, n, seed);
    std::vector<Complex> a(spot.size()), b(spot.size());
    for (size_t i = 0; i < a.size(); ++i) a[i] = Complex(wn[i], 0.f);
    fwd.transform(a.data(), b.data());
    const float inv_count = 1.0f / (float(n) * float(n));
    for (size_t i = 0; i < b.size(); ++i) b[i] *= s_hat[i] * inv_count;
    inv.transform(b.data(), a.data());
    Image out(n, n, 1);
    for (size_t i = 0; i < a.size(); ++i) out.pixels[i] = float(mean) + a[i].real();
    return out;
}

Model analysed(const Image& image, double r, bool histogram) {
    AnalysisOptions opt;
    opt.structure = r;
    opt.histogram = histogram;
    Model m;
    std::string err;
    EXPECT_TRUE(analyze(image, opt, m, err)) << err;
    return m;
}

}  // namespace lrp::test
