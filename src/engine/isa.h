// SPDX-License-Identifier: BSD-3-Clause
// The explicit instruction-set dispatcher (lrp/engine.h): every SIMD kernel exists once per path,
// compiled from one always-inlined body under a target attribute, and the engine calls the path
// chosen here. GCC's target_clones were not used: they resolve `arch=` clones by CPU model (an
// arch=haswell clone runs on Haswell only) and cannot be forced for tests.
#pragma once

#include <lrp/engine.h>

// The target attributes of the paths: x86-64-v4 (AVX-512 F/BW/CD/DQ/VL) and x86-64-v3 (AVX2,
// FMA, BMI); the SSE2 path is the build's baseline (x86-64), where std::fma is exact in software.
#define LRP_TARGET_AVX512 __attribute__((target("arch=x86-64-v4")))
#define LRP_TARGET_AVX2 __attribute__((target("arch=x86-64-v3")))

namespace lrp {

// The path renders use now, as an index (0 SSE2, 1 AVX2, 2 AVX-512), for the kernels' tables.
int active_isa_index();

}  // namespace lrp
