// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/palette_kernels.h"

#include <algorithm>
#include <cmath>

#include "src/engine/isa.h"
#include "src/eval/palette_math.h"

namespace lrp {

namespace {

constexpr int kLanes = 16;

// palette_colour() for pixels c < n: per lane the colour index (thresholds counted up to the first
// that i does not exceed, as palette_colour), then each colour's clamp and variation selected
// where the lane's index is that colour; the selected lane computes palette_colour's operations,
// the others keep what they had.
template <bool kTable>
LRP_INLINE void colours_body(const Palette& p, const CoordinateLookups& tables, int n, const float* index,
                             const float* coord, float* r, float* g, float* b) {
    const uint32_t colours = uint32_t(p.threshold.size()) + 1;
    for (int c0 = 0; c0 < n; c0 += kLanes) {
        const int m = n - c0 < kLanes ? n - c0 : kLanes;
        float i[kLanes], v[kLanes], acc0[kLanes] = {}, acc1[kLanes] = {}, acc2[kLanes] = {};
        int32_t k[kLanes] = {}, alive[kLanes];
        for (int l = 0; l < kLanes; ++l) {
            i[l] = index[c0 + (l < m ? l : m - 1)], v[l] = coord[c0 + (l < m ? l : m - 1)];
            alive[l] = 1;
        }
        for (uint32_t t = 0; t + 1 < colours; ++t) {
            const float th = p.threshold[t];
            for (int l = 0; l < kLanes; ++l) {
                alive[l] = alive[l] & (i[l] > th ? 1 : 0);
                k[l] += alive[l];
            }
        }
        for (uint32_t q = 0; q < colours; ++q) {
            const PaletteEntry pe = palette_entry(p, tables, q, colours);
            const float d0 = pe.d[0], d1 = pe.d[1], d2 = pe.d[2], v0 = pe.v[0], v1 = pe.v[1], v2 = pe.v[2];
            for (int l = 0; l < kLanes; ++l) {
                const float e = palette_coordinate<kTable>(pe, v[l]);
                const bool here = k[l] == int32_t(q);
                const float x0 = d0 + e * v0, x1 = d1 + e * v1, x2 = d2 + e * v2;
                acc0[l] = here ? x0 : acc0[l], acc1[l] = here ? x1 : acc1[l], acc2[l] = here ? x2 : acc2[l];
            }
        }
        for (int l = 0; l < m; ++l) r[c0 + l] = acc0[l], g[c0 + l] = acc1[l], b[c0 + l] = acc2[l];
    }
}

// expected_palette_colour() for pixels c < n, both standard deviations > 0: lanes of 16 pixels
// (the short tail padded with its last pixel), the loop over lanes innermost so that it
// vectorises; every lane runs expected_colour_term() as the scalar twin does.
template <bool kTable>
LRP_INLINE void expected_body(const Palette& p, const CoordinateLookups& tables, const PaletteSpread& q, int n,
                              const float* index, const float* coord, float* r, float* g, float* b) {
    const uint32_t colours = uint32_t(p.threshold.size()) + 1;
    for (int c0 = 0; c0 < n; c0 += kLanes) {
        const int m = n - c0 < kLanes ? n - c0 : kLanes;
        float i[kLanes], v[kLanes], acc0[kLanes] = {}, acc1[kLanes] = {}, acc2[kLanes] = {}, below[kLanes] = {};
        for (int l = 0; l < kLanes; ++l) i[l] = index[c0 + (l < m ? l : m - 1)], v[l] = coord[c0 + (l < m ? l : m - 1)];
        for (uint32_t k = 0; k < colours; ++k) {
            const PaletteEntry e = palette_entry(p, tables, k, colours);
            for (int l = 0; l < kLanes; ++l)
                expected_colour_term<kTable>(e, q, i[l], v[l], below[l], acc0[l], acc1[l], acc2[l]);
        }
        for (int l = 0; l < m; ++l) r[c0 + l] = acc0[l], g[c0 + l] = acc1[l], b[c0 + l] = acc2[l];
    }
}

// One path per ISA and per coordinate rule (clamp, table): the rule is the model's, the same for
// every pixel, so it is chosen once per row and the loops over lanes stay branch-free.
#define LRP_BODIES(table)                                                                                             \
    LRP_PATHS(colours_path_##table,                                                                                   \
              (const Palette& p, const CoordinateLookups& t, int n, const float* index, const float* coord, float* r, \
               float* g, float* b),                                                                                   \
              colours_body<table>(p, t, n, index, coord, r, g, b))                                                    \
    LRP_PATHS(expected_path_##table,                                                                                  \
              (const Palette& p, const CoordinateLookups& t, const PaletteSpread& q, int n, const float* index,       \
               const float* coord, float* r, float* g, float* b),                                                     \
              expected_body<table>(p, t, q, n, index, coord, r, g, b))
LRP_BODIES(false)
LRP_BODIES(true)

constexpr decltype(&colours_path_false_sse2) kColours[2][3] = {
    {colours_path_false_sse2, colours_path_false_avx2, colours_path_false_avx512},
    {colours_path_true_sse2, colours_path_true_avx2, colours_path_true_avx512}};
constexpr decltype(&expected_path_false_sse2) kExpected[2][3] = {
    {expected_path_false_sse2, expected_path_false_avx2, expected_path_false_avx512},
    {expected_path_true_sse2, expected_path_true_avx2, expected_path_true_avx512}};

}  // namespace

void expected_palette_colours(const Palette& p, const CoordinateLookups& tables, int n, const float* index,
                              const float* coord, float var_i, float var_v, float* r, float* g, float* b) {
    const int isa = active_isa_index(), rule = tables.present ? 1 : 0;
    if (!(var_i > 0.0f) && !(var_v > 0.0f)) {
        kColours[rule][isa](p, tables, n, index, coord, r, g, b);
        return;
    }
    const float sd_i = std::sqrt(std::max(var_i, kTinyVariance)), sd_v = std::sqrt(std::max(var_v, kTinyVariance));
    kExpected[rule][isa](p, tables, PaletteSpread{1.0f / sd_i, sd_v, 1.0f / sd_v}, n, index, coord, r, g, b);
}

}  // namespace lrp
