// SPDX-License-Identifier: BSD-3-Clause
// 2D complex FFTs on kissfft (BSD-3-Clause; FFTW is GPL and the OIIO plugin loads into
// proprietary hosts). A plan may be used by several threads at once; it holds no array-sized
// scratch (a transform needs a row's and a column's).
#pragma once

#include <complex>
#include <memory>
#include <vector>

namespace lrp {

using Complex = std::complex<float>;

// The smallest n >= m whose prime factors are 2, 3 and 5: a size kissfft transforms fast (the
// padded sizes of the analysis' correlations).
inline int fft_size(int m) {
    for (int n = m > 1 ? m : 1;; ++n) {
        int r = n;
        for (int p : {2, 3, 5})
            while (r % p == 0) r /= p;
        if (r == 1) return n;
    }
}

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
    // Row-major width*height arrays; `in` and `out` may be the same array (in place).
    void transform(const Complex* in, Complex* out) const;

  private:
    int w_, h_;
    void* rows_ = nullptr;     // kiss_fft_cfg of width points
    void* columns_ = nullptr;  // and of height points
};

}  // namespace lrp
