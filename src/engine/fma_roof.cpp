// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/fma_roof.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>

#include "src/engine/isa.h"

namespace lrp {

namespace {

// 256 independent chains: 16 AVX-512 registers, enough to hide the FMA latency on two ports.
constexpr int kChains = 256;
constexpr long kIterations = 1000000;

__attribute__((always_inline)) inline float fma_chains_body(long iters) {
    float a[kChains], b = 1.0000001f, c = 1e-9f;
    for (int i = 0; i < kChains; ++i) a[i] = float(i) * 1e-3f;
    for (long it = 0; it < iters; ++it)
        for (int i = 0; i < kChains; ++i) a[i] = std::fma(a[i], b, c);
    float s = 0;
    for (float v : a) s += v;
    return s;
}
LRP_TARGET_AVX512 float fma_chains_avx512(long iters) { return fma_chains_body(iters); }
LRP_TARGET_AVX2 float fma_chains_avx2(long iters) { return fma_chains_body(iters); }
float fma_chains_baseline(long iters) { return fma_chains_body(iters); }

float fma_chains(long iters) {
    switch (kernel_isa()) {
        case Isa::Avx512: return fma_chains_avx512(iters);
        case Isa::Avx2: return fma_chains_avx2(iters);
        default: return fma_chains_baseline(iters);
    }
}

}  // namespace

double fma_peak_gflops(int threads) {
    volatile float sink = 0;
    const auto t0 = std::chrono::steady_clock::now();
    tbb::task_arena(threads).execute([&] {
        tbb::parallel_for(
            0, threads, [&](int) { sink = sink + fma_chains(kIterations); }, tbb::simple_partitioner());
    });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return 2.0 * kChains * double(kIterations) * threads / s / 1e9;
}

}  // namespace lrp
