// SPDX-License-Identifier: BSD-3-Clause
// Square 2D complex FFTs on kissfft (BSD-3-Clause; FFTW is GPL and the OIIO plugin loads into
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
    Fft2d(int n, bool inverse);
    ~Fft2d();
    Fft2d(const Fft2d&) = delete;
    Fft2d& operator=(const Fft2d&) = delete;

    int size() const { return n_; }
    // Row-major n*n arrays; `in` and `out` may not alias.
    void transform(const Complex* in, Complex* out) const;

  private:
    int n_;
    void* cfg_;
};

}  // namespace lrp
