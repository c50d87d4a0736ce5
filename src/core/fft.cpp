// SPDX-License-Identifier: BSD-3-Clause
#include "core/fft.h"

#include <kiss_fftnd.h>

#include <new>

namespace lrp {

static_assert(sizeof(kiss_fft_cpx) == sizeof(Complex), "kissfft complex layout");

Fft2d::Fft2d(int width, int height, bool inverse) : w_(width), h_(height) {
    int dims[2] = {height, width};  // kissfft: slowest-varying dimension first
    cfg_ = kiss_fftnd_alloc(dims, 2, inverse ? 1 : 0, nullptr, nullptr);
    if (!cfg_) throw std::bad_alloc();
}

Fft2d::~Fft2d() { kiss_fft_free(cfg_); }

void Fft2d::transform(const Complex* in, Complex* out) const {
    kiss_fftnd(static_cast<kiss_fftnd_cfg>(cfg_), reinterpret_cast<const kiss_fft_cpx*>(in),
               reinterpret_cast<kiss_fft_cpx*>(out));
}

}  // namespace lrp
