// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/structure_table.h"

#include <algorithm>
#include <cmath>
#include <complex>

#include "src/core/constants.h"
#include "src/core/fft.h"
#include "src/eval/grid.h"
#include "src/eval/prefilter.h"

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
// table, of its constant), at most the raster's (it holds no finer detail).
uint32_t table_side(double period, double footprint, uint32_t raster) {
    const double wanted = std::min(double(raster), std::ceil(8.0 * period / footprint));
    return smooth_size(std::max<uint32_t>(8, uint32_t(wanted)));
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

}  // namespace

bool structure_table_wanted(const Structure& st, Footprint fp) { return st.present() && fp.active(); }

std::vector<StructureTable> make_structure_tables(const Structure& st, uint32_t width, uint32_t height,
                                                  const std::vector<Footprint>& footprints,
                                                  const std::vector<bool>& wanted) {
    std::vector<StructureTable> tables(footprints.size());
    if (std::none_of(wanted.begin(), wanted.end(), [](bool b) { return b; })) return tables;
    // Fourier coefficients of the raster; bin k is the frequency k / width.
    const int pw = int(st.samples_x), ph = int(st.samples_y);
    std::vector<Complex> in(st.samples.begin(), st.samples.end()), spectrum(in.size());
    Fft2d(pw, ph, false).transform(in.data(), spectrum.data());
    for (size_t f = 0; f < footprints.size(); ++f) {
        if (!wanted[f]) continue;
        // The same footprint side on both axes; K(f) per axis.
        const double w = std::max(footprints[f].x, footprints[f].y);
        StructureTable& t = tables[f];
        t.nx = table_side(width, w, st.samples_x), t.ny = table_side(height, w, st.samples_y);
        t.width = width, t.height = height;
        const int nx = int(t.nx), ny = int(t.ny);
        // Each coefficient that both grids hold, times K(f) (eq. M17); the rest are dropped
        // (their K is below 1e-12 where the table is coarser than the raster: it holds 4
        // footprints' worth of cycles per axis). A raster's Nyquist bin (even counts) is split
        // between +-N/2 where the table is finer, so the table stays real.
        std::vector<Complex> cropped(size_t(nx) * ny, Complex(0, 0)), out(cropped.size());
        for (int ky = 0; ky < ph; ++ky) {
            const int sy = signed_bin(ky, ph);
            if (2 * std::abs(sy) > ny || (2 * std::abs(sy) == ny && ny < ph)) continue;
            for (int kx = 0; kx < pw; ++kx) {
                const int sx = signed_bin(kx, pw);
                if (2 * std::abs(sx) > nx || (2 * std::abs(sx) == nx && nx < pw)) continue;
                const float h =
                    footprint_attenuation(footprints[f], float(sx) / float(width), float(sy) / float(height));
                if (h == 0.0f) continue;
                const Complex c = spectrum[size_t(ky) * pw + kx] * (h / float(double(pw) * ph));
                // A Nyquist bin of the raster stands for +-N/2: in a finer table, half to each.
                const bool split_x = 2 * sx == pw && nx > pw, split_y = 2 * sy == ph && ny > ph;
                const float share = (split_x ? 0.5f : 1.0f) * (split_y ? 0.5f : 1.0f);
                for (int mx = 0; mx <= int(split_x); ++mx)
                    for (int my = 0; my <= int(split_y); ++my) {
                        const int ux = mx ? -sx : sx, uy = my ? -sy : sy;
                        cropped[size_t((uy + ny) % ny) * nx + size_t((ux + nx) % nx)] += c * share;
                    }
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
#if defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
TableTaps
table_taps(double x, uint32_t samples, double period, bool slopes) {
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

float structure_table_value(const RasterRef& t, double x, double y, float* gradient) {
    const bool slopes = gradient != nullptr;
    const TableTaps tx = table_taps(x, t.nx, t.width, slopes), ty = table_taps(y, t.ny, t.height, slopes);
    if (gradient) table_gradient(t, tx, ty, gradient);
    return table_value(t, tx, ty);
}

}  // namespace lrp
