// SPDX-License-Identifier: BSD-3-Clause
// Google Benchmark of the fast engine's kernels and of whole-tile rendering.
#include <benchmark/benchmark.h>

#include <vector>

#include <lrp/analysis.h>
#include <lrp/engine.h>
#include <lrp/evaluate.h>
#include "tests/support/synthetic.h"
#include "src/engine/tile_kernels.h"

namespace {

void BM_Phasors(benchmark::State& state) {
    const int n = int(state.range(0));
    std::vector<float> p(n), c(n), s(n);
    for (int i = 0; i < n; ++i) p[i] = 0.37f * float(i);
    for (auto _ : state) {
        lrp::phasors(p.data(), c.data(), s.data(), n);
        benchmark::DoNotOptimize(c.data());
    }
    state.SetItemsProcessed(state.iterations() * n);
    state.SetLabel(lrp::isa_name(lrp::kernel_isa()));
}
BENCHMARK(BM_Phasors)->Arg(8)->Arg(64);

// rows x cols block, `terms` terms: items = terms * rows * cols (2 FMAs each).
void BM_AccumulateTerms(benchmark::State& state) {
    const int rows = int(state.range(0)), cols = int(state.range(1)), terms = int(state.range(2));
    // Row factors padded as the engine pads them (to whole kFactorLanes).
    const int bstride = (rows + lrp::kFactorLanes - 1) / lrp::kFactorLanes * lrp::kFactorLanes;
    std::vector<float> acc(size_t(rows) * cols), ar(size_t(terms) * cols, 0.5f), ai(ar.size(), 0.25f),
        br(size_t(terms) * bstride, 0.5f), bi(br.size(), 0.125f);
    for (auto _ : state) {
        lrp::accumulate_terms(acc.data(), cols, rows, cols, terms, ar.data(), ai.data(), br.data(), bi.data(), bstride);
        benchmark::DoNotOptimize(acc.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(rows) * cols * terms);
    state.SetLabel(lrp::isa_name(lrp::kernel_isa()));
}
// cols must be a multiple of lrp::kAccumulateLanes (the kernel's contract). The small shapes are the
// runs of cells of 4 to 9 pixels (the strata of small colour examples), the large one a block's.
BENCHMARK(BM_AccumulateTerms)
    ->Args({9, 16, 9})
    ->Args({14, 16, 9})
    ->Args({18, 32, 9})
    ->Args({16, 16, 13})
    ->Args({64, 64, 15});

// One cell's column factors: `terms` terms over `stride` columns (items: terms * stride phasors).
void BM_CellFactors(benchmark::State& state) {
    const int stride = int(state.range(0)), terms = int(state.range(1));
    std::vector<float> amp(terms, 0.1f), f(terms), ph(terms), w(stride, 0.5f), o(stride), re(size_t(terms) * stride),
        im(re.size());
    for (int j = 0; j < terms; ++j) f[j] = 0.03f * float(j) - 0.2f, ph[j] = 0.11f * float(j);
    for (int c = 0; c < stride; ++c) o[c] = float(c) - 0.5f * float(stride);
    for (auto _ : state) {
        lrp::cell_factors(terms, stride, amp.data(), f.data(), ph.data(), w.data(), o.data(), re.data(), im.data());
        benchmark::DoNotOptimize(re.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(terms) * stride);
    state.SetLabel(lrp::isa_name(lrp::kernel_isa()));
}
BENCHMARK(BM_CellFactors)->Args({16, 9})->Args({24, 9})->Args({32, 9});

// A small cell evaluated directly: `terms` terms at n pixels (items: terms * n cosines).
void BM_CellDirect(benchmark::State& state) {
    const int n = int(state.range(0)), terms = int(state.range(1));
    std::vector<float> amp(terms, 0.1f), f(terms), g(terms), ph(terms), ox(n), oy(n), out(n);
    for (int j = 0; j < terms; ++j)
        f[j] = 0.03f * float(j) - 0.2f, g[j] = 0.1f - 0.02f * float(j), ph[j] = 0.11f * float(j);
    for (int p = 0; p < n; ++p) ox[p] = float(p % 8) - 3.5f, oy[p] = float(p / 8) - 3.5f;
    for (auto _ : state) {
        lrp::cell_direct(terms, n, amp.data(), f.data(), g.data(), ph.data(), ox.data(), oy.data(), out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(terms) * n);
    state.SetLabel(lrp::isa_name(lrp::kernel_isa()));
}
BENCHMARK(BM_CellDirect)->Args({64, 4})->Args({64, 9});

void BM_RenderTile(benchmark::State& state) {
    const lrp::Image im = lrp::test::filtered_noise(256, 3, 0.3, 0.08, lrp::test::oriented_bandpass);
    lrp::AnalysisOptions opt;
    opt.structure = double(state.range(0)) / 10.0;
    lrp::Model m;
    std::string err;
    lrp::analyze(im, opt, m, err);
    lrp::View v;
    std::vector<float> out(64 * 64);
    for (auto _ : state) {
        lrp::render_fast(m, v, 0, 0, 64, 64, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(state.iterations() * 64 * 64);
}
BENCHMARK(BM_RenderTile)->Arg(0)->Arg(3);

}  // namespace

BENCHMARK_MAIN();
