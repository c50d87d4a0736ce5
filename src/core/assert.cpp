// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/assert.h"

#include <cstdio>
#include <cstdlib>

namespace lrp {

void assertion_failed(const char* condition, const char* what, const char* file, int line) {
    std::fprintf(stderr, "lrpnoise: assertion failed: %s (%s) at %s:%d\n", condition, what, file, line);
    std::abort();
}

}  // namespace lrp
