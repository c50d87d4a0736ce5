// SPDX-License-Identifier: BSD-3-Clause
// The fast engine's inner loops. Each is written once as plain loops; GCC's target_clones builds
// AVX-512, AVX2+FMA and baseline (scalar twin) versions and picks one at load time (ifunc), so
// one binary runs everywhere at the machine's best width.
#pragma once

#include <cstddef>

namespace lrp {

// cos(2 pi p[i]) and sin(2 pi p[i]) for n values: reduction in cycles, then octant polynomials
// (max error 1e-7 absolute, measured in tile_kernels_test.cpp).
void phasors(const float* p, float* cos_out, float* sin_out, int n);

// The separable factors of a cell's terms (docs/engine.md): for term j < terms and c < stride,
//   re + i im [j * stride + c] = amp[j] weight[c] e^{2 pi i (freq[j] offset[c] + phase[j])}
// (amp or phase null: 1 or 0). `stride` must be a multiple of kAccumulateLanes; padding entries
// of `weight` must be 0, which makes their factors 0.
void cell_factors(int terms, int stride, const float* amp, const float* freq, const float* phase,
                  const float* weight, const float* offset, float* re, float* im);

// A small cell evaluated directly: for each of its pixels p < n (n a multiple of
// kAccumulateLanes; padding entries compute values nobody reads),
//   out[p] = sum_j amp[j] cos(2 pi (fx[j] ox[p] + fy[j] oy[p] + ph[j])).
// One cosine per term and pixel, no padding to whole rows and columns: cheaper than the
// separable factors when a cell covers a few pixels only.
void cell_direct(int terms, int n, const float* amp, const float* fx, const float* fy, const float* ph,
                 const float* ox, const float* oy, float* out);

// Rank-J complex update of a rows x cols block of `acc` (row stride `stride`):
//   acc[r][c] += sum_j (ar[j][c] br[j][r] - ai[j][c] bi[j][r])
// with a* laid out [j * cols + c] and b* laid out [j * bstride + r]. 2 FMAs per term and pixel.
// `cols` must be a multiple of kAccumulateLanes; padded columns must hold a* = 0, and each
// accumulator row must have room for them (they receive + 0).
constexpr int kAccumulateLanes = 16;
void accumulate_terms(float* acc, int stride, int rows, int cols, int terms, const float* ar,
                      const float* ai, const float* br, const float* bi, int bstride);

// Name of the instruction set the kernels run with on this machine: "avx512", "avx2" or
// "baseline".
const char* kernel_isa();

}  // namespace lrp
