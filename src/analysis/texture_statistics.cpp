// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/texture_statistics.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "src/core/constants.h"
#include "src/core/fft.h"

namespace lrp {

namespace {

constexpr int kOrientations = 4;
constexpr double kRadialSpread = 1.6;  // ratio of the log-Gabor's radial standard deviation
constexpr double kAngularSpread = kPiD / kOrientations / 1.2;

// Index i of a signal of n samples extended by mirroring about its end samples (..2 1 | 0 1 2..).
int mirror(int i, int n) {
    if (n == 1) return 0;
    const int period = 2 * (n - 1);
    i %= period;
    if (i < 0) i += period;
    return i < n ? i : period - i;
}

// DFT bin k of n as a frequency in cycles per sample.
double frequency(int k, int n) { return double(k <= n / 2 ? k : k - n) / n; }

// One band's complex response over the image, less half a wavelength of border on each side.
struct Band {
    double wavelength = 0;
    int w = 0, h = 0, border = 0;  // the response covers [border, border + w) x [border, border + h)
    std::vector<double> real, magnitude;
};

// Normalised autocorrelation of `m` (w x h) at lags |dx|, |dy| <= lag, each lag's products
// divided by its overlap count (unbiased), by FFT with room for the lags (no wrap).
std::vector<double> autocorrelation(const std::vector<double>& m, int w, int h, int lag) {
    const size_t n = m.size();
    double mean = 0;
    for (double v : m) mean += v;
    mean /= double(n);
    double var = 0;
    for (double v : m) var += (v - mean) * (v - mean);
    var /= double(n);
    const int side = 2 * lag + 1;
    std::vector<double> out(size_t(side) * side, 0.0);
    if (!(var > 0)) return out;
    const int fw = fft_size(w + lag), fh = fft_size(h + lag);
    std::vector<Complex> back(size_t(fw) * fh, Complex(0, 0));  // transformed in place
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) back[size_t(y) * fw + x] = Complex(float(m[size_t(y) * w + x] - mean), 0.0f);
    Fft2d(fw, fh, false).transform(back.data(), back.data());
    for (Complex& c : back) c = Complex(std::norm(c), 0.0f);
    Fft2d(fw, fh, true).transform(back.data(), back.data());
    for (int dy = -lag; dy <= lag; ++dy)
        for (int dx = -lag; dx <= lag; ++dx) {
            const double sum = back[size_t((dy + fh) % fh) * fw + size_t((dx + fw) % fw)].real() / (double(fw) * fh);
            const double overlap = double(h - std::abs(dy)) * double(w - std::abs(dx));
            out[size_t(dy + lag) * side + size_t(dx + lag)] = sum / overlap / var;
        }
    return out;
}

double correlation(const std::vector<double>& a, const std::vector<double>& b) {
    const size_t n = a.size();
    double ma = 0, mb = 0;
    for (size_t i = 0; i < n; ++i) ma += a[i], mb += b[i];
    ma /= double(n), mb /= double(n);
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < n; ++i) {
        const double da = a[i] - ma, db = b[i] - mb;
        sab += da * db, saa += da * da, sbb += db * db;
    }
    return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

// The magnitudes of bands i and j over the part of the image both cover (the larger border),
// each divided by its mean.
void common_magnitudes(const Band& a, const Band& b, std::vector<double>& ma, std::vector<double>& mb) {
    const int border = std::max(a.border, b.border);
    ma.clear(), mb.clear();
    for (const auto* band : {&a, &b}) {
        std::vector<double>& out = band == &a ? ma : mb;
        const int w = band->w - 2 * (border - band->border), h = band->h - 2 * (border - band->border);
        const int o = border - band->border;
        double mean = 0;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) out.push_back(band->magnitude[size_t(y + o) * band->w + x + o]);
        for (double v : out) mean += v;
        mean /= double(std::max<size_t>(out.size(), 1));
        for (double& v : out) v /= mean + 1e-12;
    }
}

double rms_difference(const std::vector<double>& a, const std::vector<double>& b) {
    double s = 0;
    for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
    return a.empty() ? 0.0 : std::sqrt(s / double(a.size()));
}

}  // namespace

std::vector<double> statistics_scales(int w, int h) {
    std::vector<double> out;
    for (double lambda : {4.0, 8.0, 16.0, 32.0})
        if (lambda <= std::min(w, h) / 4.0) out.push_back(lambda);
    return out;
}

TextureStatistics texture_statistics(const std::vector<float>& grey, int w, int h, const std::vector<double>& scales) {
    // Normalised, then mirror-padded by two of the longest wavelengths each way (so its borders
    // add no edge, and no band wraps around), to sizes the FFT takes fast.
    double mean = 0, var = 0;
    for (float v : grey) mean += v;
    mean /= double(grey.size());
    for (float v : grey) var += (v - mean) * (v - mean);
    const double inv_std = var > 0 ? 1.0 / std::sqrt(var / double(grey.size())) : 1.0;
    const int pad = 2 * int(scales.empty() ? 4.0 : scales.back());
    const int pw = fft_size(w + 2 * pad), ph = fft_size(h + 2 * pad);
    const int ox = (pw - w) / 2, oy = (ph - h) / 2;
    std::vector<Complex> spectrum(size_t(pw) * ph);  // the padded image, transformed in place
    for (int y = 0; y < ph; ++y)
        for (int x = 0; x < pw; ++x)
            spectrum[size_t(y) * pw + x] =
                Complex(float((grey[size_t(mirror(y - oy, h)) * w + mirror(x - ox, w)] - mean) * inv_std), 0.0f);
    Fft2d(pw, ph, false).transform(spectrum.data(), spectrum.data());

    // Per frequency bin, the log of its radius and its angle, shared by the bands.
    std::vector<float> log_radius(spectrum.size()), angle(spectrum.size());
    for (int ky = 0; ky < ph; ++ky) {
        const double fy = frequency(ky, ph);
        for (int kx = 0; kx < pw; ++kx) {
            const double fx = frequency(kx, pw), radius = std::sqrt(fx * fx + fy * fy);
            log_radius[size_t(ky) * pw + kx] = radius > 0 ? float(std::log(radius)) : -1e30f;
            angle[size_t(ky) * pw + kx] = float(std::atan2(fy, fx));
        }
    }
    // The bands, in parallel: scale s, orientation k at [s * kOrientations + k]; log-Gabor
    // filters, one-sided in angle (an analytic response).
    const size_t nb = scales.size() * kOrientations;
    std::vector<Band> bands(nb);
    const float radial = float(1.0 / (2.0 * std::log(kRadialSpread) * std::log(kRadialSpread)));
    const float angular = float(1.0 / (2.0 * kAngularSpread * kAngularSpread));
    tbb::parallel_for(size_t(0), nb, [&](size_t i) {
        const double lambda = scales[i / kOrientations];
        const float log_f0 = float(std::log(1.0 / lambda));
        const float theta = float(kPiD * double(i % kOrientations) / kOrientations);
        std::vector<Complex> filtered(spectrum.size());
        for (size_t f = 0; f < spectrum.size(); ++f) {
            const float lr = log_radius[f] - log_f0;
            float d = angle[f] - theta;
            d = d > float(kPiD) ? d - float(2.0 * kPiD) : d < -float(kPiD) ? d + float(2.0 * kPiD) : d;
            const float e = lr * lr * radial + d * d * angular;
            filtered[f] = e < 40.0f ? spectrum[f] * std::exp(-e) : Complex(0, 0);
        }
        Fft2d(pw, ph, true).transform(filtered.data(), filtered.data());
        const std::vector<Complex>& back = filtered;
        Band& b = bands[i];
        b.wavelength = lambda;
        b.border = int(lambda) / 2;  // half a wavelength of border left out of every statistic
        b.w = w - 2 * b.border, b.h = h - 2 * b.border;
        b.real.resize(size_t(b.w) * b.h), b.magnitude.resize(b.real.size());
        const double norm = 1.0 / (double(pw) * ph);
        for (int y = 0; y < b.h; ++y)
            for (int x = 0; x < b.w; ++x) {
                const Complex c = back[size_t(y + oy + b.border) * pw + x + ox + b.border];
                const double re = c.real() * norm, im = c.imag() * norm;
                b.real[size_t(y) * b.w + x] = re;
                b.magnitude[size_t(y) * b.w + x] = std::sqrt(re * re + im * im);
            }
    });

    TextureStatistics out;
    std::vector<std::vector<double>> envelopes(nb);
    std::vector<double> marginal(2 * nb);
    tbb::parallel_for(size_t(0), nb, [&](size_t i) {
        const Band& b = bands[i];
        const double n = double(b.real.size());
        double m = 0, s2 = 0;
        for (double re : b.real) m += re;
        m /= n;
        for (double re : b.real) s2 += (re - m) * (re - m);
        const double sd = std::sqrt(s2 / n) + 1e-12;
        double m3 = 0, m4 = 0;
        for (double re : b.real) {
            const double z = (re - m) / sd;
            m3 += z * z * z, m4 += z * z * z * z;
        }
        marginal[2 * i] = m3 / n;
        marginal[2 * i + 1] = std::log(m4 / n);
        envelopes[i] = autocorrelation(b.magnitude, b.w, b.h, int(1.5 * b.wavelength));
    });
    for (const auto& e : envelopes) out.envelope.insert(out.envelope.end(), e.begin(), e.end());
    out.marginal = std::move(marginal);
    std::vector<double> ma, mb;
    for (size_t s = 0; s < scales.size(); ++s)
        for (int k = 0; k < kOrientations; ++k) {
            const size_t i = s * kOrientations + size_t(k);
            common_magnitudes(bands[i], bands[s * kOrientations + size_t((k + 1) % kOrientations)], ma, mb);
            out.coupling.push_back(correlation(ma, mb));
            if (s + 1 < scales.size()) {
                common_magnitudes(bands[i], bands[i + kOrientations], ma, mb);
                out.coupling.push_back(correlation(ma, mb));
            }
        }
    return out;
}

TextureStatistics texture_statistics_windowed(const std::vector<float>& grey, int w, int h,
                                              const std::vector<double>& scales) {
    if (w <= kStatisticsWindow && h <= kStatisticsWindow) return texture_statistics(grey, w, h, scales);
    const int nx = (w + kStatisticsWindow - 1) / kStatisticsWindow,
              ny = (h + kStatisticsWindow - 1) / kStatisticsWindow;
    TextureStatistics sum, first;
    int kept = 0;
    std::vector<float> window;
    const auto add = [](std::vector<double>& to, const std::vector<double>& v) {
        if (to.empty()) to.assign(v.size(), 0.0);
        for (size_t i = 0; i < v.size() && i < to.size(); ++i) to[i] += v[i];
    };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const int x0 = int(int64_t(i) * w / nx), x1 = int(int64_t(i + 1) * w / nx);
            const int y0 = int(int64_t(j) * h / ny), y1 = int(int64_t(j + 1) * h / ny);
            window.resize(size_t(x1 - x0) * size_t(y1 - y0));
            for (int y = y0; y < y1; ++y)
                std::copy_n(&grey[size_t(y) * size_t(w) + size_t(x0)], x1 - x0,
                            &window[size_t(y - y0) * size_t(x1 - x0)]);
            const TextureStatistics s = texture_statistics(window, x1 - x0, y1 - y0, scales);
            // A flat window (sky, a border, a band with no response: a log kurtosis of -inf) says
            // nothing of the texture and would make every distance infinite: left out.
            bool finite = true;
            for (const auto* v : {&s.envelope, &s.coupling, &s.marginal})
                for (const double x : *v) finite = finite && std::isfinite(x);
            if (!finite) {
                if (!kept) first = s;
                continue;
            }
            add(sum.envelope, s.envelope), add(sum.coupling, s.coupling), add(sum.marginal, s.marginal);
            ++kept;
        }
    if (!kept) return first;  // flat everywhere: as degenerate as the whole image's would be
    for (auto* v : {&sum.envelope, &sum.coupling, &sum.marginal})
        for (double& x : *v) x /= double(kept);
    return sum;
}

double statistics_distance(const TextureStatistics& a, const TextureStatistics& b) {
    return (rms_difference(a.envelope, b.envelope) + rms_difference(a.coupling, b.coupling) +
            rms_difference(a.marginal, b.marginal)) /
           3.0;
}

}  // namespace lrp
