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

// Rank-J complex update of a rows x cols block of `acc` (row stride `stride`):
//   acc[r][c] += sum_j (ar[j][c] br[j][r] - ai[j][c] bi[j][r])
// with a* laid out [j * cols + c] and b* laid out [j * rows + r]. 2 FMAs per term and pixel.
// `cols` must be a multiple of kAccumulateLanes; padded columns must hold a* = 0, and each
// accumulator row must have room for them (they receive + 0).
constexpr int kAccumulateLanes = 16;
void accumulate_terms(float* acc, int stride, int rows, int cols, int terms, const float* ar,
                      const float* ai, const float* br, const float* bi);

// Name of the instruction set the kernels run with on this machine: "avx512", "avx2" or
// "baseline".
const char* kernel_isa();

}  // namespace lrp
