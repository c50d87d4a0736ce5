// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/histogram_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "src/core/fft.h"
#include "src/eval/value_table.h"

namespace lrp {

double normal_quantile(double p) {
    // Acklam's approximation (relative error 1.15e-9), then one Halley step on
    // Phi(x) = erfc(-x / sqrt 2) / 2, which brings it to double precision.
    static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                               1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
    static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                               6.680131188771972e+01, -1.328068155288572e+01};
    static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                               -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
    static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                               3.754408661907416e+00};
    if (!(p > 0.0)) return -std::numeric_limits<double>::infinity();
    if (!(p < 1.0)) return std::numeric_limits<double>::infinity();
    double x;
    if (p < 0.02425) {
        const double q = std::sqrt(-2 * std::log(p));
        x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    } else if (p <= 1 - 0.02425) {
        const double q = p - 0.5, r = q * q;
        x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
            (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
    } else {
        const double q = std::sqrt(-2 * std::log1p(-p));
        x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
            ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
    }
    const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
    const double u = e * std::sqrt(2 * M_PI) * std::exp(x * x / 2);
    return x - u / (1 + x * u / 2);
}

namespace {

// Distinct values from which an example's runs of equal values are quantisation intervals.
constexpr size_t kDenseLevels = 32;

}  // namespace

Gaussianised gaussianise(const std::vector<float>& values, uint32_t knots) {
    const size_t n = values.size();
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0U);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return values[a] < values[b]; });
    Gaussianised out;
    out.values.resize(n);
    // Runs of equal values take the quantile of their mean rank: an example with few distinct
    // values (a mask, 8-bit flats) maps each value to one Gaussian value.
    struct Run {
        size_t first, end;
        double g;
    };
    std::vector<Run> runs;
    double sum = 0, square = 0;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && values[order[j]] == values[order[i]]) ++j;
        const double rank = 0.5 * double(i + j - 1), g = normal_quantile((rank + 0.5) / double(n));
        runs.push_back({i, j, g});
        sum += double(j - i) * g, square += double(j - i) * g * g;
        i = j;
    }
    // Their variance is under 1 where runs are long (6 levels: 0.84), yet the field the table
    // reads must be N(0, 1): scaled to unit variance, each run kept inside its own interval of
    // quantiles, so that table(g_i) is still values_i.
    const double var = square / double(n) - (sum / double(n)) * (sum / double(n));
    const double scale = var > 0 && var < 1 ? 1.0 / std::sqrt(var) : 1.0;
    for (const Run& r : runs) {
        double g = r.g * scale;
        const double inset = 0.25 / double(n);
        if (r.first > 0) g = std::max(g, normal_quantile((double(r.first) + inset) / double(n)));
        if (r.end < n) g = std::min(g, normal_quantile((double(r.end) - inset) / double(n)));
        for (size_t k = r.first; k < r.end; ++k) out.values[order[k]] = float(g);
    }
    // The example's CDF as a piecewise-linear function of the value. An example of many distinct
    // values (an 8-bit photograph: each code stands for the interval of values that rounded to
    // it) spreads each run of equal values over its interval, from the midpoint below to the
    // midpoint above (the first from the minimum, the last to the maximum): its quantiles are
    // continuous, so the output and its gradient have no terraces at the codes. An example of
    // few values (a mask, a flat-coloured drawing) keeps them: its CDF steps at each value.
    std::vector<double> level, cumulative;  // CDF points (level[i], cumulative[i])
    std::vector<float> distinct;
    std::vector<size_t> upto;  // pixels up to and including each distinct value
    for (size_t i = 0; i < n; ++i)
        if (i + 1 == n || values[order[i + 1]] != values[order[i]])
            distinct.push_back(values[order[i]]), upto.push_back(i + 1);
    const size_t levels = distinct.size();
    out.few_levels = levels < kDenseLevels;
    if (levels >= kDenseLevels) {
        level.push_back(distinct.front()), cumulative.push_back(0.0);
        for (size_t k = 0; k + 1 < levels; ++k)
            level.push_back(0.5 * (double(distinct[k]) + double(distinct[k + 1]))),
                cumulative.push_back(double(upto[k]) / double(n));
        level.push_back(distinct.back()), cumulative.push_back(1.0);
    } else {
        // Each sorted pixel at its rank's quantile, (rank + 1/2) / n, linear between ranks.
        for (size_t k = 0; k < levels; ++k) {
            const size_t first = k ? upto[k - 1] : 0;
            level.push_back(distinct[k]), cumulative.push_back((double(first) + 0.5) / double(n));
            if (upto[k] - first > 1)
                level.push_back(distinct[k]), cumulative.push_back((double(upto[k]) - 0.5) / double(n));
        }
    }
    // The inverse map at evenly spaced z: the CDF inverted at Phi(z).
    // At least +-1/2: a single value (a colour of one pixel) still has a domain.
    const double z_end = std::max(0.5, normal_quantile(1.0 - 0.5 / double(n)));
    ValueTable& t = out.table;
    t.z_lo = float(-z_end), t.z_hi = float(z_end);
    t.y.resize(std::max<uint32_t>(knots, 2));
    const double step = (double(t.z_hi) - double(t.z_lo)) / double(t.y.size() - 1);
    size_t seg = 0;
    for (size_t k = 0; k < t.y.size(); ++k) {
        const double p = 0.5 * std::erfc(-(double(t.z_lo) + step * double(k)) / std::sqrt(2.0));
        while (seg + 2 < cumulative.size() && cumulative[seg + 1] < p) ++seg;
        double y;
        if (p <= cumulative.front()) {
            y = level.front();
        } else if (p >= cumulative.back()) {
            y = level.back();
        } else {
            const double span = cumulative[seg + 1] - cumulative[seg];
            const double f = span > 0 ? std::clamp((p - cumulative[seg]) / span, 0.0, 1.0) : 1.0;
            y = level[seg] + f * (level[seg + 1] - level[seg]);
        }
        t.y[k] = float(y);
    }
    t.y.front() = distinct.front(), t.y.back() = distinct.back();
    for (size_t k = 1; k < t.y.size(); ++k) t.y[k] = std::max(t.y[k], t.y[k - 1]);
    return out;
}

namespace {

// h(rho) = sum_k b_k rho^k of a table (eq. M24) on a grid of rho in [-1, 1], non-decreasing.
constexpr int kRhoGrid = 4001;

struct HermiteMap {
    double variance = 0;
    std::vector<double> h;  // at rho = -1 + 2 i / (kRhoGrid - 1)
    double at(double rho) const {
        const double u = (std::clamp(rho, -1.0, 1.0) + 1.0) * 0.5 * (kRhoGrid - 1);
        const size_t i = std::min<size_t>(size_t(u), kRhoGrid - 2);
        return h[i] + (u - double(i)) * (h[i + 1] - h[i]);
    }
    double inverse(double cov) const {
        if (cov <= h.front()) return -1.0;
        if (cov >= h.back()) return 1.0;
        const size_t i = size_t(std::upper_bound(h.begin(), h.end(), cov) - h.begin());
        const double span = h[i] - h[i - 1], f = span > 0 ? (cov - h[i - 1]) / span : 0.0;
        return -1.0 + 2.0 * (double(i - 1) + f) / (kRhoGrid - 1);
    }
};

HermiteMap hermite_map(const ValueTable& table) {
    // Hermite coefficients of the table by quadrature over z in [-9, 9] (the table is constant
    // beyond its ends; phi(9) is 1e-18): c_k = E[f(Z) He_k(Z)], b_k = c_k^2 / k!.
    constexpr int kTerms = 48, kPoints = 12001;
    const ValueLookup l = value_lookup(table);
    std::vector<double> c(kTerms + 1, 0.0);
    double mean = 0, second = 0;
    for (int i = 0; i < kPoints; ++i) {
        const double z = -9.0 + 18.0 * i / (kPoints - 1), w = (i == 0 || i == kPoints - 1 ? 0.5 : 1.0) * 18.0 /
                                                              (kPoints - 1) * std::exp(-0.5 * z * z) /
                                                              std::sqrt(2 * M_PI);
        const double f = table_value(l, float(z));
        mean += w * f, second += w * f * f;
        // Probabilists' Hermite polynomials, normalised by sqrt(k!) as they go (He_k / sqrt(k!)),
        // so that b_k = (E[f He_k / sqrt(k!)])^2 and nothing overflows.
        double h0 = 1.0, h1 = z;
        c[1] += w * f * h1;
        for (int k = 2; k <= kTerms; ++k) {
            const double h2 = (z * h1 - std::sqrt(double(k - 1)) * h0) / std::sqrt(double(k));
            c[k] += w * f * h2;
            h0 = h1, h1 = h2;
        }
    }
    HermiteMap m;
    m.variance = second - mean * mean;
    std::vector<double> b(kTerms + 1, 0.0);
    double sum = 0;
    for (int k = 1; k <= kTerms; ++k) b[k] = c[k] * c[k], sum += b[k];
    const double rest = std::max(0.0, m.variance - sum);  // the higher terms, put at rho^(kTerms + 1)
    m.h.resize(kRhoGrid);
    for (int i = 0; i < kRhoGrid; ++i) {
        const double rho = -1.0 + 2.0 * i / (kRhoGrid - 1);
        double p = 1.0, v = 0.0;
        for (int k = 1; k <= kTerms; ++k) p *= rho, v += b[k] * p;
        m.h[size_t(i)] = v + rest * p * rho;
        if (i) m.h[size_t(i)] = std::max(m.h[size_t(i)], m.h[size_t(i) - 1]);
    }
    return m;
}

// The Welch estimate is the PSD convolved with the blocks' window (a Hann window of side n): its
// inverse DFT is the windowed block's circular autocorrelation, the field's covariance times the
// window's circular autocorrelation w(tau) (exactly where the covariance at tau and at tau - n
// agree, as for a period dividing n; nearly where the lag is short), per axis. w >= 1/3.
std::vector<double> window_correlation(int n) {
    std::vector<double> hann(static_cast<size_t>(n)), w1(static_cast<size_t>(n));
    for (int x = 0; x < n; ++x) hann[size_t(x)] = 0.5 - 0.5 * std::cos(2 * M_PI * x / n);
    for (int t = 0; t < n; ++t) {
        double sum = 0;
        for (int x = 0; x < n; ++x) sum += hann[size_t(x)] * hann[size_t((x + t) % n)];
        w1[size_t(t)] = sum;
    }
    for (int t = n - 1; t >= 0; --t) w1[size_t(t)] /= w1[0];
    return w1;
}

// The Gaussian field's PSD (n x n, DC 0, unnormalised) for which table(G) has the example's
// autocovariance: h^-1 of the example's autocorrelation (its Welch PSD `target`, unwindowed),
// clamped to a PSD. Empty when the target has no energy.
std::vector<double> gaussian_psd(const HermiteMap& m, const std::vector<double>& target, int n,
                                 const std::vector<double>& w1) {
    const double target_sum = std::accumulate(target.begin(), target.end(), 0.0);
    if (!(target_sum > 0) || !(m.variance > 0)) return {};
    Fft2d inverse_fft(n, true), forward(n, false);
    std::vector<Complex> a(size_t(n) * n), r(a.size());
    for (size_t i = 0; i < a.size(); ++i) a[i] = Complex(float(target[i] / target_sum), 0.0f);
    inverse_fft.transform(a.data(), r.data());  // autocorrelation, r(0) = 1
    for (int ty = 0; ty < n; ++ty)
        for (int tx = 0; tx < n; ++tx) {
            Complex& x = r[size_t(ty) * n + tx];
            const double w = w1[size_t(tx)] * w1[size_t(ty)];
            const double cov = double(x.real()) / w;
            x = Complex(float(w * m.inverse(std::clamp(cov, -1.0, 1.0) * m.variance)), 0.0f);
        }
    forward.transform(r.data(), a.data());
    std::vector<double> pg(a.size(), 0.0);
    for (size_t i = 1; i < a.size(); ++i) pg[i] = std::max(0.0, double(a[i].real()));
    return pg;
}

}  // namespace

std::vector<double> spectrum_correction(const ValueTable& table, const std::vector<double>& target,
                                        const std::vector<double>& gaussian, int n) {
    std::vector<double> factor(size_t(n) * n, 1.0);
    const double gaussian_sum = std::accumulate(gaussian.begin(), gaussian.end(), 0.0);
    if (!(gaussian_sum > 0)) return factor;
    const std::vector<double> pg = gaussian_psd(hermite_map(table), target, n, window_correlation(n));
    const double corrected_sum = std::accumulate(pg.begin(), pg.end(), 0.0);
    if (!(corrected_sum > 0)) return factor;
    for (size_t i = 1; i < pg.size(); ++i) {
        const double want = pg[i] / corrected_sum, have = gaussian[i] / gaussian_sum;
        if (want > 0 && have > 0) factor[i] = std::clamp(want / have, 1.0 / 16, 16.0);
    }
    return factor;
}

double table_spectrum_cost(const ValueTable& table, const std::vector<double>& target, int n) {
    const HermiteMap m = hermite_map(table);
    const std::vector<double> w1 = window_correlation(n);
    const std::vector<double> pg = gaussian_psd(m, target, n, w1);
    if (pg.empty()) return 0.0;
    // What table(G) shows: the Welch PSD of h(rho_G), rho_G the corrected field's correlation
    // (pg is a Welch PSD: its correlation is rho_G windowed).
    Fft2d inverse_fft(n, true), forward(n, false);
    std::vector<Complex> a(pg.size()), r(pg.size());
    for (size_t i = 0; i < pg.size(); ++i) a[i] = Complex(float(pg[i]), 0.0f);
    inverse_fft.transform(a.data(), r.data());
    const double r0 = double(r[0].real());
    if (!(r0 > 0)) return 0.0;
    for (int ty = 0; ty < n; ++ty)
        for (int tx = 0; tx < n; ++tx) {
            Complex& x = r[size_t(ty) * n + tx];
            const double w = w1[size_t(tx)] * w1[size_t(ty)];
            x = Complex(float(w * m.at(double(x.real()) / (r0 * w))), 0.0f);
        }
    forward.transform(r.data(), a.data());
    // The log-spectral distance (docs/method.md, M8): power-weighted, both PSDs to the same sum,
    // a floor of 1e-3 of the mean power.
    double out_sum = 0, target_sum = 0;
    for (size_t i = 1; i < pg.size(); ++i) out_sum += std::max(0.0, double(a[i].real())), target_sum += target[i];
    if (!(out_sum > 0) || !(target_sum > 0)) return 0.0;
    const double floor = 1e-3 * target_sum / double(pg.size() - 1);
    double num = 0;
    for (size_t i = 1; i < pg.size(); ++i) {
        const double got = std::max(0.0, double(a[i].real())) * target_sum / out_sum;
        const double d = 10.0 * std::log10((got + floor) / (target[i] + floor));
        num += target[i] * d * d;
    }
    return std::sqrt(num / target_sum);
}

namespace {

// The mean and standard deviation of a table's values under N(0, 1), by the trapezoidal rule on
// [-9, 9] (as hermite_map()).
void table_moments(const ValueLookup& l, double& mean, double& sd) {
    constexpr int kPoints = 4001;
    double first = 0, second = 0;
    for (int i = 0; i < kPoints; ++i) {
        const double z = -9.0 + 18.0 * i / (kPoints - 1);
        const double w = (i == 0 || i == kPoints - 1 ? 0.5 : 1.0) * 18.0 / (kPoints - 1) * std::exp(-0.5 * z * z) /
                         std::sqrt(2 * M_PI);
        const double f = table_value(l, float(z));
        first += w * f, second += w * f * f;
    }
    mean = first, sd = std::sqrt(std::max(0.0, second - first * first));
}

}  // namespace

ValueTable weakened_table(const ValueTable& t, double strength) {
    if (strength >= 1.0) return t;
    double mean, sd;
    table_moments(value_lookup(t), mean, sd);
    ValueTable out = t;
    const double step = (double(t.z_hi) - double(t.z_lo)) / double(t.y.size() - 1);
    const double a = std::clamp(strength, 0.0, 1.0);
    for (size_t k = 0; k < out.y.size(); ++k) {
        const double z = double(t.z_lo) + step * double(k);
        out.y[k] = float((1.0 - a) * (mean + sd * z) + a * double(t.y[k]));
    }
    // The blend of two monotone maps is monotone; its variance is under the table's where they
    // differ: scaled back about the mean. Not clamped to the example's range: a clamp would
    // bend the Gaussian part into a table of its own (a white tile's saturation), and cost the
    // spectrum this is for.
    double m2, sd2;
    table_moments(value_lookup(out), m2, sd2);
    if (sd2 > 0)
        for (float& y : out.y) y = float(m2 + (double(y) - m2) * sd / sd2);
    for (size_t k = 1; k < out.y.size(); ++k) out.y[k] = std::max(out.y[k], out.y[k - 1]);
    return out;
}

}  // namespace lrp
