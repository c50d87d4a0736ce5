// SPDX-License-Identifier: BSD-3-Clause
// The fast engine's inner loops (docs/engine.md). Each is written once as plain loops over lanes
// (tile_kernels.cpp) and compiled for every instruction-set path of the dispatcher (isa.h); a
// call runs the active path. Every path computes the same bits: explicit FMAs, no implicit
// contraction, no reassociation, so a vector lane rounds as the scalar loop does.
#pragma once

#include <cstddef>
#include <cstdint>

namespace lrp {

// The lane count the kernels' callers pad to (one AVX-512 vector of floats).
constexpr int kAccumulateLanes = 16;
// accumulate_terms' row blocks (row factors are read a whole block at a time).
constexpr int kAccumulateRows = 4;
// What cell_factors' strides must be multiples of (one AVX2 vector).
constexpr int kFactorLanes = 8;

// cos(2 pi p[i]) and sin(2 pi p[i]) for n values: core/trig.h's reduction and polynomials in
// cycles, fused (max error 3.7e-7 absolute, measured in tile_kernels_test.cpp).
void phasors(const float* p, float* cos_out, float* sin_out, int n);

// The separable factors of a cell's terms (docs/engine.md): for term j < terms and c < stride,
//   re + i im [j * stride + c] = amp[j] weight[c] e^{2 pi i (freq[j] offset[c] + phase[j])}
// (amp or phase null: 1 or 0). `stride` must be a multiple of kFactorLanes; padding entries of
// `weight` must be 0, which makes their factors 0.
void cell_factors(int terms, int stride, const float* amp, const float* freq, const float* phase, const float* weight,
                  const float* offset, float* re, float* im);

// The same and their derivatives along the axis (eq. M21): with slope[c] = d weight[c] / dx,
//   dre + i dim = amp (slope + 2 pi i freq weight) e^{2 pi i (freq offset + phase)}.
// re and im are those of cell_factors bit for bit.
void cell_factors_slope(int terms, int stride, const float* amp, const float* freq, const float* phase,
                        const float* weight, const float* slope, const float* offset, float* re, float* im, float* dre,
                        float* dim);

// The row factors of a cell's terms by a rotation along its rows (docs/engine.md, "Row
// factors"): for run row r < rows and term j < terms,
//   re + i im [r * jstride + j] = weight[r] e^{2 pi i freq[j] (offset_a + (r - anchor_a) step)}
// with a the segment holding row r. Each segment's anchor value is a phasor, the other rows of the
// segment are the anchor's turned by e^{+-2 pi i freq step} once per row, forwards and backwards
// (segments of at most 4 rows either side keep the error within a few roundings). Callers place
// anchors at rows fixed by the view, not the tile, so a row's factors do not depend on the tiling.
// With slope (not null): their derivatives along the axis as cell_factors_slope's, amp 1.
// `jstride` must be a multiple of kAccumulateLanes and freq readable (finite) up to it; the
// padding lanes' factors are written, not meaningful.
struct RowSegment {
    int begin = 0, end = 0;  // run rows [begin, end)
    int anchor = 0;          // the anchor's row (may lie outside the run)
    float offset = 0;        // the anchor row's offset from the cell centre
};
void row_factors(int terms, int jstride, const float* freq, float step, int segments, const RowSegment* segment,
                 const float* weight, const float* slope, float* re, float* im, float* dre, float* dim);

// A small cell evaluated directly: for each of its pixels p < n (n a multiple of
// kAccumulateLanes; padding entries compute values nobody reads),
//   out[p] = sum_j amp[j] cos(2 pi (fx[j] ox[p] + fy[j] oy[p] + ph[j])).
// One cosine per term and pixel, no padding to whole rows and columns: cheaper than the
// separable factors when a cell covers a few pixels only.
void cell_direct(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph, const float* ox,
                 const float* oy, float* out);
// The same (out bit for bit) and the derivatives of the sum: out_x[p], out_y[p] = d/dx, d/dy.
void cell_direct_gradient(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph,
                          const float* ox, const float* oy, float* out, float* out_x, float* out_y);

// Positions pos[i] (texture units) on a grid of cells of side `side` (eq. M1, M2): grid_point()'s
// cell k[i] and fraction t[i], window_pair()'s weights and, with dw_near not null,
// window_pair_derivative()'s derivatives times per_unit (= float(1 / side): per texture unit).
// Bit for bit those functions' values, for cells |k| < 2^31 only (callers check).
void window_grid(int n, const double* pos, double side, float per_unit, int32_t* k, float* t, float* w_near,
                 float* w_far, float* dw_near, float* dw_far);

// The draws of cosines j < count of the cell with key `key` (core/hash.h's cosine_draw(), equal to
// it bit for bit), vectorised over the cosines: table[j] the draw that picks the table entry,
// jx, jy the jitters, phase the phase.
void cosine_draws(uint32_t key, uint32_t count, uint32_t* table, float* jx, float* jy, float* phase);

// One stratum of eq. (1) per pixel, for cells about a pixel wide or smaller, where a cell covers
// too few pixels for the per-cell factors to pay: each lane is a pixel, and draws its 2 x 2
// cells' cosines itself (hash.h, the reference's order). Vectorised over pixels: no per-cell
// bookkeeping, at the cost of drawing each cell once per pixel.
struct StratumRow {
    uint32_t key_base = 0;                // cell_key's rounds that do not depend on the cell
    uint32_t first = 0, count = 0;        // the stratum's cosines
    const float* amplitude = nullptr;     // per cosine
    const float* frequency = nullptr;     // per cosine, table_size (fx, fy) pairs
    uint32_t table_size = 1, shift = 32;  // entry = draw >> shift (0 when shift is 32)
    float bin_width = 0, delta = 1;
    const float* attenuation = nullptr;  // per cosine, table_size K values (eq. M17); null: none
    // Optional, for table_size <= kRowTable: the same frequencies and K as `frequency` and
    // `attenuation`, per cosine of the stratum from `first` on, kRowTable x values, kRowTable y
    // values, kRowTable K values (entries past table_size unused). With them the AVX-512 path
    // looks entries up with register permutes instead of one load per lane.
    const float* split = nullptr;
};
constexpr uint32_t kRowTable = 32;

// The pixels of a row against the stratum's cell grid: per pixel c (n of them, a multiple of
// kAccumulateLanes; pad the inputs), cell index k[c], fraction t[c] and the two window weights
// (eq. M1, M2) and, for gradients, their derivatives per texture unit.
struct RowColumns {
    const int32_t* k = nullptr;
    const float *t = nullptr, *w_near = nullptr, *w_far = nullptr;
    const float *dw_near = nullptr, *dw_far = nullptr;
};
// The row itself on that grid: its cell index, fraction, weights and their derivatives.
struct RowLine {
    int32_t k = 0;
    float t = 0, w_near = 0, w_far = 0, dw_near = 0, dw_far = 0;
};
// out[c] += the stratum's value at pixel c of the row.
void stratum_row(const StratumRow& s, int n, const RowColumns& x, const RowLine& y, float* out);
// The same (out bit for bit) and the gradient: out_x[c], out_y[c] += d/dx, d/dy.
void stratum_row_gradient(const StratumRow& s, int n, const RowColumns& x, const RowLine& y, float* out, float* out_x,
                          float* out_y);

// The same with a row per lane (points in any order: the point evaluator's scattered batches,
// point_engine.cpp): lane c is the point (x column c, y column c), its 2 x 2 cells and their
// cosines as the reference evaluates them. y's arrays are read like x's.
void stratum_points(const StratumRow& s, int n, const RowColumns& x, const RowColumns& y, float* out);
void stratum_points_gradient(const StratumRow& s, int n, const RowColumns& x, const RowColumns& y, float* out,
                             float* out_x, float* out_y);

// One cell per lane (the point evaluator's cells that few points of a crowded batch share):
// lane c sums the stratum's cosines of the cell with key key[c] (cell_key()) at offset (dx[c],
// dy[c]) from the cell's centre, from 0, as the reference does before the window (eq. 1):
// local[c] = sum_j a_j cos(2 pi (f_j . d + phi_j)), with a_j under K (M17) where the row has it;
// with local_x (and local_y) not null, also its gradient. The cosines in order, so local is
// stratum_row()'s per-cell sum bit for bit. n a multiple of kAccumulateLanes; pad the inputs.
void cell_lanes(const StratumRow& s, int n, const uint32_t* key, const float* dx, const float* dy, float* local,
                float* local_x = nullptr, float* local_y = nullptr);

// Rank-J complex update of a rows x cols block of `acc` (row stride `stride`):
//   acc[r][c] += sum_j (ar[j][c] br[j][r] - ai[j][c] bi[j][r])
// with a* laid out [j * cols + c] and b* laid out [r * bstride + j] (row_factors). 2 FMAs per term
// and pixel.
// `cols` must be a multiple of kAccumulateLanes; padded columns must hold a* = 0, and each
// accumulator row must have room for them (they receive + 0). The rows of b* are read in whole
// blocks: rows up to `rows` rounded up to a multiple of kAccumulateRows must be readable (their
// sums are dropped).
void accumulate_terms(float* acc, int stride, int rows, int cols, int terms, const float* ar, const float* ai,
                      const float* br, const float* bi, int bstride);

// The same with the gradient (eq. M21): acc as accumulate_terms bit for bit, and
//   acc_x += Re(sum_j ax_j b_j),  acc_y += Re(sum_j a_j by_j)
// with ax* the column factors' derivatives and by* the row factors' (cell_factors_slope).
struct TermFactors {
    const float *ar, *ai, *axr, *axi;  // columns, [j * cols + c]
    const float *br, *bi, *byr, *byi;  // rows, [r * bstride + j]
    int bstride;
};
void accumulate_terms_gradient(float* acc, float* acc_x, float* acc_y, int stride, int rows, int cols, int terms,
                               const TermFactors& f);

}  // namespace lrp
