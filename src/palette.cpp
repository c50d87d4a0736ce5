// SPDX-License-Identifier: BSD-3-Clause
#include "palette.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

namespace lrp {

void linear_rgb_to_lab(const float rgb[3], float lab[3]) {
    const double r = rgb[0], g = rgb[1], b = rgb[2];
    // sRGB primaries, D65 (IEC 61966-2-1), normalised by the white point.
    const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
    const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
    auto f = [](double t) {
        return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0;
    };
    const double fx = f(x), fy = f(y), fz = f(z);
    lab[0] = float(116.0 * fy - 16.0);
    lab[1] = float(500.0 * (fx - fy));
    lab[2] = float(200.0 * (fy - fz));
}

double normal_quantile(double p) {
    if (p <= 0) return -std::numeric_limits<double>::infinity();
    if (p >= 1) return std::numeric_limits<double>::infinity();
    double lo = -40, hi = 40;  // bisection on the CDF: plain and exact enough (1e-12)
    for (int i = 0; i < 200 && hi - lo > 1e-13; ++i) {
        const double mid = 0.5 * (lo + hi);
        (0.5 * std::erfc(-mid / std::sqrt(2.0)) < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

namespace {

double dist2(const float* a, const float* b) {
    const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
    return d0 * d0 + d1 * d1 + d2 * d2;
}

size_t nearest(const std::vector<float>& centres, const float* lab) {
    size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (size_t c = 0; c < centres.size() / 3; ++c) {
        const double d = dist2(&centres[3 * c], lab);
        if (d < bd) bd = d, best = c;
    }
    return best;
}

size_t count_distinct(const Image& im, size_t limit) {
    std::set<std::array<float, 3>> seen;
    for (size_t i = 0; i < size_t(im.width) * im.height && seen.size() <= limit; ++i)
        seen.insert({im.pixels[3 * i], im.pixels[3 * i + 1], im.pixels[3 * i + 2]});
    return seen.size();
}

}  // namespace

PaletteSplit split_palette(const Image& im, uint32_t colours) {
    PaletteSplit out;
    out.asked = colours;
    const size_t n = size_t(im.width) * im.height;
    std::vector<float> lab(3 * n);
    for (size_t i = 0; i < n; ++i) linear_rgb_to_lab(&im.pixels[3 * i], &lab[3 * i]);

    size_t k = colours;
    const size_t distinct = count_distinct(im, k);
    if (distinct < k) {
        out.note = "only " + std::to_string(distinct) + " distinct colours: K reduced from " +
                   std::to_string(k) + " to " + std::to_string(distinct);
        k = distinct;
    }

    // k-means in L*a*b* on a deterministic sample, seeded at the median-L sample, then farthest
    // points; Lloyd iterations.
    const size_t stride = std::max<size_t>(1, n / 65536);
    std::vector<size_t> sample;
    for (size_t i = 0; i < n; i += stride) sample.push_back(i);
    std::vector<size_t> by_l = sample;
    std::nth_element(by_l.begin(), by_l.begin() + by_l.size() / 2, by_l.end(),
                     [&](size_t a, size_t b) { return lab[3 * a] < lab[3 * b]; });
    std::vector<float> centres(&lab[3 * by_l[by_l.size() / 2]], &lab[3 * by_l[by_l.size() / 2]] + 3);
    std::vector<double> d2(sample.size(), std::numeric_limits<double>::infinity());
    while (centres.size() / 3 < k) {
        size_t best = 0;
        for (size_t s = 0; s < sample.size(); ++s) {
            d2[s] = std::min(d2[s], dist2(&lab[3 * sample[s]], &centres[centres.size() - 3]));
            if (d2[s] > d2[best]) best = s;
        }
        if (!(d2[best] > 0)) break;
        centres.insert(centres.end(), &lab[3 * sample[best]], &lab[3 * sample[best]] + 3);
    }
    k = centres.size() / 3;
    for (int iter = 0; iter < 30; ++iter) {
        std::vector<double> sum(3 * k, 0.0);
        std::vector<size_t> count(k, 0);
        for (size_t s : sample) {
            const size_t c = nearest(centres, &lab[3 * s]);
            for (int j = 0; j < 3; ++j) sum[3 * c + j] += lab[3 * s + j];
            ++count[c];
        }
        bool moved = false;
        for (size_t c = 0; c < k; ++c)
            if (count[c])
                for (int j = 0; j < 3; ++j) {
                    const float v = float(sum[3 * c + j] / double(count[c]));
                    moved = moved || v != centres[3 * c + j];
                    centres[3 * c + j] = v;
                }
        if (!moved) break;
    }

    // Assign every pixel; per cluster, mean and first principal axis in linear RGB.
    std::vector<uint32_t> label(n);
    for (size_t i = 0; i < n; ++i) label[i] = uint32_t(nearest(centres, &lab[3 * i]));
    struct Cluster {
        double mean[3] = {0, 0, 0}, cov[9] = {0};
        size_t count = 0;
        double axis[3] = {0, 0, 0}, sigma = 0, luminance = 0;
    };
    std::vector<Cluster> cl(k);
    for (size_t i = 0; i < n; ++i) {
        Cluster& c = cl[label[i]];
        for (int j = 0; j < 3; ++j) c.mean[j] += im.pixels[3 * i + j];
        ++c.count;
    }
    for (Cluster& c : cl)
        for (double& m : c.mean) m /= double(std::max<size_t>(c.count, 1));
    for (size_t i = 0; i < n; ++i) {
        Cluster& c = cl[label[i]];
        double d[3];
        for (int j = 0; j < 3; ++j) d[j] = im.pixels[3 * i + j] - c.mean[j];
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) c.cov[3 * a + b] += d[a] * d[b];
    }
    for (Cluster& c : cl) {
        for (double& v : c.cov) v /= double(std::max<size_t>(c.count, 1));
        // Power iteration from the axis of largest variance.
        int start = 0;
        for (int j = 1; j < 3; ++j)
            if (c.cov[4 * j] > c.cov[4 * start]) start = j;
        double e[3] = {0, 0, 0};
        e[start] = 1;
        double lambda = 0;
        for (int it = 0; it < 100; ++it) {
            double f[3];
            for (int a = 0; a < 3; ++a)
                f[a] = c.cov[3 * a] * e[0] + c.cov[3 * a + 1] * e[1] + c.cov[3 * a + 2] * e[2];
            const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
            if (!(norm > 0)) break;
            for (int a = 0; a < 3; ++a) e[a] = f[a] / norm;
            lambda = norm;
        }
        // A fixed sign (towards brighter) keeps the decomposition deterministic.
        if (0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2] < 0)
            for (double& x : e) x = -x;
        c.sigma = lambda > 1e-14 ? std::sqrt(lambda) : 0.0;
        for (int a = 0; a < 3; ++a) c.axis[a] = e[a];
        c.luminance = 0.2126 * c.mean[0] + 0.7152 * c.mean[1] + 0.0722 * c.mean[2];
    }
    // Sort by luminance of D_k (supplement section 2); drop empty clusters.
    std::vector<uint32_t> order;
    for (uint32_t c = 0; c < k; ++c)
        if (cl[c].count) order.push_back(c);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return cl[a].luminance < cl[b].luminance; });
    if (order.size() < k && out.note.empty())
        out.note = "a colour cluster was empty: K reduced from " + std::to_string(colours) +
                   " to " + std::to_string(order.size());
    k = order.size();
    std::vector<uint32_t> rank(cl.size(), 0);
    for (uint32_t r = 0; r < k; ++r) rank[order[r]] = r;

    Palette& p = out.palette;
    out.index.resize(n);
    out.variation.resize(n);
    std::vector<std::vector<float>> per(k);
    for (uint32_t r = 0; r < k; ++r) {
        const Cluster& c = cl[order[r]];
        for (int j = 0; j < 3; ++j) {
            p.colour.push_back(float(c.mean[j]));
            p.variation.push_back(float(c.sigma * c.axis[j]));
        }
        p.index_value.push_back(k == 1 ? 0.0f : float(-1.0 + 2.0 * r / double(k - 1)));  // M14
        p.share.push_back(float(double(c.count) / double(n)));
    }
    for (size_t i = 0; i < n; ++i) {
        const uint32_t r = rank[label[i]];
        const Cluster& c = cl[label[i]];
        double v = 0;
        if (c.sigma > 0)
            for (int j = 0; j < 3; ++j) v += (im.pixels[3 * i + j] - c.mean[j]) * c.axis[j];
        v = c.sigma > 0 ? v / c.sigma : 0.0;
        out.index[i] = p.index_value[r];
        out.variation[i] = float(v);
        per[r].push_back(float(v));
    }
    for (uint32_t r = 0; r < k; ++r) {
        std::vector<float>& v = per[r];
        auto at = [&](double q) {
            const size_t j = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
            std::nth_element(v.begin(), v.begin() + j, v.end());
            return v[j];
        };
        p.v_min.push_back(at(0.005));
        p.v_max.push_back(at(0.995));
    }
    // Thresholds (M15): the synthesised index is close to Gaussian with the index signal's mean
    // and variance, so cutting it at its quantiles gives each colour its share of the image.
    double mu = 0, var = 0;
    for (float x : out.index) mu += x;
    mu /= double(n);
    for (float x : out.index) var += (x - mu) * (x - mu);
    const double sd = std::sqrt(var / double(n));
    double cumulative = 0;
    for (uint32_t r = 1; r < k; ++r) {
        cumulative += p.share[r - 1];
        double t = mu + sd * normal_quantile(cumulative);
        // Kept strictly between the neighbouring index values, so an exact index value (the
        // structure at r = 1) maps back to its own colour.
        const double lo = p.index_value[r - 1], hi = p.index_value[r], eps = 1e-3 * (hi - lo);
        t = std::clamp(t, lo + eps, hi - eps);
        p.threshold.push_back(float(t));
    }
    return out;
}

void palette_colour(const Palette& p, float i, float v, float rgb[3]) {
    uint32_t k = 0;
    while (k < p.threshold.size() && i > p.threshold[k]) ++k;
    const float c = std::min(std::max(v, p.v_min[k]), p.v_max[k]);
    for (int j = 0; j < 3; ++j) rgb[j] = p.colour[3 * k + j] + c * p.variation[3 * k + j];
}

namespace {

// Beyond 8 standard deviations the normal tail is below 1e-15: exactly 0 or 1 there, which
// spares the transcendentals for every colour and bound far from the texel's value.
constexpr double kTail = 8.0;

double normal_cdf(double z) {
    if (z < -kTail) return 0.0;
    if (z > kTail) return 1.0;
    return 0.5 * std::erfc(-z * 0.70710678118654752440);
}
double normal_pdf(double z) { return std::fabs(z) > kTail ? 0.0 : 0.39894228040143267794 * std::exp(-0.5 * z * z); }

// E[clamp(X, a, b)] for X ~ N(mu, sd^2), sd > 0: a P(X < a) + b P(X > b) + the truncated mean.
double expected_clamp(double mu, double sd, double a, double b) {
    const double za = (a - mu) / sd, zb = (b - mu) / sd;
    if (za < -kTail && zb > kTail) return mu;  // both bounds far: no clamping
    const double pa = normal_cdf(za), pb = normal_cdf(zb);
    return a * pa + b * (1.0 - pb) + mu * (pb - pa) + sd * (normal_pdf(za) - normal_pdf(zb));
}

}  // namespace

void expected_palette_colour(const Palette& p, float i, float v, float var_i, float var_v,
                             float rgb[3]) {
    if (!(var_i > 0.0f) && !(var_v > 0.0f)) {
        palette_colour(p, i, v, rgb);
        return;
    }
    const double sd_i = std::sqrt(std::max(var_i, 0.0f)), sd_v = std::sqrt(std::max(var_v, 0.0f));
    double acc[3] = {0, 0, 0};
    double below = 0;  // P(I <= threshold k - 1)
    const size_t colours = p.threshold.size() + 1;
    for (size_t k = 0; k < colours; ++k) {
        // Colour k shows for I in (t_{k-1}, t_k] (palette_colour counts thresholds below I).
        double upto = 1.0;
        if (k < p.threshold.size())
            upto = sd_i > 0 ? normal_cdf((p.threshold[k] - i) / sd_i) : (i <= p.threshold[k] ? 1.0 : 0.0);
        const double share = std::max(upto - below, 0.0);
        below = std::max(below, upto);
        if (share <= 0) continue;
        const double c = sd_v > 0 ? expected_clamp(v, sd_v, p.v_min[k], p.v_max[k])
                                  : std::min(std::max(double(v), double(p.v_min[k])), double(p.v_max[k]));
        for (int j = 0; j < 3; ++j) acc[j] += share * (p.colour[3 * k + j] + c * p.variation[3 * k + j]);
    }
    for (int j = 0; j < 3; ++j) rgb[j] = float(acc[j]);
}

}  // namespace lrp
