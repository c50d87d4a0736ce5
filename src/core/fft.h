// SPDX-License-Identifier: BSD-3-Clause
// 2D complex FFTs on kissfft (BSD-3-Clause; FFTW is GPL and the OIIO plugin loads into
// proprietary hosts). A plan is not thread-safe: use one per thread.
#pragma once

#include <complex>
#include <memory>
#include <vector>

namespace lrp {

using Complex = std::complex<float>;

class Fft2d {
  public:
    // n x n transform; `inverse` gives the unnormalised inverse (sum of e^{+i...}).
    Fft2d(int n, bool inverse) : Fft2d(n, n, inverse) {}
    // width x height transform (rows of `width` values, `height` rows).
    Fft2d(int width, int height, bool inverse);
    ~Fft2d();
    Fft2d(const Fft2d&) = delete;
    Fft2d& operator=(const Fft2d&) = delete;

    int width() const { return w_; }
    int height() const { return h_; }
    // Row-major width*height arrays; `in` and `out` may not alias.
    void transform(const Complex* in, Complex* out) const;

  private:
    int w_, h_;
    void* cfg_;
};

}  // namespace lrp
