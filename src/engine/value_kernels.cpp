// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/value_kernels.h"

#include "src/engine/isa.h"

namespace lrp {

namespace {

constexpr int kLanes = 16;

// table_value() lane by lane, the loop over lanes innermost so that it vectorises (the knots are
// gathered, the knot slopes' divisions are vector divisions); a short tail repeats its last pixel.
template <bool kSlope>
LRP_INLINE void table_values_body(const ValueLookup& t, int n, const float* __restrict z, float* __restrict out,
                                  float* __restrict slope) {
    for (int c0 = 0; c0 < n; c0 += kLanes) {
        const int m = n - c0 < kLanes ? n - c0 : kLanes;
        float in[kLanes], v[kLanes], d[kLanes];
        for (int l = 0; l < kLanes; ++l) in[l] = z[c0 + (l < m ? l : m - 1)];
        for (int l = 0; l < kLanes; ++l) v[l] = table_value(t, in[l], kSlope ? &d[l] : nullptr);
        for (int l = 0; l < m; ++l) {
            out[c0 + l] = v[l];
            if (kSlope) slope[c0 + l] = d[l];
        }
    }
}

LRP_PATHS(table_values_path, (const ValueLookup& t, int n, const float* z, float* out, float* slope),
          if (slope) table_values_body<true>(t, n, z, out, slope);
          else table_values_body<false>(t, n, z, out, slope))

constexpr decltype(&table_values_path_sse2) kPaths[3] = {table_values_path_sse2, table_values_path_avx2,
                                                         table_values_path_avx512};

}  // namespace

void table_values(const ValueLookup& t, int n, const float* z, float* out, float* slope) {
    kPaths[active_isa_index()](t, n, z, out, slope);
}

}  // namespace lrp
