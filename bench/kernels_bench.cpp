// SPDX-License-Identifier: BSD-3-Clause
// Google Benchmark of the fast engine's kernels and of whole-tile rendering.
#include <benchmark/benchmark.h>

#include <vector>

#include <lrp/analysis.h>
#include <lrp/engine.h>
#include <lrp/evaluate.h>
#include "synthetic.h"
#include "engine/tile_kernels.h"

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
    state.SetLabel(lrp::kernel_isa());
}
BENCHMARK(BM_Phasors)->Arg(8)->Arg(64);

// rows x cols block, `terms` terms: items = terms * rows * cols (2 FMAs each).
void BM_AccumulateTerms(benchmark::State& state) {
    const int rows = int(state.range(0)), cols = int(state.range(1)), terms = int(state.range(2));
    std::vector<float> acc(size_t(rows) * cols), ar(size_t(terms) * cols, 0.5f),
        ai(ar.size(), 0.25f), br(size_t(terms) * rows, 0.5f), bi(br.size(), 0.125f);
    for (auto _ : state) {
        lrp::accumulate_terms(acc.data(), cols, rows, cols, terms, ar.data(), ai.data(), br.data(),
                              bi.data(), rows);
        benchmark::DoNotOptimize(acc.data());
    }
    state.SetItemsProcessed(state.iterations() * int64_t(rows) * cols * terms);
    state.SetLabel(lrp::kernel_isa());
}
// cols must be a multiple of lrp::kAccumulateLanes (the kernel's contract).
BENCHMARK(BM_AccumulateTerms)->Args({8, 16, 13})->Args({16, 16, 13})->Args({64, 64, 15});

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
