// SPDX-License-Identifier: BSD-3-Clause
#include "eval/structure_table.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "core/constants.h"
#include "core/fft.h"
#include "eval/grid.h"
#include "eval/prefilter.h"

namespace lrp {

namespace {

// Smallest n >= m whose prime factors are 2, 3 and 5 (kissfft's fast radices).
uint32_t smooth_size(uint32_t m) {
    for (uint32_t n = std::max<uint32_t>(m, 1);; ++n) {
        uint32_t r = n;
        for (uint32_t p : {2U, 3U, 5U})
            while (r % p == 0) r /= p;
        if (r == 1) return n;
    }
}

// Samples per period on one axis: 8 per footprint width, and at least 8 (so that the 4 taps
// of an interpolation wrap at most once, and a footprint wider than the period still gets a
// table, of its constant).
uint32_t table_side(double period, double footprint) {
    return smooth_size(std::max<uint32_t>(8, uint32_t(std::ceil(8.0 * period / double(footprint)))));
}

// Signed frequency index of DFT bin k of n.
inline int signed_bin(int k, int n) { return k <= n / 2 ? k : k - n; }

// Catmull-Rom weights of the samples at -1, 0, 1, 2 around fraction t.
inline void catmull_rom(float t, float w[4]) {
    const float t2 = t * t, t3 = t2 * t;
    w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
    w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
    w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
    w[3] = 0.5f * (t3 - t2);
}

// Their derivatives with respect to t.
inline void catmull_rom_slopes(float t, float w[4]) {
    const float t2 = t * t;
    w[0] = 0.5f * (-3.0f * t2 + 4.0f * t - 1.0f);
    w[1] = 0.5f * (9.0f * t2 - 10.0f * t);
    w[2] = 0.5f * (-9.0f * t2 + 8.0f * t + 1.0f);
    w[3] = 0.5f * (3.0f * t2 - 2.0f * t);
}

// scale weight[c] e^{2 pi i (f offset[c] + phase)} for each sample c of a block's axis: along a run
// of samples spaced `step` apart the phasor is rotated by e^{2 pi i f step} (one complex multiply
// instead of a sine and a cosine per sample), and computed afresh where the run wraps around the
// period.
void axis_phasors(const std::vector<double>& offset, const std::vector<double>& weight, float f, float phase,
                  double scale, double step, std::vector<float>& re, std::vector<float>& im) {
    const size_t n = offset.size();
    re.resize(n), im.resize(n);
    const std::complex<double> turn = std::polar(1.0, kTwoPiD * double(f) * step);
    std::complex<double> z;
    for (size_t c = 0; c < n; ++c) {
        if (c == 0 || std::fabs(offset[c] - offset[c - 1] - step) > 1e-9 * step)
            z = std::polar(1.0, kTwoPiD * (double(f) * offset[c] + phase));
        else
            z *= turn;
        const double w = scale * weight[c];
        re[c] = float(w * z.real()), im[c] = float(w * z.imag());
    }
}

// One axis of the period against one axis of the block grid: for each block column q, the
// samples its window touches, with the squared window weight and the offset from its centre.
struct BlockAxis {
    std::vector<std::vector<uint32_t>> sample;
    std::vector<std::vector<double>> weight, offset;
};
BlockAxis block_axis(double period, uint32_t samples, uint32_t blocks) {
    BlockAxis ax;
    ax.sample.resize(blocks), ax.weight.resize(blocks), ax.offset.resize(blocks);
    const double side = period / blocks;
    for (uint32_t i = 0; i < samples; ++i) {
        const GridPoint g = grid_point(0.5 + double(i) * period / samples, side);
        float w[2];
        window_pair(g.t, w[0], w[1]);
        for (int a = 0; a < 2; ++a) {
            const uint32_t q = uint32_t(((int64_t(g.k) + a) % blocks + blocks) % blocks);
            ax.sample[q].push_back(i);
            ax.weight[q].push_back(double(w[a]) * w[a]);
            ax.offset[q].push_back((double(g.t) - a) * side);
        }
    }
    return ax;
}

}  // namespace

uint32_t period_samples(uint32_t size) { return smooth_size(size); }

std::vector<float> structure_period(const Structure& st, uint32_t width, uint32_t height, uint32_t samples_x,
                                    uint32_t samples_y) {
    std::vector<float> out(size_t(samples_x) * samples_y, 0.0f);
    if (!st.present()) return out;
    // cos(2 pi (fx dx + fy dy + phi)) = Re(e^{2 pi i (fx dx + phi)} e^{2 pi i fy dy}): per block and
    // term, a column phasor times a row phasor, each with its squared window weight (M11).
    const BlockAxis ax = block_axis(width, samples_x, st.blocks_x), ay = block_axis(height, samples_y, st.blocks_y);
    std::vector<float> cr, ci, rr, ri;
    for (uint32_t by = 0; by < st.blocks_y; ++by)
        for (uint32_t bx = 0; bx < st.blocks_x; ++bx) {
            const float* t = &st.terms[(size_t(by) * st.blocks_x + bx) * st.cosines * 4];
            const size_t nc = ax.sample[bx].size(), nr = ay.sample[by].size();
            for (uint32_t j = 0; j < st.cosines; ++j, t += 4) {
                if (t[2] == 0.0f) continue;
                cr.resize(nc), ci.resize(nc), rr.resize(nr), ri.resize(nr);
                axis_phasors(ax.offset[bx], ax.weight[bx], t[0], t[3], double(t[2]), double(width) / samples_x, cr, ci);
                axis_phasors(ay.offset[by], ay.weight[by], t[1], 0.0f, 1.0, height / double(samples_y), rr, ri);
                for (size_t r = 0; r < nr; ++r) {
                    float* row = &out[size_t(ay.sample[by][r]) * samples_x];
                    const uint32_t* cols = ax.sample[bx].data();
                    const float br = rr[r], bi = ri[r];
                    for (size_t c = 0; c < nc; ++c) row[cols[c]] += cr[c] * br - ci[c] * bi;
                }
            }
        }
    return out;
}

bool structure_table_wanted(const Structure& st, uint32_t width, uint32_t height, Footprint fp) {
    if (!st.present() || !fp.active()) return false;
    if (uint64_t(period_samples(width)) * period_samples(height) > kMaxPeriodSamples) return false;
    const double block = std::min(double(width) / st.blocks_x, double(height) / st.blocks_y);
    const double w = std::max(fp.x, fp.y);
    return block < 8.0 * w && table_side(width, w) <= kMaxTableSide && table_side(height, w) <= kMaxTableSide;
}

std::vector<StructureTable> make_structure_tables(const std::vector<float>& period, uint32_t samples_x,
                                                  uint32_t samples_y, uint32_t width, uint32_t height,
                                                  const std::vector<Footprint>& footprints,
                                                  const std::vector<bool>& wanted) {
    std::vector<StructureTable> tables(footprints.size());
    if (std::none_of(wanted.begin(), wanted.end(), [](bool b) { return b; })) return tables;
    // Fourier coefficients of the period's samples; bin k is the frequency k / width.
    const int pw = int(samples_x), ph = int(samples_y);
    std::vector<Complex> in(period.begin(), period.end()), spectrum(in.size());
    Fft2d(pw, ph, false).transform(in.data(), spectrum.data());
    for (size_t f = 0; f < footprints.size(); ++f) {
        if (!wanted[f]) continue;
        // The same footprint side on both axes as structure_table_wanted(); K(f) per axis.
        const double w = std::max(footprints[f].x, footprints[f].y);
        StructureTable& t = tables[f];
        t.nx = table_side(width, w), t.ny = table_side(height, w);
        t.width = width, t.height = height;
        const int nx = int(t.nx), ny = int(t.ny);
        // Each coefficient that both grids hold, times K(f) (eq. M17); the rest are dropped
        // (their K is below 1e-12: the table holds 4 footprints' worth of cycles per axis).
        std::vector<Complex> cropped(size_t(nx) * ny, Complex(0, 0)), out(cropped.size());
        for (int ky = 0; ky < ph; ++ky) {
            const int sy = signed_bin(ky, ph);
            if (2 * std::abs(sy) >= ny) continue;
            for (int kx = 0; kx < pw; ++kx) {
                const int sx = signed_bin(kx, pw);
                if (2 * std::abs(sx) >= nx) continue;
                const float h = footprint_attenuation(footprints[f], float(sx) / float(width), float(sy) / float(height));
                if (h == 0.0f) continue;
                cropped[size_t((sy + ny) % ny) * nx + size_t((sx + nx) % nx)] =
                    spectrum[size_t(ky) * pw + kx] * (h / float(double(pw) * ph));
            }
        }
        Fft2d(nx, ny, true).transform(cropped.data(), out.data());
        t.values.resize(out.size());
        for (size_t i = 0; i < out.size(); ++i) t.values[i] = out[i].real();
    }
    return tables;
}

// Per pixel and shifted copy of a coarse view: cloned by GCC for x86-64-v3 (one rounding
// instruction per floor, where the baseline calls libm), resolved by CPU feature level. A scalar
// function of exact operations: every clone computes the same bits.
__attribute__((target_clones("arch=x86-64-v3", "default")))
TableTaps table_taps(double x, uint32_t samples, double period, bool slopes) {
    // Sample coordinate, wrapped to the period: sample s sits at 0.5 + s period / samples. The
    // wrap subtracts a whole number of periods, exact in double, so the fraction is unchanged.
    const double n = samples;
    double u = (x - 0.5) * (n / period);
    u -= n * std::floor(u * (1.0 / n));
    u = u < 0.0 ? u + n : u >= n ? u - n : u;  // the reciprocal's rounding, at the edges
    const double fu = std::floor(u);
    TableTaps taps;
    const float t = float(u - fu);
    catmull_rom(t, taps.weight);
    if (slopes) {
        catmull_rom_slopes(t, taps.slope);
        const float du = float(n / period);  // du / dx
        for (float& s : taps.slope) s *= du;
    } else {
        for (float& s : taps.slope) s = 0.0f;
    }
    // Each index wrapped once (no integer division per tap).
    int64_t first = int64_t(fu) - 1;
    if (first < 0) first += samples;
    for (int a = 0; a < 4; ++a)
        taps.index[a] = uint32_t(first + a < int64_t(samples) ? first + a : first + a - int64_t(samples));
    return taps;
}

float structure_table_value(const StructureTable& t, double x, double y, float* gradient) {
    const bool slopes = gradient != nullptr;
    const TableTaps tx = table_taps(x, t.nx, t.width, slopes), ty = table_taps(y, t.ny, t.height, slopes);
    if (gradient) table_gradient(t, tx, ty, gradient);
    return table_value(t, tx, ty);
}

}  // namespace lrp
