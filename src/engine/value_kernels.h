// SPDX-License-Identifier: BSD-3-Clause
// The value tables (eq. M22) of a row of pixels, vectorised over the pixels: the SIMD twin of
// src/eval/value_table.h's table_value(), equal to it bit for bit on every pixel and every
// instruction-set path (tested in isa_test.cpp).
#pragma once

#include "src/eval/value_table.h"

namespace lrp {

// For pixels c < n: out[c] = table_value(t, z[c]) and, when `slope` is not null, slope[c] its
// derivative (table_value's slope output). out and slope may not alias z.
void table_values(const ValueLookup& t, int n, const float* z, float* out, float* slope);

}  // namespace lrp
