// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/shift_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "src/core/constants.h"
#include "src/core/fft.h"
#include "src/core/window.h"

namespace lrp {

namespace {

// A lattice vector is a peak of the normalised autocorrelation at least this high...
constexpr double kPeakCorrelation = 0.3;
// ... with a dip at least this deep on the way from the origin (a repeat, not the slope of the
// central lobe of a blotchy texture) ...
constexpr double kPeakDip = 0.15;
// ... and within this share of the strongest such peak (the lattice's own vectors, not a
// harmonic of a weaker pattern), at lags of at least kMinPeriod texels (finer repeats are grain,
// not features to keep whole).
constexpr double kPeakShare = 0.6, kMinPeriod = 4.0;
// The shift cell: this share of the example's shorter side, and at most what leaves a cell's read
// centre a range of kReadRange of the side (its many offsets: copies differ).
constexpr double kCellShare = 1.0 / 3.0, kReadRange = 0.25;

// Normalised autocorrelation of `v` (mean-free) at lags |dx| <= w / 2, |dy| <= h / 2, unbiased
// (each lag's sum over its overlap), [ (dy + h/2) * (w + 1... ) ]: a (2 lx + 1) x (2 ly + 1) grid.
struct Autocorrelation {
    int lx = 0, ly = 0;
    std::vector<double> a;
    double at(int dx, int dy) const { return a[size_t(dy + ly) * (2 * lx + 1) + size_t(dx + lx)]; }
    // Bilinear between lags.
    double sample(double x, double y) const {
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        auto get = [&](int i, int j) { return at(std::clamp(i, -lx, lx), std::clamp(j, -ly, ly)); };
        return (1 - fy) * ((1 - fx) * get(x0, y0) + fx * get(x0 + 1, y0)) +
               fy * ((1 - fx) * get(x0, y0 + 1) + fx * get(x0 + 1, y0 + 1));
    }
};

Autocorrelation autocorrelation(const std::vector<float>& v, int w, int h) {
    Autocorrelation out;
    out.lx = w / 2, out.ly = h / 2;
    const int fw = fft_size(w + out.lx + 1), fh = fft_size(h + out.ly + 1);
    // One array, transformed in place (at 4096^2 it is 6144^2 complex values, 300 MB).
    std::vector<Complex> buf(size_t(fw) * fh, Complex(0, 0));
    double var = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float s = v[size_t(y) * w + x];
            buf[size_t(y) * fw + x] = Complex(s, 0.0f), var += double(s) * s;
        }
    var /= double(w) * h;
    Fft2d(fw, fh, false).transform(buf.data(), buf.data());
    for (Complex& c : buf) c = Complex(std::norm(c), 0.0f);
    Fft2d(fw, fh, true).transform(buf.data(), buf.data());
    const std::vector<Complex>& back = buf;
    out.a.resize(size_t(2 * out.lx + 1) * (2 * out.ly + 1));
    for (int dy = -out.ly; dy <= out.ly; ++dy)
        for (int dx = -out.lx; dx <= out.lx; ++dx) {
            const double sum = back[size_t((dy + fh) % fh) * fw + size_t((dx + fw) % fw)].real() / (double(fw) * fh);
            const double overlap = double(h - std::abs(dy)) * double(w - std::abs(dx));
            out.a[size_t(dy + out.ly) * (2 * out.lx + 1) + size_t(dx + out.lx)] = var > 0 ? sum / overlap / var : 0.0;
        }
    return out;
}

struct Peak {
    double x, y, value;
    bool isolated;  // below value - kPeakDip / 2 all around: a point of a 2D lattice, not a ridge
    double length() const { return std::hypot(x, y); }
};

// The local maxima of the autocorrelation that stand for repeats: high enough, past a dip from
// the origin, on the half plane (a peak at -t is the same vector), refined below the lag by a
// parabola per axis.
std::vector<Peak> repeat_peaks(const Autocorrelation& ac) {
    std::vector<Peak> peaks;
    for (int dy = 0; dy <= ac.ly - 1; ++dy)
        for (int dx = -ac.lx + 1; dx <= ac.lx - 1; ++dx) {
            if (dy == 0 && dx <= 0) continue;
            const double v = ac.at(dx, dy);
            if (v < kPeakCorrelation) continue;
            bool top = true;
            for (int j = -1; j <= 1 && top; ++j)
                for (int i = -1; i <= 1 && top; ++i)
                    if ((i || j) && dy + j >= -ac.ly && ac.at(dx + i, dy + j) > v) top = false;
            if (!top) continue;
            // The lowest value on the segment from the origin.
            const double len = std::hypot(dx, dy);
            double low = v;
            for (int s = 1; s < int(2 * len); ++s) {
                const double t = s / (2 * len);
                low = std::min(low, ac.sample(t * dx, t * dy));
            }
            if (v - low < kPeakDip || len < kMinPeriod) continue;
            // Isolated: lower all around, on a circle of 2 texels or 15% of the lag. A ridge (1D
            // stripes: band-pass noise, plank joints) stays high along itself: it stands for a
            // period across it, not for a lattice point.
            const double radius = std::max(2.0, 0.15 * len);
            double around = -1e9;
            for (int k = 0; k < 16; ++k)
                around = std::max(
                    around, ac.sample(dx + radius * std::cos(kPiD * k / 8), dy + radius * std::sin(kPiD * k / 8)));
            auto refine = [](double l, double c, double r) {
                const double d = l - 2 * c + r;
                return d < 0 ? std::clamp(0.5 * (l - r) / d, -0.5, 0.5) : 0.0;
            };
            const double ox = refine(ac.at(dx - 1, dy), v, ac.at(dx + 1, dy));
            const double oy = dy > -ac.ly && dy < ac.ly ? refine(ac.at(dx, dy - 1), v, ac.at(dx, dy + 1)) : 0.0;
            peaks.push_back({dx + ox, dy + oy, v, around <= v - 0.5 * kPeakDip});
        }
    return peaks;
}

// The lattice with a basis along the rows when it has one: e1 = (p, 0), p > 0, and (rank 2)
// e2 = (s, t), t > 0, 0 <= s < p, both among the small combinations of the found basis; false if
// no lattice vector lies along x (within half a texel).
bool row_basis(const ShiftGrid& g, double& p, double& s, double& t) {
    const double ax = g.lattice[0], ay = g.lattice[1], bx = g.lattice[2], by = g.lattice[3];
    p = 0;
    for (int i = -3; i <= 3; ++i)
        for (int j = g.lattice_rank == 2 ? -3 : 0; j <= (g.lattice_rank == 2 ? 3 : 0); ++j) {
            const double vx = i * ax + j * bx, vy = i * ay + j * by;
            if (std::fabs(vy) < 0.5 && vx > 0.5 && (p == 0 || vx < p - 1e-9)) p = vx;
        }
    if (p == 0) return false;
    s = 0, t = 0;
    if (g.lattice_rank == 2) {
        for (int i = -3; i <= 3; ++i)
            for (int j = -3; j <= 3; ++j) {
                const double vy = i * ay + j * by;
                if (vy > 0.5 && (t == 0 || vy < t - 1e-9)) t = vy, s = i * ax + j * bx;
            }
        s -= p * std::floor(s / p);
    }
    return true;
}

// Where the example's joints run along one axis of its lattice (the mortar, the grout, the gaps
// between planks): the phase (a share of the period, in [0, 1)) of the line that stands out most
// from the lines on either side of it. `phase_of(x, y)` maps a texel to its phase; the mean of
// each phase bin (about a texel wide) over the example, its prominence |P(phase) - (P(phase - 2)
// + P(phase + 2)) / 2| (a joint is a thin line, lighter or darker than what flanks it; the
// faces of tiles vary from tile to tile, their joints do not), the most prominent bin's centre.
// Cells cut there cut between features.
template <class Phase>
double joint_phase(const std::vector<float>& v, int w, int h, int bins, Phase phase_of) {
    std::vector<double> sum(size_t(bins), 0.0), count(sum.size(), 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const int a = std::min(bins - 1, int(phase_of(x + 0.5, y + 0.5) * bins));
            sum[size_t(a)] += v[size_t(y) * w + x], count[size_t(a)] += 1;
        }
    std::vector<double> mean(sum.size());
    for (size_t a = 0; a < mean.size(); ++a) mean[a] = count[a] > 0 ? sum[a] / count[a] : 0.0;
    int best = 0;
    double most = -1;
    for (int a = 0; a < bins; ++a) {
        const double flanks = 0.5 * (mean[size_t((a + bins - 2) % bins)] + mean[size_t((a + 2) % bins)]);
        const double prominence = std::fabs(mean[size_t(a)] - flanks);
        if (prominence > most) most = prominence, best = a;
    }
    return (best + 0.5) / bins;
}

double fraction(double v) { return v - std::floor(v); }

}  // namespace

ShiftRepeats find_repeats(const std::vector<float>& values, int w, int h) {
    ShiftRepeats fit;
    const Autocorrelation ac = autocorrelation(values, w, h);
    std::vector<Peak> peaks = repeat_peaks(ac);
    double best = 0;
    for (const Peak& p : peaks) best = std::max(best, p.value);
    peaks.erase(std::remove_if(peaks.begin(), peaks.end(), [&](const Peak& p) { return p.value < kPeakShare * best; }),
                peaks.end());
    std::stable_sort(peaks.begin(), peaks.end(), [](const Peak& a, const Peak& b) { return a.length() < b.length(); });
    // Rank 2: the shortest isolated repeat and the shortest isolated one not along it. Else rank 1:
    // the shortest repeat (a ridge's period, across it).
    ShiftGrid& g = fit.lattice;
    for (size_t i = 0; i < peaks.size() && g.lattice_rank < 2; ++i) {
        const Peak& a = peaks[i];
        if (!a.isolated) continue;
        for (size_t k = i + 1; k < peaks.size(); ++k) {
            const Peak& b = peaks[k];
            const double sine = std::fabs(a.x * b.y - a.y * b.x) / (a.length() * b.length());
            if (!b.isolated || sine < 0.3) continue;
            g.lattice_rank = 2;
            g.lattice[0] = float(a.x), g.lattice[1] = float(a.y), g.lattice[2] = float(b.x), g.lattice[3] = float(b.y);
            fit.correlation[0] = a.value, fit.correlation[1] = b.value;
            break;
        }
    }
    if (g.lattice_rank == 0 && !peaks.empty()) {
        const Peak& a = peaks.front();
        g.lattice_rank = 1, g.lattice[0] = float(a.x), g.lattice[1] = float(a.y), fit.correlation[0] = a.value;
    }
    // Where the joints run (independent of the cells' size): see fit_shift().
    double p = 0, sh = 0, t = 0;
    const bool rows = g.lattice_rank > 0 && row_basis(g, p, sh, t);
    const bool columns_only = g.lattice_rank == 1 && std::fabs(g.lattice[0]) < 0.5;  // (0, t): courses
    if (rows && g.lattice_rank == 2) {
        // Rows first: the horizontal joints, then within each lattice row the vertical ones.
        const double y0 = t * joint_phase(values, w, h, std::max(4, int(std::lround(t))),
                                          [&](double, double y) { return fraction(y / t); });
        fit.joint_y = y0;
        fit.joint_x = p * joint_phase(values, w, h, std::max(4, int(std::lround(p))), [&](double x, double y) {
                          return fraction((x - sh * std::floor((y - y0) / t)) / p);
                      });
    } else if (rows) {
        fit.joint_x = p * joint_phase(values, w, h, std::max(4, int(std::lround(p))),
                                      [&](double x, double) { return fraction(x / p); });
    } else if (columns_only) {
        t = std::fabs(g.lattice[1]);
        fit.joint_y = t * joint_phase(values, w, h, std::max(4, int(std::lround(t))),
                                      [&](double, double y) { return fraction(y / t); });
    }
    return fit;
}

ShiftFit fit_shift(const ShiftRepeats& repeats, int w, int h, double spacing) {
    ShiftFit fit;
    ShiftGrid& g = fit.grid;
    g = repeats.lattice;
    fit.correlation[0] = repeats.correlation[0], fit.correlation[1] = repeats.correlation[1];
    // The cells: kCellShare of the shorter side, less where the margins (Catmull-Rom's reach and
    // the rounding to texels; shift_frame()) would leave the read centres a range under
    // kReadRange of the side.
    const double side = std::min(w, h);
    const double margin = 2.0 * spacing + 0.5;
    const double target = std::max(
        1.0,
        std::floor(std::min(kCellShare * side, (side * (1.0 - kReadRange) - 2.0 * margin) / (1.0 + kShiftTransition))));
    auto free_axes = [&] {
        g.cell_x = g.cell_y = float(target);
        g.origin_x = g.origin_y = g.shear = g.quantum = 0;
        g.fade_x = g.fade_y = kShiftTransition;
    };
    free_axes();
    // A lattice along the axes: cells of whole periods, their borders on the joints, the rows'
    // stagger in whole periods along the bond (docs/method.md, section 12).
    double p = 0, sh = 0, t = 0;
    const bool rows = g.lattice_rank > 0 && row_basis(g, p, sh, t);
    const bool columns_only = g.lattice_rank == 1 && std::fabs(g.lattice[0]) < 0.5;  // (0, t): courses
    std::string aligned = "";
    if (rows && g.lattice_rank == 2) {
        // Rows first: the horizontal joints, then within each lattice row the vertical ones.
        const double y0 = repeats.joint_y, x0 = repeats.joint_x;
        const bool sheared = sh > 0.5 && sh < p - 0.5;
        const double m = std::max(1.0, std::round(target / p)),
                     n = sheared ? 1.0 : std::max(1.0, std::round(target / t));
        g.cell_x = float(m * p), g.cell_y = float(n * t);
        g.origin_x = float(fraction(x0 / g.cell_x) * g.cell_x), g.origin_y = float(fraction(y0 / g.cell_y) * g.cell_y);
        g.shear = float(fraction(n * (sheared ? sh : 0.0) / g.cell_x) * g.cell_x), g.quantum = float(p);
        g.fade_x = float(std::min(double(kShiftTransition), std::max(1.5, 0.15 * p) / g.cell_x));
        g.fade_y = float(std::min(double(kShiftTransition), std::max(1.5, 0.15 * t) / g.cell_y));
        aligned = "cells of whole tiles";
    } else if (rows) {
        // (p, 0): joints across x (planks side by side): columns of whole periods.
        const double x0 = repeats.joint_x;
        g.cell_x = float(std::max(1.0, std::round(target / p)) * p), g.quantum = float(p);
        g.origin_x = float(fraction(x0 / g.cell_x) * g.cell_x);
        g.fade_x = float(std::min(double(kShiftTransition), std::max(1.5, 0.15 * p) / g.cell_x));
        aligned = "columns of whole periods";
    } else if (columns_only) {
        // (0, t): courses along x: rows of whole periods.
        t = std::fabs(g.lattice[1]);
        const double y0 = repeats.joint_y;
        g.cell_y = float(std::max(1.0, std::round(target / t)) * t);
        g.origin_y = float(fraction(y0 / g.cell_y) * g.cell_y);
        g.fade_y = float(std::min(double(kShiftTransition), std::max(1.5, 0.15 * t) / g.cell_y));
        aligned = "rows of whole periods";
    }
    // The snapped read centres must find room in the range: a lattice whose cell does not fit
    // in it is dropped, with the alignment.
    const double range_x = w - (1.0 + g.fade_x) * g.cell_x - 2.0 * margin;
    const double range_y = h - (1.0 + g.fade_y) * g.cell_y - 2.0 * margin;
    const double reach_x = std::fabs(g.lattice[0]) + std::fabs(g.lattice[2]),
                 reach_y = std::fabs(g.lattice[1]) + std::fabs(g.lattice[3]);
    if (g.lattice_rank > 0 && (reach_x > range_x || reach_y > range_y)) {
        g.lattice_rank = 0;
        for (float& v : g.lattice) v = 0;
        fit.correlation[0] = fit.correlation[1] = 0;
        free_axes();
        aligned = "";
    }
    char text[240];
    if (g.lattice_rank == 0)
        std::snprintf(text, sizeof text, "shift cells %.0f px, no lattice", g.cell_x);
    else if (g.lattice_rank == 1)
        std::snprintf(text, sizeof text, "shift cells %.0f x %.0f px%s%s, lattice (%.1f, %.1f) (autocorrelation %.2f)",
                      g.cell_x, g.cell_y, aligned.empty() ? "" : " in ", aligned.c_str(), g.lattice[0], g.lattice[1],
                      fit.correlation[0]);
    else
        std::snprintf(text, sizeof text,
                      "shift cells %.0f x %.0f px%s%s, lattice (%.1f, %.1f), (%.1f, %.1f) (autocorrelation %.2f, %.2f)",
                      g.cell_x, g.cell_y, aligned.empty() ? "" : " in ", aligned.c_str(), g.lattice[0], g.lattice[1],
                      g.lattice[2], g.lattice[3], fit.correlation[0], fit.correlation[1]);
    fit.why = text;
    return fit;
}

ShiftFit fit_shift(const std::vector<float>& values, int w, int h, double spacing) {
    return fit_shift(find_repeats(values, w, h), w, h, spacing);
}

}  // namespace lrp
