// SPDX-License-Identifier: BSD-3-Clause
#include "tests/support/metrics.h"

#include <cmath>
#include <limits>

#include "src/core/fft.h"

namespace lrp::test {

double psnr_db(const float* a, const float* b, size_t n, double peak) {
    double mse = 0;
    for (size_t i = 0; i < n; ++i) mse += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    mse /= double(n);
    return mse > 0 ? 10.0 * std::log10(peak * peak / mse) : std::numeric_limits<double>::infinity();
}

double best_psnr_db(const std::vector<float>& input, const std::vector<float>& render, int w, int h, int search,
                    int* best_dx, int* best_dy) {
    float lo = input[0], hi = input[0];
    for (float v : input) lo = std::min(lo, v), hi = std::max(hi, v);
    double best = -std::numeric_limits<double>::infinity();
    std::vector<float> shifted(input.size());
    for (int dy = -search; dy <= search; ++dy)
        for (int dx = -search; dx <= search; ++dx) {
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    shifted[size_t(y) * w + x] = render[size_t((y + dy + h) % h) * w + size_t((x + dx + w) % w)];
            double p = psnr_db(input.data(), shifted.data(), input.size(), double(hi - lo));
            if (p > best) {
                best = p;
                if (best_dx) *best_dx = dx;
                if (best_dy) *best_dy = dy;
            }
        }
    return best;
}

double max_autocorrelation(const std::vector<float>& image, int w, int h, double min_lag) {
    int n = 1;
    while (n < 2 * std::max(w, h)) n *= 2;
    double mean = 0;
    for (float v : image) mean += v;
    mean /= double(image.size());
    std::vector<Complex> a(size_t(n) * n, Complex(0, 0)), f(a.size());
    double var = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double v = image[size_t(y) * w + x] - mean;
            a[size_t(y) * n + x] = Complex(float(v), 0);
            var += v * v;
        }
    var /= double(image.size());
    Fft2d(n, false).transform(a.data(), f.data());
    for (Complex& c : f) c = Complex(std::norm(c), 0);
    Fft2d(n, true).transform(f.data(), a.data());
    double best = -1;
    for (int dy = -h / 2; dy <= h / 2; ++dy)
        for (int dx = -w / 2; dx <= w / 2; ++dx) {
            if (std::hypot(dx, dy) < min_lag) continue;
            const double overlap = double(w - std::abs(dx)) * double(h - std::abs(dy));
            const double c =
                a[size_t((dy + n) % n) * n + size_t((dx + n) % n)].real() / (double(n) * n) / overlap / var;
            best = std::max(best, c);
        }
    return best;
}

double psd_orientation_deg(const std::vector<double>& psd, int n) {
    double sxx = 0, syy = 0, sxy = 0;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            if (!x && !y) continue;
            const double fx = double(x <= n / 2 ? x : x - n) / n, fy = double(y <= n / 2 ? y : y - n) / n;
            const double p = psd[size_t(y) * n + x];
            sxx += p * fx * fx, syy += p * fy * fy, sxy += p * fx * fy;
        }
    double deg = 0.5 * std::atan2(2 * sxy, sxx - syy) * 180.0 / M_PI;
    return deg < 0 ? deg + 180.0 : deg;
}

}  // namespace lrp::test
