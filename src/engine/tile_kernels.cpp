// SPDX-License-Identifier: BSD-3-Clause
// The kernels' bodies, each always inlined into one function per instruction-set path (isa.h), so
// every loop vectorises at its path's width from the same source.
#include "src/engine/tile_kernels.h"

#include <cmath>
#include <cstring>

#include "src/core/assert.h"
#include "src/core/constants.h"
#include "src/core/hash.h"
#include "src/core/trig.h"
#include "src/core/window.h"
#include "src/engine/isa.h"

namespace lrp {

namespace {

// ---- Trigonometry in cycles

// cos(2 pi p) and sin(2 pi p) from core/trig.h's polynomials in cycles (the reduction of
// cos_cycles() and sin_cycles(), shared by the pair), Horner steps as explicit FMAs so every path
// rounds alike: no octant selects; within 1.1e-8 of the true values before float rounding and
// 3.7e-7 after it (tile_kernels_test.cpp). The
// separable factors and the row recurrence (row_factors) use it; the direct kernels use trig.h's
// own functions, which give the reference's bits.
LRP_INLINE void phasor(float p, float& co, float& si) {
    const float u = p - __builtin_truncf(p);  // float(int(p)) for the arguments here, in one instruction
    const float w = __builtin_fabsf(u);
    const float t = w - 0.5f;
    const float s = t * t;
    constexpr const float* kc = kCosCyclesPoly;
    constexpr const float* ks = kSinCyclesPoly;
    const float c = std::fma(
        std::fma(std::fma(std::fma(std::fma(std::fma(kc[0], s, kc[1]), s, kc[2]), s, kc[3]), s, kc[4]), s, kc[5]), s,
        kc[6]);
    const float n = std::fma(
        std::fma(std::fma(std::fma(std::fma(std::fma(ks[0], s, ks[1]), s, ks[2]), s, ks[3]), s, ks[4]), s, ks[5]), s,
        ks[6]);
    const float v = t * n;
    co = -c;
    si = u < 0.0f ? v : -v;
}

// ---- Bodies

LRP_INLINE void phasors_body(const float* p, float* co, float* si, int n) {
    for (int i = 0; i < n; ++i) phasor(p[i], co[i], si[i]);
}

// The factors of kTerms terms over `stride` columns, in one loop (independent phasors in flight:
// one term's two or three vectors alone leave the FMA units waiting on the polynomials' chains);
// kPhase: with the terms' phases (without, the argument is f offset alone: adding 0 would turn
// -0 into +0). Restrict: the outputs never alias the inputs, which lets the loop vectorise
// without runtime alias checks. Each term's values are those of the term alone.
template <bool kSlope, bool kPhase, int kTerms>
LRP_INLINE void term_factors(int stride, const float* f, const float* a, const float* ph,
                             const float* __restrict weight, const float* __restrict slope,
                             const float* __restrict offset, float* __restrict re, float* __restrict im,
                             float* __restrict dre, float* __restrict dim) {
    float spin[kTerms];  // d/dx of the phase, radians
    for (int t = 0; t < kTerms; ++t) spin[t] = kTwoPi * f[t];
    for (int c = 0; c < stride; ++c)
        for (int t = 0; t < kTerms; ++t) {
            const size_t at = size_t(t) * stride + c;
            float co, si;
            phasor(kPhase ? f[t] * offset[c] + ph[t] : f[t] * offset[c], co, si);
            const float w = a[t] * weight[c];
            re[at] = w * co, im[at] = w * si;
            if (kSlope) {
                // a (w' + 2 pi i f w) e^{i theta}.
                const float ds = a[t] * slope[c], dw = spin[t] * w;
                dre[at] = ds * co - dw * si, dim[at] = ds * si + dw * co;
            }
        }
}

template <bool kSlope, bool kPhase>
LRP_INLINE void cell_factors_terms(int terms, int stride, const float* amp, const float* freq, const float* phase,
                                   const float* weight, const float* slope, const float* offset, float* re, float* im,
                                   float* dre, float* dim) {
    // Whole AVX2 vectors (stride is a multiple of kFactorLanes); on AVX-512 a last half vector.
    // Terms two at a time, then the odd one.
    int j = 0;
    for (; j < terms; j += 2) {
        const int n = terms - j < 2 ? 1 : 2;
        const size_t row = size_t(j) * stride;
        float a[2], f[2] = {freq[j], n == 2 ? freq[j + 1] : 0.0f}, ph[2] = {0.0f, 0.0f};
        for (int t = 0; t < 2; ++t) a[t] = amp && t < n ? amp[j + t] : 1.0f;
        if (kPhase) ph[0] = phase[j], ph[1] = n == 2 ? phase[j + 1] : 0.0f;
        float* dr = kSlope ? dre + row : nullptr;
        float* di = kSlope ? dim + row : nullptr;
        if (n == 2)
            term_factors<kSlope, kPhase, 2>(stride, f, a, ph, weight, slope, offset, re + row, im + row, dr, di);
        else
            term_factors<kSlope, kPhase, 1>(stride, f, a, ph, weight, slope, offset, re + row, im + row, dr, di);
    }
}

template <bool kSlope>
LRP_INLINE void cell_factors_body(int terms, int stride, const float* amp, const float* freq, const float* phase,
                                  const float* weight, const float* slope, const float* offset, float* re, float* im,
                                  float* dre, float* dim) {
    if (phase)
        cell_factors_terms<kSlope, true>(terms, stride, amp, freq, phase, weight, slope, offset, re, im, dre, dim);
    else
        cell_factors_terms<kSlope, false>(terms, stride, amp, freq, phase, weight, slope, offset, re, im, dre, dim);
}

// One row of row_factors: kChunk terms' rotated values z times the row's weight, and their
// derivatives (slope + 2 pi i f w) z.
template <bool kSlope, int kChunk>
LRP_INLINE void store_row_factors(float w, float ds, const float* spin, const float* zr, const float* zi,
                                  float* __restrict re, float* __restrict im, float* __restrict dre,
                                  float* __restrict dim) {
    for (int k = 0; k < kChunk; ++k) {
        re[k] = w * zr[k], im[k] = w * zi[k];
        if (kSlope) {
            const float dw = spin[k] * w;
            dre[k] = ds * zr[k] - dw * zi[k], dim[k] = ds * zi[k] + dw * zr[k];
        }
    }
}

// z e^{+-i theta}, lane by lane: forwards (kBack false) or backwards.
template <bool kBack, int kChunk>
LRP_INLINE void turn(float* zr, float* zi, const float* sr, const float* si) {
    for (int k = 0; k < kChunk; ++k) {
        const float a = zr[k], b = zi[k];
        zr[k] = kBack ? std::fma(a, sr[k], b * si[k]) : std::fma(a, sr[k], -(b * si[k]));
        zi[k] = kBack ? std::fma(b, sr[k], -(a * si[k])) : std::fma(a, si[k], b * sr[k]);
    }
}

// One chunk of terms at a time, its rotations kept in registers across a segment's rows.
template <bool kSlope>
LRP_INLINE void row_factors_body(int terms, int jstride, const float* __restrict freq, float step, int segments,
                                 const RowSegment* segment, const float* weight, const float* slope, float* re,
                                 float* im, float* dre, float* dim) {
    constexpr int kChunk = kAccumulateLanes;
    for (int j0 = 0; j0 < terms; j0 += kChunk) {
        float sr[kChunk], si[kChunk], spin[kChunk];  // the turn per row; d/dx of the phase, radians
        for (int k = 0; k < kChunk; ++k) phasor(freq[j0 + k] * step, sr[k], si[k]), spin[k] = kTwoPi * freq[j0 + k];
        for (int g = 0; g < segments; ++g) {
            const RowSegment& a = segment[g];
            float ar[kChunk], ai[kChunk], zr[kChunk], zi[kChunk];
            for (int k = 0; k < kChunk; ++k) phasor(freq[j0 + k] * a.offset, ar[k], ai[k]);
            for (int k = 0; k < kChunk; ++k) zr[k] = ar[k], zi[k] = ai[k];
            for (int r = a.anchor; r < a.end; ++r) {
                if (r > a.anchor) turn<false, kChunk>(zr, zi, sr, si);
                if (r < a.begin) continue;
                const size_t at = size_t(r) * jstride + j0;
                store_row_factors<kSlope, kChunk>(weight[r], kSlope ? slope[r] : 0.0f, spin, zr, zi, re + at, im + at,
                                                  kSlope ? dre + at : nullptr, kSlope ? dim + at : nullptr);
            }
            for (int k = 0; k < kChunk; ++k) zr[k] = ar[k], zi[k] = ai[k];
            for (int r = a.anchor - 1; r >= a.begin; --r) {
                turn<true, kChunk>(zr, zi, sr, si);
                if (r >= a.end) continue;
                const size_t at = size_t(r) * jstride + j0;
                store_row_factors<kSlope, kChunk>(weight[r], kSlope ? slope[r] : 0.0f, spin, zr, zi, re + at, im + at,
                                                  kSlope ? dre + at : nullptr, kSlope ? dim + at : nullptr);
            }
        }
    }
}

template <bool kGradient>
LRP_INLINE void cell_direct_body(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph,
                                 const float* ox, const float* oy, float* out, float* out_x, float* out_y) {
    // One vector of pixels at a time, its sums kept in registers across the terms.
    constexpr int kLanes = kAccumulateLanes;
    for (int p0 = 0; p0 < n; p0 += kLanes) {
        float v[kLanes] = {}, vx[kLanes] = {}, vy[kLanes] = {};
        for (int j = 0; j < terms; ++j) {
            const float a = amp[j], f = fx[j], g = fy[j], q = ph[j];
            const float spin = kTwoPi * a;
            // The reference's expression, term by term: a cos(2 pi (fx dx + fy dy + phi)).
            for (int k = 0; k < kLanes; ++k) {
                const float arg = f * ox[p0 + k] + g * oy[p0 + k] + q;
                v[k] = v[k] + a * cos_cycles(arg);
                if (kGradient) {
                    const float s = spin * sin_cycles(arg);
                    vx[k] = vx[k] - f * s, vy[k] = vy[k] - g * s;
                }
            }
        }
        for (int k = 0; k < kLanes; ++k) {
            out[p0 + k] = v[k];
            if (kGradient) out_x[p0 + k] = vx[k], out_y[p0 + k] = vy[k];
        }
    }
}

LRP_INLINE void cosine_draws_body(uint32_t key, uint32_t count, uint32_t* __restrict table, float* __restrict jx,
                                  float* __restrict jy, float* __restrict phase) {
    for (uint32_t j = 0; j < count; ++j) {
        const uint32_t h1 = cosine_hash(key, j), h2 = hash_u32(h1);
        table[j] = h1, jx[j] = hash_unit_low(h1), phase[j] = hash_unit_high(h2), jy[j] = hash_unit_low(h2);
    }
}

// grid_point() and window_pair() (window_pair_derivative()) of each position, in one loop the
// compiler vectorises: floor() is floor_exact() and the int32 conversion int32_t(int64_t()) for
// the cells callers pass (|cell| < 2^31); the window's cosines are trig.h's (branch-free).
template <bool kDerivatives>
LRP_INLINE void window_grid_body(int n, const double* __restrict pos, double side, float per_unit,
                                 int32_t* __restrict k, float* __restrict t, float* __restrict w_near,
                                 float* __restrict w_far, float* __restrict dw_near, float* __restrict dw_far) {
    for (int i = 0; i < n; ++i) {
        const double u = pos[i] / side - 0.5;
        const double f = std::floor(u);
        k[i] = int32_t(f);
        const float ti = float(u - f);
        t[i] = ti;
        if (!kDerivatives) {
            window_pair(ti, w_near[i], w_far[i]);
            continue;
        }
        float near_d, far_d;
        window_pair_derivative(ti, w_near[i], w_far[i], near_d, far_d);
        dw_near[i] = near_d * per_unit, dw_far[i] = far_d * per_unit;  // d/dx = d/dt / side
    }
}

// Table lookups lane by lane: one load per lane.
struct LaneLoads {
    const StratumRow& s;
    LRP_INLINE void operator()(uint32_t cosine, const uint32_t* entry, float* fx, float* fy, float* att) const {
        const float* table = s.frequency + size_t(cosine) * s.table_size * 2;
        const float* k_table = s.attenuation ? s.attenuation + size_t(cosine) * s.table_size : nullptr;
        for (int k = 0; k < kAccumulateLanes; ++k) {
            const uint32_t e = s.shift < 32U ? entry[k] >> s.shift : 0U;
            fx[k] = table[2 * e], fy[k] = table[2 * e + 1];
            att[k] = k_table ? k_table[e] : 1.0f;
        }
    }
};

// The AVX-512 lookup: a cosine's 32 x and 32 y values sit in four registers, and one two-source
// permute per coordinate picks 16 lanes' entries (vpermt2ps; GCC 12 emits no gathers here, and
// the lane-by-lane loads, stored as scalars and reloaded as a vector, stalled store forwarding).
// Written with GCC's generic vectors; instantiated in the AVX-512 path only.
typedef float Floats16 __attribute__((vector_size(64)));
typedef uint32_t Indices16 __attribute__((vector_size(64)));
struct PermuteLookup {
    const StratumRow& s;
    LRP_INLINE void operator()(uint32_t cosine, const uint32_t* entry, float* fx, float* fy, float* att) const {
        static_assert(kAccumulateLanes == 16 && kRowTable == 32, "one 16-lane permute over 32 entries");
        const float* t = s.split + size_t(cosine - s.first) * 3 * kRowTable;
        Indices16 e;
        std::memcpy(&e, entry, sizeof e);
        e = s.shift < 32U ? e >> s.shift : e & 0U;  // unsigned: a logical shift
        Floats16 x0, x1, y0, y1, k0, k1;
        std::memcpy(&x0, t, sizeof x0), std::memcpy(&x1, t + 16, sizeof x1);
        std::memcpy(&y0, t + 32, sizeof y0), std::memcpy(&y1, t + 48, sizeof y1);
        std::memcpy(&k0, t + 64, sizeof k0), std::memcpy(&k1, t + 80, sizeof k1);
        const Floats16 x = __builtin_shuffle(x0, x1, e), y = __builtin_shuffle(y0, y1, e);
        const Floats16 k = __builtin_shuffle(k0, k1, e);
        std::memcpy(fx, &x, sizeof x), std::memcpy(fy, &y, sizeof y), std::memcpy(att, &k, sizeof k);
    }
};

// Where a lane's row is on the stratum's grid: one row for every lane (stratum_row), or one per
// lane (stratum_points). The line's accessors ignore the lane, so its loops keep scalars.
struct LineRows {
    const RowLine& y;
    LRP_INLINE int32_t k(int) const { return y.k; }
    LRP_INLINE float t(int) const { return y.t; }
    LRP_INLINE float w(int b, int) const { return b ? y.w_far : y.w_near; }
    LRP_INLINE float dw(int b, int) const { return b ? y.dw_far : y.dw_near; }
};
struct LaneRows {
    const RowColumns& y;
    LRP_INLINE int32_t k(int c) const { return y.k[c]; }
    LRP_INLINE float t(int c) const { return y.t[c]; }
    LRP_INLINE float w(int b, int c) const { return b ? y.w_far[c] : y.w_near[c]; }
    LRP_INLINE float dw(int b, int c) const { return b ? y.dw_far[c] : y.dw_near[c]; }
};

// One cell per lane: the sums over the stratum's cosines of the cell with key key[k] at offset
// (dx[k], dy[k]) from its centre (eq. 1 before the window, cosine_draw() lane-wise, the
// reference's order), from 0, and with kGradient their gradient.
template <bool kFiltered, bool kGradient, class Lookup>
LRP_INLINE void cell_sums(const StratumRow& s, const uint32_t* key, const float* dx, const float* dy, float* out,
                          float* out_x, float* out_y, const Lookup& lookup) {
    constexpr int kLanes = kAccumulateLanes;
    // The sums in arrays of their own (registers), stored once: the outputs might alias the inputs.
    float local[kLanes] = {}, local_x[kLanes] = {}, local_y[kLanes] = {}, ox[kLanes], oy[kLanes];
    uint32_t keys[kLanes];
    for (int k = 0; k < kLanes; ++k) keys[k] = key[k], ox[k] = dx[k], oy[k] = dy[k];
    for (uint32_t j = 0; j < s.count; ++j) {
        const uint32_t cosine = s.first + j;
        const float amp = s.amplitude[cosine];
        // cosine_draw(key, j), lane-wise: the hashes (vectorised)...
        uint32_t entry[kLanes];
        float phase[kLanes], jx[kLanes], jy[kLanes], fx[kLanes], fy[kLanes], att[kLanes];
        for (int k = 0; k < kLanes; ++k) {
            const uint32_t h1 = cosine_hash(keys[k], j), h2 = hash_u32(h1);
            entry[k] = h1;
            jx[k] = hash_unit_low(h1);
            phase[k] = hash_unit_high(h2);
            jy[k] = hash_unit_low(h2);
        }
        // ... the table entries and their K (M17) ...
        lookup(cosine, entry, fx, fy, att);
        // ... and the cosines (vectorised).
        for (int k = 0; k < kLanes; ++k) {
            const float f = fx[k] + (jx[k] - 0.5f) * s.bin_width;
            const float g = fy[k] + (jy[k] - 0.5f) * s.bin_width;
            const float arg = f * ox[k] + g * oy[k] + phase[k];
            const float a_k = kFiltered ? amp * att[k] : amp;
            local[k] = local[k] + a_k * cos_cycles(arg);
            if (kGradient) {
                const float slope = kTwoPi * a_k * sin_cycles(arg);
                local_x[k] = local_x[k] - f * slope, local_y[k] = local_y[k] - g * slope;
            }
        }
    }
    for (int k = 0; k < kLanes; ++k) {
        out[k] = local[k];
        if (kGradient) out_x[k] = local_x[k], out_y[k] = local_y[k];
    }
}

template <bool kFiltered, bool kGradient, class Rows, class Lookup>
LRP_INLINE void stratum_row_lanes(const StratumRow& s, int n, const RowColumns& x, const Rows& y, float* out,
                                  float* out_x, float* out_y, const Lookup& lookup) {
    constexpr int kLanes = kAccumulateLanes;
    for (int c0 = 0; c0 < n; c0 += kLanes) {
        float sum[kLanes] = {}, sum_x[kLanes] = {}, sum_y[kLanes] = {};
        for (int b = 0; b < 2; ++b) {
            for (int a = 0; a < 2; ++a) {
                uint32_t key[kLanes];
                float dx[kLanes], dy[kLanes], local[kLanes], local_x[kLanes], local_y[kLanes];
                for (int k = 0; k < kLanes; ++k) {
                    const uint32_t row_key = cell_row_term(int32_t(uint32_t(y.k(c0 + k)) + uint32_t(b)));
                    key[k] = cell_key_from_base(s.key_base, int32_t(uint32_t(x.k[c0 + k]) + uint32_t(a)), row_key);
                    dx[k] = (x.t[c0 + k] - float(a)) * s.delta;
                    dy[k] = (y.t(c0 + k) - float(b)) * s.delta;
                }
                cell_sums<kFiltered, kGradient>(s, key, dx, dy, local, local_x, local_y, lookup);
                const float* w = a ? x.w_far : x.w_near;
                const float* dw = a ? x.dw_far : x.dw_near;
                for (int k = 0; k < kLanes; ++k) {
                    const float wy = y.w(b, c0 + k);
                    sum[k] = sum[k] + w[c0 + k] * wy * local[k];
                    if (kGradient) {
                        const float dwy = y.dw(b, c0 + k);
                        sum_x[k] = sum_x[k] + (dw[c0 + k] * wy * local[k] + w[c0 + k] * wy * local_x[k]);
                        sum_y[k] = sum_y[k] + (w[c0 + k] * dwy * local[k] + w[c0 + k] * wy * local_y[k]);
                    }
                }
            }
        }
        for (int k = 0; k < kLanes; ++k) {
            out[c0 + k] += sum[k];
            if (kGradient) out_x[c0 + k] += sum_x[k], out_y[c0 + k] += sum_y[k];
        }
    }
}

template <bool kGradient, class Rows, class Lookup>
LRP_INLINE void stratum_row_body(const StratumRow& s, int n, const RowColumns& x, const Rows& y, float* out,
                                 float* out_x, float* out_y, const Lookup& lookup) {
    if (s.attenuation)
        stratum_row_lanes<true, kGradient>(s, n, x, y, out, out_x, out_y, lookup);
    else
        stratum_row_lanes<false, kGradient>(s, n, x, y, out, out_x, out_y, lookup);
}

template <bool kFiltered, bool kGradient, class Lookup>
LRP_INLINE void cell_lanes_filtered(const StratumRow& s, int n, const uint32_t* key, const float* dx, const float* dy,
                                    float* local, float* local_x, float* local_y, const Lookup& lookup) {
    for (int c0 = 0; c0 < n; c0 += kAccumulateLanes)
        cell_sums<kFiltered, kGradient>(s, key + c0, dx + c0, dy + c0, local + c0, kGradient ? local_x + c0 : nullptr,
                                        kGradient ? local_y + c0 : nullptr, lookup);
}

template <bool kGradient, class Lookup>
LRP_INLINE void cell_lanes_body(const StratumRow& s, int n, const uint32_t* key, const float* dx, const float* dy,
                                float* local, float* local_x, float* local_y, const Lookup& lookup) {
    if (s.attenuation)
        cell_lanes_filtered<true, kGradient>(s, n, key, dx, dy, local, local_x, local_y, lookup);
    else
        cell_lanes_filtered<false, kGradient>(s, n, key, dx, dy, local, local_x, local_y, lookup);
}

// Register blocking: kRows rows x kLanes columns stay in registers across all terms; each term's
// column phasors are loaded once for the rows, and the rows are independent FMA chains (latency
// hidden). cols is a multiple of kLanes: callers pad the a* rows with zeros and the accumulator
// rows with slack. Two explicit FMAs per output, so every path rounds the same way and a pixel's
// value does not depend on its tile, nor on whether the gradient is computed beside it.
template <bool kGradient, int kRows>
LRP_INLINE void accumulate_block(float* acc, float* acc_x, float* acc_y, int stride, int r0, int nr, int c0, int cols,
                                 int terms, const TermFactors& f) {
    // Rows past nr start from row r0's sums (whole-row loads, no select per lane, so the block
    // stays in registers); they are never stored.
    constexpr int kCols = kAccumulateLanes;
    float v[kRows][kCols], vx[kRows][kCols], vy[kRows][kCols];
    for (int q = 0; q < kRows; ++q) {
        const size_t at = size_t(r0 + (q < nr ? q : 0)) * stride + c0;
        for (int k = 0; k < kCols; ++k) {
            v[q][k] = acc[at + k];
            if (kGradient) vx[q][k] = acc_x[at + k], vy[q][k] = acc_y[at + k];
        }
    }
    for (int j = 0; j < terms; ++j) {
        const size_t col = size_t(j) * cols + c0;
        const float *xr = f.ar + col, *xi = f.ai + col;
        const float *dxr = kGradient ? f.axr + col : nullptr, *dxi = kGradient ? f.axi + col : nullptr;
        // The block's rows of the row factors: whole blocks are readable (the rows past `rows`
        // pad the factors; their sums are never stored), so no row is selected here.
        for (int q = 0; q < kRows; ++q) {
            const size_t row = size_t(r0 + q) * f.bstride + size_t(j);
            const float vr = f.br[row], vi = f.bi[row];
            const float dvr = kGradient ? f.byr[row] : 0.0f, dvi = kGradient ? f.byi[row] : 0.0f;
            for (int k = 0; k < kCols; ++k) {
                v[q][k] = std::fma(xr[k], vr, std::fma(-xi[k], vi, v[q][k]));
                if (kGradient) {
                    vx[q][k] = std::fma(dxr[k], vr, std::fma(-dxi[k], vi, vx[q][k]));
                    vy[q][k] = std::fma(xr[k], dvr, std::fma(-xi[k], dvi, vy[q][k]));
                }
            }
        }
    }
    for (int q = 0; q < nr; ++q)
        for (int k = 0; k < kCols; ++k) {
            const size_t at = size_t(r0 + q) * stride + c0 + k;
            acc[at] = v[q][k];
            if (kGradient) acc_x[at] = vx[q][k], acc_y[at] = vy[q][k];
        }
}

// Blocks of kRows rows x 16 columns; a pixel's sum is the same chain of FMAs whatever block it
// falls in, so the blocking changes no bit.
template <bool kGradient, int kRows>
LRP_INLINE void accumulate_body(float* acc, float* acc_x, float* acc_y, int stride, int rows, int cols, int terms,
                                const TermFactors& f) {
    for (int r0 = 0; r0 < rows; r0 += kRows) {
        const int nr = rows - r0 < kRows ? rows - r0 : kRows;
        for (int c0 = 0; c0 < cols; c0 += kAccumulateLanes)
            accumulate_block<kGradient, kRows>(acc, acc_x, acc_y, stride, r0, nr, c0, cols, terms, f);
    }
}

// ---- One function per path and kernel

LRP_PATHS(phasors_path, (const float* p, float* co, float* si, int n), phasors_body(p, co, si, n))
LRP_PATHS(cell_factors_path,
          (int terms, int stride, const float* amp, const float* freq, const float* phase, const float* weight,
           const float* slope, const float* offset, float* re, float* im, float* dre, float* dim),
          if (slope) cell_factors_body<true>(terms, stride, amp, freq, phase, weight, slope, offset, re, im, dre, dim);
          else cell_factors_body<false>(terms, stride, amp, freq, phase, weight, slope, offset, re, im, dre, dim))
LRP_PATHS(row_factors_path,
          (int terms, int jstride, const float* freq, float step, int segments, const RowSegment* segment,
           const float* weight, const float* slope, float* re, float* im, float* dre, float* dim),
          if (slope)
              row_factors_body<true>(terms, jstride, freq, step, segments, segment, weight, slope, re, im, dre, dim);
          else row_factors_body<false>(terms, jstride, freq, step, segments, segment, weight, slope, re, im, dre, dim))
LRP_PATHS(window_grid_path,
          (int n, const double* pos, double side, float per_unit, int32_t* k, float* t, float* w_near, float* w_far,
           float* dw_near, float* dw_far),
          if (dw_near) window_grid_body<true>(n, pos, side, per_unit, k, t, w_near, w_far, dw_near, dw_far);
          else window_grid_body<false>(n, pos, side, per_unit, k, t, w_near, w_far, dw_near, dw_far))
LRP_PATHS(cosine_draws_path, (uint32_t key, uint32_t count, uint32_t* table, float* jx, float* jy, float* phase),
          cosine_draws_body(key, count, table, jx, jy, phase))
LRP_PATHS(cell_direct_path,
          (int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph, const float* ox,
           const float* oy, float* out, float* out_x, float* out_y),
          if (out_x) cell_direct_body<true>(terms, n, amp, fx, fy, ph, ox, oy, out, out_x, out_y);
          else cell_direct_body<false>(terms, n, amp, fx, fy, ph, ox, oy, out, out_x, out_y))
LRP_PATHS(accumulate_path,
          (float* acc, float* acc_x, float* acc_y, int stride, int rows, int cols, int terms, const TermFactors& f),
          if (acc_x) accumulate_body<true, 2>(acc, acc_x, acc_y, stride, rows, cols, terms, f);
          else accumulate_body<false, kAccumulateRows>(acc, acc_x, acc_y, stride, rows, cols, terms, f))

// stratum_row, stratum_points and cell_lanes: the AVX-512 path looks its table up with permutes when the stratum
// has a split table; the lookup only moves data, so every path computes the same values.
#define LRP_LOOKUP_PATHS(name, params, body)                     \
    LRP_TARGET_AVX512 void name##_avx512 params {                \
        if (s.split && s.table_size <= kRowTable) {              \
            body(PermuteLookup);                                 \
        } else {                                                 \
            body(LaneLoads);                                     \
        }                                                        \
    }                                                            \
    LRP_TARGET_AVX2 void name##_avx2 params { body(LaneLoads); } \
    void name##_sse2 params { body(LaneLoads); }
#define LRP_ROW_BODY(lookup)                                                  \
    if (ox)                                                                   \
        stratum_row_body<true>(s, n, x, LineRows{y}, out, ox, oy, lookup{s}); \
    else                                                                      \
        stratum_row_body<false>(s, n, x, LineRows{y}, out, ox, oy, lookup{s})
#define LRP_POINTS_BODY(lookup)                                               \
    if (ox)                                                                   \
        stratum_row_body<true>(s, n, x, LaneRows{y}, out, ox, oy, lookup{s}); \
    else                                                                      \
        stratum_row_body<false>(s, n, x, LaneRows{y}, out, ox, oy, lookup{s})
#define LRP_CELL_LANES_BODY(lookup)                                                   \
    if (local_x)                                                                      \
        cell_lanes_body<true>(s, n, key, dx, dy, local, local_x, local_y, lookup{s}); \
    else                                                                              \
        cell_lanes_body<false>(s, n, key, dx, dy, local, local_x, local_y, lookup{s})
LRP_LOOKUP_PATHS(stratum_row_path,
                 (const StratumRow& s, int n, const RowColumns& x, const RowLine& y, float* out, float* ox, float* oy),
                 LRP_ROW_BODY)
LRP_LOOKUP_PATHS(stratum_points_path,
                 (const StratumRow& s, int n, const RowColumns& x, const RowColumns& y, float* out, float* ox,
                  float* oy),
                 LRP_POINTS_BODY)
LRP_LOOKUP_PATHS(cell_lanes_path,
                 (const StratumRow& s, int n, const uint32_t* key, const float* dx, const float* dy, float* local,
                  float* local_x, float* local_y),
                 LRP_CELL_LANES_BODY)

// The paths' tables, indexed by active_isa_index().
struct Kernels {
    decltype(&phasors_path_sse2) phasors;
    decltype(&cell_factors_path_sse2) cell_factors;
    decltype(&row_factors_path_sse2) row_factors;
    decltype(&window_grid_path_sse2) window_grid;
    decltype(&cosine_draws_path_sse2) cosine_draws;
    decltype(&cell_direct_path_sse2) cell_direct;
    decltype(&accumulate_path_sse2) accumulate;
    decltype(&stratum_row_path_sse2) stratum_row;
    decltype(&stratum_points_path_sse2) stratum_points;
    decltype(&cell_lanes_path_sse2) cell_lanes;
};
#define LRP_KERNELS(isa)                                                                                    \
    {                                                                                                       \
        phasors_path_##isa, cell_factors_path_##isa, row_factors_path_##isa, window_grid_path_##isa,        \
            cosine_draws_path_##isa, cell_direct_path_##isa, accumulate_path_##isa, stratum_row_path_##isa, \
            stratum_points_path_##isa, cell_lanes_path_##isa                                                \
    }
const Kernels kKernels[3] = {LRP_KERNELS(sse2), LRP_KERNELS(avx2), LRP_KERNELS(avx512)};

const Kernels& kernels() { return kKernels[active_isa_index()]; }

}  // namespace

void phasors(const float* p, float* co, float* si, int n) { kernels().phasors(p, co, si, n); }

void cell_factors(int terms, int stride, const float* amp, const float* freq, const float* phase, const float* weight,
                  const float* offset, float* re, float* im) {
    LRP_ASSERT(terms >= 0 && stride % kFactorLanes == 0, "cell_factors: stride a multiple of kFactorLanes");
    kernels().cell_factors(terms, stride, amp, freq, phase, weight, nullptr, offset, re, im, nullptr, nullptr);
}

void cell_factors_slope(int terms, int stride, const float* amp, const float* freq, const float* phase,
                        const float* weight, const float* slope, const float* offset, float* re, float* im, float* dre,
                        float* dim) {
    LRP_ASSERT(terms >= 0 && stride % kFactorLanes == 0, "cell_factors_slope: stride a multiple of kFactorLanes");
    kernels().cell_factors(terms, stride, amp, freq, phase, weight, slope, offset, re, im, dre, dim);
}

void row_factors(int terms, int jstride, const float* freq, float step, int segments, const RowSegment* segment,
                 const float* weight, const float* slope, float* re, float* im, float* dre, float* dim) {
    LRP_ASSERT(terms <= jstride && jstride % kAccumulateLanes == 0,
               "row_factors: jstride at least terms and a multiple of kAccumulateLanes");
    kernels().row_factors(terms, jstride, freq, step, segments, segment, weight, slope, re, im, dre, dim);
}

void window_grid(int n, const double* pos, double side, float per_unit, int32_t* k, float* t, float* w_near,
                 float* w_far, float* dw_near, float* dw_far) {
    kernels().window_grid(n, pos, side, per_unit, k, t, w_near, w_far, dw_near, dw_far);
}

void cosine_draws(uint32_t key, uint32_t count, uint32_t* table, float* jx, float* jy, float* phase) {
    kernels().cosine_draws(key, count, table, jx, jy, phase);
}

void cell_direct(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph, const float* ox,
                 const float* oy, float* out) {
    LRP_ASSERT(n % kAccumulateLanes == 0, "cell_direct: n a multiple of kAccumulateLanes (padded inputs)");
    kernels().cell_direct(terms, n, amp, fx, fy, ph, ox, oy, out, nullptr, nullptr);
}

void cell_direct_gradient(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph,
                          const float* ox, const float* oy, float* out, float* out_x, float* out_y) {
    LRP_ASSERT(n % kAccumulateLanes == 0, "cell_direct_gradient: n a multiple of kAccumulateLanes (padded inputs)");
    kernels().cell_direct(terms, n, amp, fx, fy, ph, ox, oy, out, out_x, out_y);
}

void stratum_row(const StratumRow& s, int n, const RowColumns& x, const RowLine& y, float* out) {
    kernels().stratum_row(s, n, x, y, out, nullptr, nullptr);
}

void stratum_row_gradient(const StratumRow& s, int n, const RowColumns& x, const RowLine& y, float* out, float* out_x,
                          float* out_y) {
    kernels().stratum_row(s, n, x, y, out, out_x, out_y);
}

void stratum_points(const StratumRow& s, int n, const RowColumns& x, const RowColumns& y, float* out) {
    kernels().stratum_points(s, n, x, y, out, nullptr, nullptr);
}

void stratum_points_gradient(const StratumRow& s, int n, const RowColumns& x, const RowColumns& y, float* out,
                             float* out_x, float* out_y) {
    kernels().stratum_points(s, n, x, y, out, out_x, out_y);
}

void cell_lanes(const StratumRow& s, int n, const uint32_t* key, const float* dx, const float* dy, float* local,
                float* local_x, float* local_y) {
    LRP_ASSERT(n % kAccumulateLanes == 0, "cell_lanes: n a multiple of kAccumulateLanes (padded inputs)");
    kernels().cell_lanes(s, n, key, dx, dy, local, local_x, local_y);
}

void accumulate_terms(float* acc, int stride, int rows, int cols, int terms, const float* ar, const float* ai,
                      const float* br, const float* bi, int bstride) {
    LRP_ASSERT(cols % kAccumulateLanes == 0 && cols <= stride,
               "accumulate_terms: cols a multiple of kAccumulateLanes, within the row stride");
    const TermFactors f{ar, ai, nullptr, nullptr, br, bi, nullptr, nullptr, bstride};
    kernels().accumulate(acc, nullptr, nullptr, stride, rows, cols, terms, f);
}

void accumulate_terms_gradient(float* acc, float* acc_x, float* acc_y, int stride, int rows, int cols, int terms,
                               const TermFactors& f) {
    LRP_ASSERT(cols % kAccumulateLanes == 0 && cols <= stride,
               "accumulate_terms_gradient: cols a multiple of kAccumulateLanes, within the row stride");
    kernels().accumulate(acc, acc_x, acc_y, stride, rows, cols, terms, f);
}

}  // namespace lrp
