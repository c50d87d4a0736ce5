// SPDX-License-Identifier: BSD-3-Clause
#include "tile_kernels.h"

#include <cmath>

#define LRP_CLONES __attribute__((target_clones("avx512f", "arch=haswell", "default")))

namespace lrp {

LRP_CLONES
void phasors(const float* p, float* co, float* si, int n) {
    for (int i = 0; i < n; ++i) {
        // Cycles: r in [-1/2, 1/2]; octant q = round(4 r); s in [-1/8, 1/8]; theta = 2 pi s.
        const float r = p[i] - std::nearbyint(p[i]);
        const float q = std::nearbyint(4.0f * r);
        const float t = 6.28318530717958647692f * (r - 0.25f * q);
        const float t2 = t * t;
        // Taylor to t^9 / t^8 on |t| <= pi/4: error below 4e-9 before rounding.
        // Horner steps as explicit FMAs: half the instructions, and every clone rounds alike.
        const float s = t * std::fma(t2, std::fma(t2, std::fma(t2, std::fma(t2, 1.0f / 362880, -1.0f / 5040),
                                                               1.0f / 120),
                                                  -1.0f / 6),
                                     1.0f);
        const float c = std::fma(t2, std::fma(t2, std::fma(t2, std::fma(t2, 1.0f / 40320, -1.0f / 720), 1.0f / 24),
                                              -0.5f),
                                 1.0f);
        // Rotate by q quarter turns (q in -2..2).
        const int k = int(q) & 3;
        const float cq = k == 0 ? c : k == 1 ? -s : k == 2 ? -c : s;
        const float sq = k == 0 ? s : k == 1 ? c : k == 2 ? -s : -c;
        co[i] = cq;
        si[i] = sq;
    }
}

LRP_CLONES
void accumulate_terms(float* acc, int stride, int rows, int cols, int terms, const float* ar,
                      const float* ai, const float* br, const float* bi) {
    // Register blocking: 4 rows x kLanes columns stay in registers across all terms; each term's
    // column phasors are loaded once for the 4 rows, and the 4 rows are independent FMA chains
    // (latency hidden). cols is a multiple of kLanes: callers pad the a* rows with zeros and the
    // accumulator rows with slack. Two explicit FMAs, so every ISA clone rounds the same way (the
    // build forbids implicit contraction) and a pixel's value does not depend on its tile.
    constexpr int kLanes = kAccumulateLanes, kRows = 4;
    for (int r0 = 0; r0 < rows; r0 += kRows) {
        const int nr = rows - r0 < kRows ? rows - r0 : kRows;
        for (int c0 = 0; c0 < cols; c0 += kLanes) {
            float v[kRows][kLanes];
            for (int q = 0; q < kRows; ++q)
                for (int k = 0; k < kLanes; ++k)
                    v[q][k] = q < nr ? acc[size_t(r0 + q) * stride + c0 + k] : 0.0f;
            for (int j = 0; j < terms; ++j) {
                const float* xr = ar + size_t(j) * cols + c0;
                const float* xi = ai + size_t(j) * cols + c0;
                float vr[kRows], vi[kRows];
                for (int q = 0; q < kRows; ++q) {
                    const int r = q < nr ? r0 + q : r0;
                    vr[q] = br[size_t(j) * rows + r];
                    vi[q] = bi[size_t(j) * rows + r];
                }
                for (int q = 0; q < kRows; ++q)
                    for (int k = 0; k < kLanes; ++k)
                        v[q][k] = std::fma(xr[k], vr[q], std::fma(-xi[k], vi[q], v[q][k]));
            }
            for (int q = 0; q < nr; ++q)
                for (int k = 0; k < kLanes; ++k) acc[size_t(r0 + q) * stride + c0 + k] = v[q][k];
        }
    }
}

const char* kernel_isa() {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return "avx512";
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return "avx2";
    return "baseline";
}

}  // namespace lrp
