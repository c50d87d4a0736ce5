// SPDX-License-Identifier: BSD-3-Clause
// The explicit instruction-set dispatcher (lrp/engine.h): every SIMD kernel exists once per path,
// compiled from one always-inlined body under a target attribute, and the engine calls the path
// chosen here. GCC's target_clones were not used: they resolve `arch=` clones by CPU model (an
// arch=haswell clone runs on Haswell only) and cannot be forced for tests.
#pragma once

#include <lrp/engine.h>

// The target attributes of the paths: x86-64-v4 (AVX-512 F/BW/CD/DQ/VL) and x86-64-v3 (AVX2,
// FMA, BMI); the SSE2 path is the build's baseline (x86-64), where std::fma is exact in software.
// Elsewhere (aarch64, ...) there is one path, the baseline, compiled for the build's target as
// the portable path (the kernels are GCC vector extensions, which every target lowers); the other
// two names are compiled alike and never chosen.
#if defined(__x86_64__)
#define LRP_TARGET_AVX512 __attribute__((target("arch=x86-64-v4")))
#define LRP_TARGET_AVX2 __attribute__((target("arch=x86-64-v3")))
#else
#define LRP_TARGET_AVX512
#define LRP_TARGET_AVX2
#endif

// The kernels' bodies are always inlined into each path's function.
#define LRP_INLINE __attribute__((always_inline)) inline

// Defines name##_avx512, name##_avx2 and name##_sse2, each running the body under its target
// (in an anonymous namespace of the kernel's source file).
#define LRP_PATHS(name, params, ...)                             \
    LRP_TARGET_AVX512 void name##_avx512 params { __VA_ARGS__; } \
    LRP_TARGET_AVX2 void name##_avx2 params { __VA_ARGS__; }     \
    void name##_sse2 params { __VA_ARGS__; }

namespace lrp {

// The path renders use now, as an index (0 SSE2, 1 AVX2, 2 AVX-512), for the kernels' tables.
int active_isa_index();

}  // namespace lrp
