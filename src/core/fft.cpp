// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/fft.h"

#include <kiss_fft.h>

#include <algorithm>
#include <new>
#include <vector>

namespace lrp {

static_assert(sizeof(kiss_fft_cpx) == sizeof(Complex), "kissfft complex layout");

namespace {

// Columns are gathered this many at a time, so that the reads are runs of rows rather than one
// value per cache line.
constexpr int kColumnBlock = 16;

kiss_fft_cfg plan_1d(int n, bool inverse) {
    kiss_fft_cfg cfg = kiss_fft_alloc(n, inverse ? 1 : 0, nullptr, nullptr);
    if (!cfg) throw std::bad_alloc();
    return cfg;
}

}  // namespace

Fft2d::Fft2d(int width, int height, bool inverse) : w_(width), h_(height) {
    rows_ = plan_1d(width, inverse);
    try {
        columns_ = plan_1d(height, inverse);
    } catch (...) {
        kiss_fft_free(rows_);
        throw;
    }
}

Fft2d::~Fft2d() {
    kiss_fft_free(rows_);
    kiss_fft_free(columns_);
}

// The order of kiss_fftnd (every column's transform, then every row's) with the same 1D
// transforms, so the same bits; but a column's and a row's worth of scratch instead of kiss_fftnd's
// copy of the whole array (at 4096^2 padded to 6144^2, 300 MB a plan).
void Fft2d::transform(const Complex* in, Complex* out) const {
    const auto* src = reinterpret_cast<const kiss_fft_cpx*>(in);
    auto* dst = reinterpret_cast<kiss_fft_cpx*>(out);
    const size_t w = size_t(w_), h = size_t(h_);
    std::vector<kiss_fft_cpx> block(size_t(kColumnBlock) * h), line(std::max(w, h));
    for (size_t x0 = 0; x0 < w; x0 += kColumnBlock) {
        const size_t count = std::min(w - x0, size_t(kColumnBlock));
        for (size_t y = 0; y < h; ++y)
            for (size_t b = 0; b < count; ++b) block[b * h + y] = src[y * w + x0 + b];
        for (size_t b = 0; b < count; ++b) {
            kiss_fft(static_cast<kiss_fft_cfg>(columns_), &block[b * h], line.data());
            std::copy(line.begin(), line.begin() + ptrdiff_t(h), block.begin() + ptrdiff_t(b * h));
        }
        for (size_t y = 0; y < h; ++y)
            for (size_t b = 0; b < count; ++b) dst[y * w + x0 + b] = block[b * h + y];
    }
    for (size_t y = 0; y < h; ++y) {
        kiss_fft(static_cast<kiss_fft_cfg>(rows_), dst + y * w, line.data());
        std::copy(line.begin(), line.begin() + ptrdiff_t(w), dst + y * w);
    }
}

}  // namespace lrp
