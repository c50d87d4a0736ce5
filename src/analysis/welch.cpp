// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/welch.h"

#include <cmath>

#include "src/core/constants.h"
#include "src/core/fft.h"

namespace lrp {

namespace {

std::vector<int> block_origins(int extent, int block, int stride, bool cover_edges) {
    std::vector<int> o;
    for (int p = 0; p + block <= extent; p += stride) o.push_back(p);
    if (cover_edges && (o.empty() || o.back() + block < extent)) o.push_back(extent - block);
    return o;
}

}  // namespace

std::vector<double> welch_psd(const float* image, int width, int height, const WelchOptions& opt) {
    const int n = opt.block;
    std::vector<double> psd(size_t(n) * n, 0.0);
    if (n < 4 || width < n || height < n || opt.stride < 1) return psd;

    // Periodic Hann window per axis; the 2D window is their outer product.
    std::vector<double> hann(n);
    for (int i = 0; i < n; ++i) hann[i] = 0.5 - 0.5 * std::cos(2.0 * kPiD * i / n);
    double hann_power = 0;
    for (int i = 0; i < n; ++i) hann_power += hann[i] * hann[i];
    const double window_power = hann_power * hann_power;  // sum over the 2D window of w^2

    double image_mean = 0;
    if (!opt.block_mean) {
        for (size_t i = 0; i < size_t(width) * height; ++i) image_mean += image[i];
        image_mean /= double(width) * height;
    }

    Fft2d fft(n, false);
    std::vector<Complex> in(size_t(n) * n), out(size_t(n) * n);
    const std::vector<int> xs = block_origins(width, n, opt.stride, opt.cover_edges);
    const std::vector<int> ys = block_origins(height, n, opt.stride, opt.cover_edges);
    for (int y0 : ys)
        for (int x0 : xs) {
            double mean = image_mean;
            if (opt.block_mean) {
                mean = 0;
                for (int y = 0; y < n; ++y)
                    for (int x = 0; x < n; ++x) mean += image[size_t(y0 + y) * width + x0 + x];
                mean /= double(n) * n;
            }
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    double v = image[size_t(y0 + y) * width + x0 + x] - mean;
                    in[size_t(y) * n + x] = Complex(float(v * hann[x] * hann[y]), 0.0f);
                }
            fft.transform(in.data(), out.data());
            for (size_t i = 0; i < psd.size(); ++i) psd[i] += std::norm(out[i]);
        }
    // Parseval: sum_k |X_k|^2 = N^2 sum_n |w x|^2, and E[sum_n |w x|^2] = variance * window_power.
    const double scale = 1.0 / (double(xs.size() * ys.size()) * double(n) * n * window_power);
    for (double& p : psd) p *= scale;
    return psd;
}

}  // namespace lrp
