// SPDX-License-Identifier: BSD-3-Clause
#include "analysis/structure_fit.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "eval/structure_value.h"
#include "core/constants.h"
#include "core/fft.h"
#include "core/window.h"

namespace lrp {

StructureSplit split_structure(const std::vector<float>& y0, int w, int h, double r) {
    const size_t n = size_t(w) * h;
    std::vector<Complex> in(n), spec(n);
    for (size_t i = 0; i < n; ++i) in[i] = Complex(y0[i], 0.0f);
    Fft2d(w, h, false).transform(in.data(), spec.data());

    std::vector<double> e(n);
    double total = 0;
    for (size_t i = 0; i < n; ++i) total += e[i] = i ? std::norm(spec[i]) : 0.0;
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return e[a] > e[b]; });

    std::vector<char> in_r(n, 0);
    double kept = 0;
    size_t count = 0;
    const double target = std::clamp(r, 0.0, 1.0) * total;
    for (uint32_t i : order) {
        if (r < 1.0 && kept >= target) break;
        if (in_r[i] || e[i] <= 0) continue;
        // Its conjugate bin -k: the structure image stays real.
        const int kx = int(i % w), ky = int(i / w);
        const size_t j = size_t((h - ky) % h) * w + size_t((w - kx) % w);
        in_r[i] = 1, kept += e[i], ++count;
        if (j != i) in_r[j] = 1, kept += e[j], ++count;
    }
    for (size_t i = 0; i < n; ++i)
        if (!in_r[i]) spec[i] = Complex(0, 0);
    Fft2d(w, h, true).transform(spec.data(), in.data());

    StructureSplit out;
    out.structure.resize(n);
    out.residual.resize(n);
    const float inv = 1.0f / float(n);
    double energy = 0;
    for (size_t i = 0; i < n; ++i) {
        out.structure[i] = in[i].real() * inv;
        out.residual[i] = y0[i] - out.structure[i];
        energy += double(out.structure[i]) * out.structure[i];
    }
    out.energy = energy / double(n);
    out.region_fraction = double(count) / double(n);
    return out;
}

namespace {

// One axis of a block's support: pixels [origin, origin + size) of the period (wrapped), with the
// block's blending weight at each. A block alone on its axis spans the period, periodically.
struct AxisPatch {
    int origin = 0, size = 0;
    bool periodic = false;  // the block is the whole period on this axis: exact DFT frequencies
    double centre = 0;
    std::vector<double> weight;  // squared window: the block's share in the blend (eq. M11)
};

AxisPatch axis_patch(int period, uint32_t blocks, uint32_t b) {
    AxisPatch p;
    const double side = double(period) / blocks;
    p.centre = (b + 0.5) * side;
    if (blocks == 1) {
        p.origin = 0, p.size = period, p.periodic = true;
        p.weight.assign(size_t(period), 1.0);
        return p;
    }
    // Pixels whose centres (i + 1/2) lie inside the window's support (centre - side, centre + side).
    p.origin = int(std::floor(p.centre - side - 0.5)) + 1;
    const int last = int(std::ceil(p.centre + side - 0.5)) - 1;
    p.size = last - p.origin + 1;
    for (int i = 0; i < p.size; ++i) {
        const double w = window_1d(float((p.origin + i + 0.5 - p.centre) / side));
        p.weight.push_back(w * w);
    }
    return p;
}

int signed_bin(int k, int n) { return k <= n / 2 ? k : k - n; }

// Per-thread FFT plans, keyed by size.
struct PlanCache {
    std::map<std::pair<int, int>, std::unique_ptr<Fft2d>> plans;
    const Fft2d& get(int w, int h) {
        auto& p = plans[{w, h}];
        if (!p) p = std::make_unique<Fft2d>(w, h, false);
        return *p;
    }
};

// Sub-bin peak position from three magnitudes (parabola through log |X|: exact for a Gaussian
// peak, which a tapered window's main lobe nearly is).
double refine_peak(double left, double centre, double right) {
    const double l = std::log(left + 1e-300), c = std::log(centre + 1e-300),
                 r = std::log(right + 1e-300);
    const double den = l - 2 * c + r;
    if (!(den < 0)) return 0.0;
    return std::clamp(0.5 * (l - r) / den, -0.5, 0.5);
}

// Solves the SPD system a x = b (n x n, row-major) in place by Cholesky with a small ridge.
void solve_spd(std::vector<double>& a, std::vector<double>& b, int n) {
    double trace = 0;
    for (int i = 0; i < n; ++i) trace += a[size_t(i) * n + i];
    const double ridge = 1e-9 * trace / std::max(n, 1) + 1e-300;
    for (int i = 0; i < n; ++i) a[size_t(i) * n + i] += ridge;
    for (int j = 0; j < n; ++j) {
        double d = a[size_t(j) * n + j];
        for (int k = 0; k < j; ++k) d -= a[size_t(j) * n + k] * a[size_t(j) * n + k];
        d = std::sqrt(std::max(d, 1e-300));
        a[size_t(j) * n + j] = d;
        for (int i = j + 1; i < n; ++i) {
            double v = a[size_t(i) * n + j];
            for (int k = 0; k < j; ++k) v -= a[size_t(i) * n + k] * a[size_t(j) * n + k];
            a[size_t(i) * n + j] = v / d;
        }
    }
    for (int i = 0; i < n; ++i) {
        double v = b[i];
        for (int k = 0; k < i; ++k) v -= a[size_t(i) * n + k] * b[k];
        b[i] = v / a[size_t(i) * n + i];
    }
    for (int i = n - 1; i >= 0; --i) {
        double v = b[i];
        for (int k = i + 1; k < n; ++k) v -= a[size_t(k) * n + i] * b[k];
        b[i] = v / a[size_t(i) * n + i];
    }
}

// One block's support: the structure image over the patch (wrapped), its blending weights, and
// the atoms matching pursuit finds on it.
struct BlockFit {
    int nx = 0, ny = 0;
    size_t np = 0;
    std::vector<double> target, weight, residual;
    std::vector<double> fxs, fys;            // atom frequencies, cycles per pixel
    std::vector<std::vector<double>> basis;  // cos and sin of each atom over the patch
    std::vector<double> coef;                // a, b of each atom (a cos + b sin)
};

BlockFit gather_block(const std::vector<float>& img, int w, int h, const AxisPatch& px, const AxisPatch& py) {
    BlockFit b;
    b.nx = px.size, b.ny = py.size, b.np = size_t(b.nx) * b.ny;
    b.target.resize(b.np), b.weight.resize(b.np), b.residual.resize(b.np);
    for (int j = 0; j < b.ny; ++j) {
        const int sy = ((py.origin + j) % h + h) % h;
        for (int i = 0; i < b.nx; ++i) {
            const int sx = ((px.origin + i) % w + w) % w;
            const size_t k = size_t(j) * b.nx + i;
            b.target[k] = b.residual[k] = img[size_t(sy) * w + sx];
            b.weight[k] = px.weight[i] * py.weight[j];
        }
    }
    return b;
}

// The strongest peak of the FFT of the weighted residual over the half plane, refined below the
// bin on non-periodic axes; false when the residual is zero.
bool strongest_peak(const BlockFit& b, const AxisPatch& px, const AxisPatch& py, const Fft2d& fft,
                    std::vector<Complex>& in, std::vector<Complex>& out, double& fx, double& fy) {
    const int nx = b.nx, ny = b.ny;
    for (size_t k = 0; k < b.np; ++k) in[k] = Complex(float(b.weight[k] * b.residual[k]), 0.0f);
    fft.transform(in.data(), out.data());
    size_t best = 0;
    double best_e = -1;
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const size_t self = size_t(j) * nx + i;
            const size_t conj = size_t((ny - j) % ny) * nx + size_t((nx - i) % nx);
            if (conj < self) continue;  // half plane
            const double e = std::norm(out[self]);
            if (e > best_e) best_e = e, best = self;
        }
    if (!(best_e > 0)) return false;
    const int bi = int(best % nx), bj = int(best / nx);
    auto mag = [&](int i, int j) { return std::abs(out[size_t((j + ny) % ny) * nx + size_t((i + nx) % nx)]); };
    fx = signed_bin(bi, nx), fy = signed_bin(bj, ny);
    if (!px.periodic) fx += refine_peak(mag(bi - 1, bj), mag(bi, bj), mag(bi + 1, bj));
    if (!py.periodic) fy += refine_peak(mag(bi, bj - 1), mag(bi, bj), mag(bi, bj + 1));
    fx = std::clamp(fx / nx, -0.5, 0.5), fy = std::clamp(fy / ny, -0.5, 0.5);
    return true;
}

// Adds the atom of frequency (fx, fy): its single-atom weighted fit a cos + b sin, subtracted
// from the residual.
void add_atom(BlockFit& b, double fx, double fy) {
    const size_t np = b.np;
    std::vector<double> c(2 * np);
    double cc = 0, cs = 0, ss = 0, rc = 0, rs = 0;
    for (int j = 0; j < b.ny; ++j)
        for (int i = 0; i < b.nx; ++i) {
            const size_t k = size_t(j) * b.nx + i;
            const double th = 2 * kPiD * (fx * i + fy * j);
            const double co = std::cos(th), si = std::sin(th), wt = b.weight[k];
            c[k] = co, c[np + k] = si;
            cc += wt * co * co, cs += wt * co * si, ss += wt * si * si;
            rc += wt * b.residual[k] * co, rs += wt * b.residual[k] * si;
        }
    const double det = cc * ss - cs * cs;
    if (!(det > 1e-12 * (cc * ss + 1e-300))) {
        // Degenerate (DC or Nyquist): cosine only.
        const double a = cc > 0 ? rc / cc : 0;
        for (size_t k = 0; k < np; ++k) b.residual[k] -= a * c[k];
        b.coef.push_back(a), b.coef.push_back(0.0);
    } else {
        const double a = (rc * ss - rs * cs) / det, bb = (rs * cc - rc * cs) / det;
        for (size_t k = 0; k < np; ++k) b.residual[k] -= a * c[k] + bb * c[np + k];
        b.coef.push_back(a), b.coef.push_back(bb);
    }
    b.fxs.push_back(fx), b.fys.push_back(fy);
    b.basis.push_back(std::move(c));
}

// Joint weighted least squares over all atoms (2 unknowns each): normal equations as dot
// products of contiguous columns, so the compiler vectorises them. Replaces b.coef.
void joint_refit(BlockFit& b) {
    const size_t np = b.np;
    const int dim = 2 * int(b.basis.size());
    std::vector<double> ata(size_t(dim) * dim, 0.0), weighted(np);
    for (int p = 0; p < dim; ++p) {
        const double* bp = &b.basis[p / 2][(p % 2) * np];
        for (size_t k = 0; k < np; ++k) weighted[k] = bp[k] * b.weight[k];
        double sb = 0;
        for (size_t k = 0; k < np; ++k) sb += weighted[k] * b.target[k];
        b.coef[p] = sb;
        for (int q = 0; q <= p; ++q) {
            const double* bq = &b.basis[q / 2][(q % 2) * np];
            double sq = 0;
            for (size_t k = 0; k < np; ++k) sq += weighted[k] * bq[k];
            ata[size_t(p) * dim + q] = ata[size_t(q) * dim + p] = sq;
        }
    }
    if (dim > 0) solve_spd(ata, b.coef, dim);
}

// The atoms as the model's terms (fx, fy, amplitude, phase in cycles from the block centre);
// unused terms are 0.
void encode_terms(const BlockFit& b, const AxisPatch& px, const AxisPatch& py, uint32_t cosines, float* terms) {
    for (uint32_t t = 0; t < cosines; ++t) {
        float* o = terms + 4 * t;
        if (t >= b.basis.size()) {
            o[0] = o[1] = o[2] = o[3] = 0.0f;
            continue;
        }
        const double a = b.coef[2 * t], s = b.coef[2 * t + 1];
        // a cos(th) + s sin(th) = A cos(th + phi), phi = -atan2(s, a); th = 2 pi f.n with n the
        // patch pixel index, n = (pos - centre) + (centre - origin - 1/2): rebase to the centre.
        double phase = -std::atan2(s, a) / (2 * kPiD) + b.fxs[t] * (px.centre - px.origin - 0.5) +
                       b.fys[t] * (py.centre - py.origin - 0.5);
        phase -= std::floor(phase);
        o[0] = float(b.fxs[t]);
        o[1] = float(b.fys[t]);
        o[2] = float(std::sqrt(a * a + s * s));
        o[3] = float(phase);
        if (!(o[3] < 1.0f)) o[3] = 0.0f;  // rounding up to 1.0f
    }
}

// Weighted matching pursuit (eq. M10): `cosines` times, take the strongest peak of the FFT of the
// weighted residual, fit it, subtract it; then (if `joint`) refit all amplitudes and phases
// jointly by weighted least squares. The weights are the block's blending weights, so the block
// is accurate where it is used.
void fit_block(const std::vector<float>& img, int w, int h, const AxisPatch& px, const AxisPatch& py,
               uint32_t cosines, bool joint, PlanCache& cache, float* terms) {
    BlockFit b = gather_block(img, w, h, px, py);
    const Fft2d& fft = cache.get(b.nx, b.ny);
    std::vector<Complex> in(b.np), out(b.np);
    for (uint32_t t = 0; t < cosines; ++t) {
        double fx, fy;
        if (!strongest_peak(b, px, py, fft, in, out, fx, fy)) break;
        add_atom(b, fx, fy);
    }
    if (joint) joint_refit(b);
    encode_terms(b, px, py, cosines, terms);
}

double mean_square(const std::vector<float>& v) {
    double s = 0;
    for (float x : v) s += double(x) * x;
    return v.empty() ? 0.0 : s / double(v.size());
}

double relative_error(const Structure& st, const std::vector<float>& img, int w, int h) {
    // Rows in parallel, their sums added in row order: the same value at any thread count (the
    // stop rule compares it, so the model must not depend on the scheduling).
    std::vector<double> row_err(size_t(h), 0.0), row_ref(size_t(h), 0.0);
    tbb::parallel_for(0, h, [&](int j) {
        double err = 0, ref = 0;
        for (int i = 0; i < w; ++i) {
            const double v = img[size_t(j) * w + i];
            const double d = structure_value(st, uint32_t(w), uint32_t(h), i + 0.5, j + 0.5) - v;
            err += d * d;
            ref += v * v;
        }
        row_err[size_t(j)] = err, row_ref[size_t(j)] = ref;
    });
    double err = 0, ref = 0;
    for (int j = 0; j < h; ++j) err += row_err[size_t(j)], ref += row_ref[size_t(j)];
    return ref > 0 ? std::sqrt(err / ref) : 0.0;
}

}  // namespace

double BlockOptions::goal() const {
    return std::min(tolerance * reference_rms, peak * std::pow(10.0, -min_psnr_db / 20.0));
}

std::vector<float> structure_reconstruction(const Structure& st, int w, int h) {
    std::vector<float> out(size_t(w) * h);
    tbb::parallel_for(0, h, [&](int j) {
        for (int i = 0; i < w; ++i)
            out[size_t(j) * w + i] = float(structure_value(st, uint32_t(w), uint32_t(h), i + 0.5, j + 0.5));
    });
    return out;
}

void fit_structure_blocks(const std::vector<float>& img, int w, int h, uint32_t cosines,
                          const BlockOptions& opt, Structure& out) {
    // One block per period on the shorter side, square-ish blocks on the longer one.
    const int shorter = std::min(w, h);
    uint32_t bx = uint32_t(std::max(1L, std::lround(double(w) / shorter)));
    uint32_t by = uint32_t(std::max(1L, std::lround(double(h) / shorter)));
    out.cosines = cosines;
    const double structure_rms = std::sqrt(mean_square(img));
    const double goal = opt.goal();
    for (uint32_t halvings = 0;; ++halvings) {
        Structure st = out;
        st.blocks_x = bx, st.blocks_y = by, st.halvings = halvings;
        st.terms.assign(st.block_count() * cosines * 4, 0.0f);
        // The greedy pass alone decides most levels; the joint least-squares refit (costly on
        // large blocks, it only lowers the error) runs when the level is close to the goal.
        auto fit = [&](bool joint) {
            tbb::enumerable_thread_specific<PlanCache> caches;
            tbb::parallel_for(size_t(0), st.block_count(), [&](size_t b) {
                const AxisPatch px = axis_patch(w, bx, uint32_t(b % bx));
                const AxisPatch py = axis_patch(h, by, uint32_t(b / bx));
                fit_block(img, w, h, px, py, cosines, joint, caches.local(),
                          &st.terms[b * cosines * 4]);
            });
            st.relative_error = float(relative_error(st, img, w, h));
        };
        fit(false);
        const double side = std::min(double(w) / bx, double(h) / by);
        const bool last = side / 2 < opt.min_side ||
                          st.block_count() * 4 * 4 * cosines > opt.max_terms || halvings >= 16;
        if (last || double(st.relative_error) * structure_rms <= 2.0 * goal) fit(true);
        out = std::move(st);
        if (last || double(out.relative_error) * structure_rms <= goal) break;
        bx *= 2, by *= 2;
    }
}

}  // namespace lrp
