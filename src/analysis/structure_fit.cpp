// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/structure_fit.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "src/core/constants.h"
#include "src/core/fft.h"
#include "src/eval/structure_value.h"

namespace lrp {

StructureSplit split_structure(const std::vector<float>& y0, int w, int h, double r) {
    const size_t n = size_t(w) * h;
    std::vector<Complex> spec(n);
    for (size_t i = 0; i < n; ++i) spec[i] = Complex(y0[i], 0.0f);
    Fft2d(w, h, false).transform(spec.data(), spec.data());

    std::vector<double> e(n);
    double total = 0;
    for (size_t i = 0; i < n; ++i) total += e[i] = i ? std::norm(spec[i]) : 0.0;
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return e[a] > e[b]; });

    std::vector<char> in_r(n, 0);
    double kept = 0;
    size_t count = 0;
    const double target = std::clamp(r, 0.0, 1.0) * total;
    for (uint32_t i : order) {
        if (r < 1.0 && kept >= target) break;
        if (in_r[i] || e[i] <= 0) continue;
        // Its conjugate bin -k: the structure image stays real.
        const int kx = int(i % w), ky = int(i / w);
        const size_t j = size_t((h - ky) % h) * w + size_t((w - kx) % w);
        in_r[i] = 1, kept += e[i], ++count;
        if (j != i) in_r[j] = 1, kept += e[j], ++count;
    }
    for (size_t i = 0; i < n; ++i)
        if (!in_r[i]) spec[i] = Complex(0, 0);
    std::vector<char>().swap(in_r);
    std::vector<uint32_t>().swap(order);
    std::vector<double>().swap(e);
    Fft2d(w, h, true).transform(spec.data(), spec.data());

    StructureSplit out;
    out.structure.resize(n);
    const float inv = 1.0f / float(n);
    double energy = 0;
    for (size_t i = 0; i < n; ++i) {
        out.structure[i] = spec[i].real() * inv;
        energy += double(out.structure[i]) * out.structure[i];
    }
    out.energy = energy / double(n);
    out.region_fraction = double(count) / double(n);
    return out;
}

namespace {

// Signed frequency index of DFT bin k of n.
inline int signed_bin(int k, int n) { return k <= n / 2 ? k : k - n; }

// `image` (w x h, periodic) on a coarser grid of nx x ny samples at (0.5 + i w / nx,
// 0.5 + j h / ny): the Fourier coefficients below the grid's Nyquist frequency (the Nyquist bins,
// which stand for both signs, dropped), then an inverse FFT.
std::vector<float> resample_periodic(const std::vector<float>& image, int w, int h, int nx, int ny) {
    std::vector<Complex> spec(image.begin(), image.end());
    Fft2d(w, h, false).transform(spec.data(), spec.data());
    std::vector<Complex> coarse(size_t(nx) * ny, Complex(0, 0)), out(coarse.size());
    // Both grids start at 0.5: f(0.5 + i w / nx) = sum_k c_k e^{2 pi i k i / nx}, the inverse DFT
    // of the cropped coefficients.
    for (int ky = 0; ky < h; ++ky) {
        const int sy = signed_bin(ky, h);
        if (2 * std::abs(sy) >= ny || 2 * std::abs(sy) == h) continue;
        for (int kx = 0; kx < w; ++kx) {
            const int sx = signed_bin(kx, w);
            if (2 * std::abs(sx) >= nx || 2 * std::abs(sx) == w) continue;
            coarse[size_t((sy + ny) % ny) * nx + size_t((sx + nx) % nx)] = spec[size_t(ky) * w + kx];
        }
    }
    Fft2d(nx, ny, true).transform(coarse.data(), out.data());
    std::vector<float> v(out.size());
    const float inv = 1.0f / float(double(w) * h);
    for (size_t i = 0; i < v.size(); ++i) v[i] = out[i].real() * inv;
    return v;
}

// At most 256 levels for `values`: the distinct values where there are so few, else the Lloyd-Max
// quantiser's (1D k-means on the sorted values: each level the mean of its interval, each border
// half way between levels), from the levels at evenly spaced quantiles, until no border moves.
std::vector<float> quantiser_levels(const std::vector<float>& values) {
    constexpr size_t kLevels = 256;
    std::vector<float> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    std::vector<float> distinct = sorted;
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    if (distinct.size() <= kLevels) return distinct;
    const size_t n = sorted.size();
    std::vector<double> prefix(n + 1, 0.0);
    for (size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + sorted[i];
    // border[k]: the first value of interval k.
    std::vector<size_t> border(kLevels + 1);
    for (size_t k = 0; k <= kLevels; ++k) border[k] = k * n / kLevels;
    std::vector<double> level(kLevels);
    for (int iteration = 0; iteration < 100; ++iteration) {
        for (size_t k = 0; k < kLevels; ++k)
            level[k] = border[k + 1] > border[k]
                           ? (prefix[border[k + 1]] - prefix[border[k]]) / double(border[k + 1] - border[k])
                           : (k ? level[k - 1] : sorted.front());
        bool moved = false;
        for (size_t k = 1; k < kLevels; ++k) {
            const double cut = 0.5 * (level[k - 1] + level[k]);
            const size_t b = size_t(std::upper_bound(sorted.begin(), sorted.end(), float(cut)) - sorted.begin());
            const size_t clamped = std::clamp(b, border[k - 1], n);
            moved = moved || clamped != border[k];
            border[k] = clamped;
        }
        if (!moved) break;
    }
    std::vector<float> out;
    for (size_t k = 0; k < kLevels; ++k)
        if (border[k + 1] > border[k]) {
            const float v = float(level[k]);
            if (out.empty() || v > out.back()) out.push_back(v);
        }
    return out;
}

// The level nearest v (levels increasing).
float nearest_level(const std::vector<float>& levels, float v) {
    const auto it = std::lower_bound(levels.begin(), levels.end(), v);
    if (it == levels.begin()) return levels.front();
    if (it == levels.end()) return levels.back();
    return v - *(it - 1) <= *it - v ? *(it - 1) : *it;
}

double mean_square(const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += double(x) * x;
    return v.empty() ? 0.0 : s / double(v.size());
}

}  // namespace

void make_structure_raster(const std::vector<float>& image, int w, int h, uint32_t samples_x, uint32_t samples_y,
                           Structure& out) {
    out.samples_x = samples_x, out.samples_y = samples_y;
    out.samples = samples_x == uint32_t(w) && samples_y == uint32_t(h)
                      ? image
                      : resample_periodic(image, w, h, int(samples_x), int(samples_y));
    // The levels the file stores (docs/model-format.md): the distinct values themselves where there
    // are at most 256, else a Lloyd-Max quantiser's.
    out.levels = quantiser_levels(out.samples);
    for (float& v : out.samples) v = nearest_level(out.levels, v);
    // The energy is what the structure shows at the texel centres (a coarser raster's
    // interpolation holds less than its samples).
    const std::vector<float> shown = structure_reconstruction(out, w, h);
    out.energy = float(mean_square(shown));
    double err = 0;
    for (size_t i = 0; i < shown.size(); ++i) err += double(shown[i] - image[i]) * (shown[i] - image[i]);
    const double rms = std::sqrt(mean_square(image));
    out.relative_error = rms > 0 ? float(std::sqrt(err / double(shown.size())) / rms) : 0.0f;
}

std::vector<float> structure_reconstruction(const Structure& st, int w, int h) {
    std::vector<float> out(size_t(w) * h);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            out[size_t(j) * w + i] = structure_value(st, uint32_t(w), uint32_t(h), i + 0.5, j + 0.5);
    return out;
}

}  // namespace lrp
