// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/palette_fit.h"

#include "src/analysis/histogram_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "src/core/constants.h"

namespace lrp {

void linear_rgb_to_lab(const float rgb[3], float lab[3]) {
    const double r = rgb[0], g = rgb[1], b = rgb[2];
    // sRGB primaries, D65 (IEC 61966-2-1), normalised by the white point.
    const double x = (0.4124564 * r + 0.3575761 * g + 0.1804375 * b) / 0.95047;
    const double y = 0.2126729 * r + 0.7151522 * g + 0.0721750 * b;
    const double z = (0.0193339 * r + 0.1191920 * g + 0.9503041 * b) / 1.08883;
    auto f = [](double t) { return t > 216.0 / 24389.0 ? std::cbrt(t) : (24389.0 / 27.0 * t + 16.0) / 116.0; };
    const double fx = f(x), fy = f(y), fz = f(z);
    lab[0] = float(116.0 * fy - 16.0);
    lab[1] = float(500.0 * (fx - fy));
    lab[2] = float(200.0 * (fy - fz));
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

namespace {

// k-means in L*a*b* on a deterministic sample of at most 65536 pixels, seeded at the median-L*
// sample, then at farthest points; Lloyd iterations. At most k centres (fewer if the sample has
// fewer distinct colours), 3 floats each.
std::vector<float> lab_centres(const std::vector<float>& lab, size_t n, size_t k) {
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
    return centres;
}

// One cluster of pixels in linear RGB: mean, covariance, first principal axis.
struct Cluster {
    double mean[3] = {0, 0, 0}, cov[9] = {0};
    size_t count = 0;
    double axis[3] = {0, 0, 0}, sigma = 0, luminance = 0;
};

// The mean and covariance of the pixels of each of the k labels.
std::vector<Cluster> cluster_moments(const Image& im, const std::vector<uint32_t>& label, size_t k) {
    const size_t n = label.size();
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
    for (Cluster& c : cl)
        for (double& v : c.cov) v /= double(std::max<size_t>(c.count, 1));
    return cl;
}

// The first principal axis of a cluster by power iteration from its axis of largest variance,
// signed towards brighter (a fixed sign keeps the decomposition deterministic), its standard
// deviation and the luminance of its mean.
void principal_axis(Cluster& c) {
    int start = 0;
    for (int j = 1; j < 3; ++j)
        if (c.cov[4 * j] > c.cov[4 * start]) start = j;
    double e[3] = {0, 0, 0};
    e[start] = 1;
    double lambda = 0;
    for (int it = 0; it < 100; ++it) {
        double f[3];
        for (int a = 0; a < 3; ++a) f[a] = c.cov[3 * a] * e[0] + c.cov[3 * a + 1] * e[1] + c.cov[3 * a + 2] * e[2];
        const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        if (!(norm > 0)) break;
        for (int a = 0; a < 3; ++a) e[a] = f[a] / norm;
        lambda = norm;
    }
    if (luminance(e[0], e[1], e[2]) < 0)
        for (double& x : e) x = -x;
    c.sigma = lambda > 1e-14 ? std::sqrt(lambda) : 0.0;
    for (int a = 0; a < 3; ++a) c.axis[a] = e[a];
    c.luminance = luminance(c.mean[0], c.mean[1], c.mean[2]);
}

// The colour at quantile q of a cluster's coordinates (reorders `v`).
float quantile(std::vector<float>& v, double q) {
    const size_t j = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + j, v.end());
    return v[j];
}

// Eq. M14: colour k's index is the mean of a standard normal over its share's interval of
// quantiles, [Phi^-1(s_0 + .. + s_(k-1)), Phi^-1(s_0 + .. + s_k)], the values then scaled to unit
// variance (their spread is under 1: the label is a Gaussianised value of few levels, as a grey
// example of few values is, section 18) and each kept inside its interval. The index is then
// what a Gaussian field cut at those quantiles gives, so the thresholds of M15 fall between the
// values by construction, whatever the shares (evenly spaced values put a 69% colour's threshold
// below the next colour's value, and the clamp there took 13% of the image from it).
std::vector<float> index_values(const std::vector<float>& share) {
    const size_t k = share.size();
    if (k == 1) return {0.0f};
    auto phi = [](double z) { return std::isfinite(z) ? std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI) : 0.0; };
    std::vector<double> lo(k), hi(k), mean(k);
    double cumulative = 0, square = 0;
    for (size_t r = 0; r < k; ++r) {
        const double s = std::max(1e-12, double(share[r]));
        lo[r] = r ? hi[r - 1] : -std::numeric_limits<double>::infinity();
        cumulative += s;
        hi[r] =
            r + 1 < k ? normal_quantile(std::min(cumulative, 1.0 - 1e-12)) : std::numeric_limits<double>::infinity();
        mean[r] = (phi(lo[r]) - phi(hi[r])) / s;
        square += s * mean[r] * mean[r];
    }
    const double scale = square > 0 && square < 1 ? 1.0 / std::sqrt(square) : 1.0;
    std::vector<float> out(k);
    for (size_t r = 0; r < k; ++r) {
        // Inside the interval, by a margin of a thousandth of it (or of 1 at an open end).
        const double width = std::isfinite(lo[r]) && std::isfinite(hi[r]) ? hi[r] - lo[r] : 1.0;
        double v = mean[r] * scale;
        if (std::isfinite(lo[r])) v = std::max(v, lo[r] + 1e-3 * width);
        if (std::isfinite(hi[r])) v = std::min(v, hi[r] - 1e-3 * width);
        out[r] = float(v);
    }
    for (size_t r = 1; r < k; ++r) out[r] = std::max(out[r], std::nextafter(out[r - 1], 1e30f));
    return out;
}

// Thresholds (M15): the synthesised index is close to Gaussian with the index signal's mean and
// variance, so cutting it at its quantiles gives each colour its share of the image. Each is
// kept strictly between the neighbouring index values, so an exact index value (the structure at
// r = 1) maps back to its own colour.
std::vector<float> index_thresholds(const Palette& p, const std::vector<float>& index) {
    const size_t n = index.size(), k = p.size();
    double mu = 0, var = 0;
    for (float x : index) mu += x;
    mu /= double(n);
    for (float x : index) var += (x - mu) * (x - mu);
    const double sd = std::sqrt(var / double(n));
    std::vector<float> out;
    double cumulative = 0;
    for (uint32_t r = 1; r < k; ++r) {
        cumulative += p.share[r - 1];
        const double t = mu + sd * normal_quantile(cumulative);
        const double lo = p.index_value[r - 1], hi = p.index_value[r], eps = 1e-3 * (hi - lo);
        out.push_back(float(std::clamp(t, lo + eps, hi - eps)));
    }
    return out;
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
        out.note = "only " + std::to_string(distinct) + " distinct colours: K reduced from " + std::to_string(k) +
                   " to " + std::to_string(distinct);
        k = distinct;
    }
    const std::vector<float> centres = lab_centres(lab, n, k);
    k = centres.size() / 3;

    // Every pixel's cluster; per cluster, mean and first principal axis in linear RGB.
    std::vector<uint32_t> label(n);
    for (size_t i = 0; i < n; ++i) label[i] = uint32_t(nearest(centres, &lab[3 * i]));
    std::vector<Cluster> cl = cluster_moments(im, label, k);
    for (Cluster& c : cl) principal_axis(c);
    // Sorted by luminance of D_k (supplement section 2); empty clusters dropped.
    std::vector<uint32_t> order;
    for (uint32_t c = 0; c < k; ++c)
        if (cl[c].count) order.push_back(c);
    std::stable_sort(order.begin(), order.end(),
                     [&](uint32_t a, uint32_t b) { return cl[a].luminance < cl[b].luminance; });
    if (order.size() < k && out.note.empty())
        out.note = "a colour cluster was empty: K reduced from " + std::to_string(colours) + " to " +
                   std::to_string(order.size());
    k = order.size();
    std::vector<uint32_t> rank(cl.size(), 0);
    for (uint32_t r = 0; r < k; ++r) rank[order[r]] = r;

    Palette& p = out.palette;
    for (uint32_t r = 0; r < k; ++r) {
        const Cluster& c = cl[order[r]];
        for (int j = 0; j < 3; ++j) {
            p.colour.push_back(float(c.mean[j]));
            p.variation.push_back(float(c.sigma * c.axis[j]));
        }
        p.share.push_back(float(double(c.count) / double(n)));
    }
    p.index_value = index_values(p.share);
    // Per pixel, the index value of its colour and its unit-variance coordinate v along the axis.
    out.index.resize(n);
    out.variation.resize(n);
    out.colour.resize(n);
    std::vector<std::vector<float>> per(k);
    for (size_t i = 0; i < n; ++i) {
        const uint32_t r = rank[label[i]];
        const Cluster& c = cl[label[i]];
        double v = 0;
        if (c.sigma > 0)
            for (int j = 0; j < 3; ++j) v += (im.pixels[3 * i + j] - c.mean[j]) * c.axis[j];
        v = c.sigma > 0 ? v / c.sigma : 0.0;
        out.index[i] = p.index_value[r];
        out.variation[i] = float(v);
        out.colour[i] = uint8_t(r);
        per[r].push_back(float(v));
    }
    for (uint32_t r = 0; r < k; ++r) {
        p.v_min.push_back(quantile(per[r], 0.005));
        p.v_max.push_back(quantile(per[r], 0.995));
    }
    p.threshold = index_thresholds(p, out.index);
    return out;
}

void gaussianise_coordinate(PaletteSplit& split, const Image& image) {
    Palette& p = split.palette;
    const size_t k = p.size();
    // The example's range per channel: colour k shows D_k + v V_k, and v is kept where every
    // channel of that stays in the range (a cluster's extreme v, which its pixels reached with
    // their other components, would otherwise leave it, e.g. below 0).
    float lo[3], hi[3];
    for (int j = 0; j < 3; ++j) lo[j] = hi[j] = image.pixels[size_t(j)];
    for (size_t i = 0; i < size_t(image.width) * image.height; ++i)
        for (int j = 0; j < 3; ++j) {
            const float x = image.pixels[i * image.channels + j];
            lo[j] = std::min(lo[j], x), hi[j] = std::max(hi[j], x);
        }
    std::vector<std::vector<float>> per(k);
    for (size_t i = 0; i < split.colour.size(); ++i) per[split.colour[i]].push_back(split.variation[i]);
    std::vector<std::vector<float>> gauss(k);
    p.coordinate.assign(k, ValueTable{});
    for (size_t r = 0; r < k; ++r) {
        Gaussianised g = gaussianise(per[r]);
        gauss[r] = std::move(g.values);
        double v_lo = -1e30, v_hi = 1e30;
        for (int j = 0; j < 3; ++j) {
            const double d = p.colour[3 * r + j], e = p.variation[3 * r + j];
            if (e == 0) continue;
            const double a = (lo[j] - d) / e, b = (hi[j] - d) / e;
            v_lo = std::max(v_lo, std::min(a, b)), v_hi = std::min(v_hi, std::max(a, b));
        }
        if (v_lo <= v_hi)
            for (float& y : g.table.y) y = float(std::clamp(double(y), v_lo, v_hi));
        p.coordinate[r] = std::move(g.table);
    }
    std::vector<size_t> next(k, 0);
    for (size_t i = 0; i < split.colour.size(); ++i)
        split.variation[i] = gauss[split.colour[i]][next[split.colour[i]]++];
}

}  // namespace lrp
