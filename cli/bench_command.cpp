// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise bench MODEL.lrp: render throughput of an engine into memory, against the machine's
// measured FMA roof; the last line of output is one JSON object.
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include <lrp/lrp.h>

#include "commands.h"
#include "engine/isa.h"
#include "gpu_run.h"
#include "io/render_options.h"

namespace lrp::cli {

namespace {

// Peak single-precision FMA rate of the machine, GFLOP/s (2 flops per FMA), all threads: many
// independent FMA chains in the ISA path the kernels run (256 floats: 16 AVX-512 registers,
// enough chains to hide the FMA latency on two ports).
__attribute__((always_inline)) inline float fma_chains_body(long iters) {
    float a[256], b = 1.0000001f, c = 1e-9f;
    for (int i = 0; i < 256; ++i) a[i] = float(i) * 1e-3f;
    for (long it = 0; it < iters; ++it)
        for (int i = 0; i < 256; ++i) a[i] = std::fma(a[i], b, c);
    float s = 0;
    for (float v : a) s += v;
    return s;
}
LRP_TARGET_AVX512 float fma_chains_avx512(long iters) { return fma_chains_body(iters); }
LRP_TARGET_AVX2 float fma_chains_avx2(long iters) { return fma_chains_body(iters); }
float fma_chains_sse2(long iters) { return fma_chains_body(iters); }

float fma_chains(long iters) {
    switch (kernel_isa()) {
        case Isa::Avx512: return fma_chains_avx512(iters);
        case Isa::Avx2: return fma_chains_avx2(iters);
        default: return fma_chains_sse2(iters);
    }
}

double peak_gflops(int threads) {
    const long iters = 1000000;
    volatile float sink = 0;
    auto t0 = std::chrono::steady_clock::now();
    tbb::task_arena(threads).execute([&] {
        tbb::parallel_for(0, threads, [&](int) { sink = sink + fma_chains(iters); },
                          tbb::simple_partitioner());
    });
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return 2.0 * 256.0 * double(iters) * threads / s / 1e9;
}

}  // namespace

void add_bench(CLI::App& app, BenchArgs& a) {
    CLI::App* c = app.add_subcommand("bench", "Measure render speed (prints a JSON line last)");
    c->add_option("model", a.model, "Model file (.lrp)")->required();
    c->add_option("--size", a.size, "Frame size WxH")->capture_default_str();
    std::vector<std::string> engines = engine_names();
    engines.push_back("points");
    c->add_option("--engine", a.engine,
                  "fast, reference, gpu (when built with it), or points: the point evaluator (PointEvaluator) "
                  "at the frame's pixel centres in a shuffled order, as a ray tracer's hits arrive")
        ->check(CLI::IsMember(engines))
        ->capture_default_str();
    c->add_option("--gpu-device", a.gpu_device, "EGL device of --engine gpu (lrpnoise info --gpu lists them)")
        ->check(decimal_integer())
        ->check(CLI::Range(0, 1024));
    c->add_option("--layer", a.layer, "noise | structure | structure+shift | all")
        ->capture_default_str();
    c->add_option("--filter", a.filter, "box or none, as render's")->capture_default_str();
    c->add_flag("--gradient", a.gradient, "Also compute the height's gradient (render --aov gradient)");
    c->add_option("--threads", a.threads, "Worker threads (0: all cores)")
        ->check(decimal_integer())
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    c->add_option("--seconds", a.seconds, "Minimum time to measure over")
        ->check(finite_number())
        ->check(CLI::Range(0.1, 600.0))
        ->capture_default_str();
}

int run_bench(const BenchArgs& a) {
    long long w = 0, h = 0;
    if (!parse_size(a.size, w, h) || w < 1 || h < 1 || w > 16384 || h > 16384)
        return report_error("--size \"" + a.size + "\" is not WxH with sides in 1..16384");
    ViewRequest request;
    request.width = w, request.height = h;
    std::string error;
    if (!layer_option(a.layer, request.layer, error) || !filter_option(a.filter, request.filter, error))
        return report_error(error);
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    View view = make_view(model, request);
    view.aovs.gradient = a.gradient;
    const int threads = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    std::vector<float> frame(size_t(w) * size_t(h) * view_channels(model, view));
    tbb::task_arena arena(threads);
    std::unique_ptr<GpuRun> gpu;
    if (a.gpu_device >= 0 && a.engine != "gpu") return report_usage("--gpu-device needs --engine gpu");
    if (a.engine == "gpu" && !(gpu = gpu_open(a.gpu_device, model, view, error))) return report_error(error);
    // --engine points: the pixel centres in a fixed shuffled order (a multiplicative permutation),
    // each under the view's footprint, in batches of 4096 over the threads.
    std::unique_ptr<PointEvaluator> points;
    std::vector<double> xy;
    std::vector<Footprint> fps;
    std::vector<HeightSample> heights;
    const size_t count = size_t(w) * size_t(h);
    if (a.engine == "points") {
        points = std::make_unique<PointEvaluator>(model, view.plan.params);
        xy.resize(2 * count), fps.assign(count, view.plan.params.footprint);
        if (a.gradient) heights.resize(count);
        uint64_t step = 2654435761ULL % count;
        while (std::gcd(step, uint64_t(count)) != 1) ++step;
        for (size_t i = 0; i < count; ++i) {
            const size_t p = size_t((uint64_t(i) * step) % count);
            xy[2 * i] = pixel_to_texture(view.origin_x, view.scale_x, int64_t(p % size_t(w)));
            xy[2 * i + 1] = pixel_to_texture(view.origin_y, view.scale_y, int64_t(p / size_t(w)));
        }
    }
    bool failed = false;
    auto render = [&] {
        if (gpu) {
            failed = failed || !gpu_render(*gpu, 0, 0, int(w), int(h), frame.data(), error);
            return;
        }
        arena.execute([&] {
            if (points) {
                const uint32_t nc = model.output_channels();
                tbb::parallel_for(size_t(0), (count + 4095) / 4096, [&](size_t b) {
                    const size_t i = b * 4096, m = std::min<size_t>(4096, count - i);
                    points->evaluate(m, &xy[2 * i], &fps[i], &frame[i * nc], a.gradient ? &heights[i] : nullptr);
                });
            } else if (a.engine == "reference")
                render_reference(model, view, 0, 0, int(w), int(h), frame.data());
            else
                render_fast(model, view, 0, 0, int(w), int(h), frame.data(), kFastTile);
        });
    };
    render();  // warm-up (page faults, thread start)
    int frames = 0;
    auto t0 = std::chrono::steady_clock::now();
    double seconds = 0;
    do {
        render();
        ++frames;
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    } while (seconds < a.seconds && !failed);
    if (failed) return report_error(error);
    const double mpix = double(w) * double(h) * frames / seconds / 1e6;
    const double terms = terms_per_pixel(model, view);
    nlohmann::json j = {{"engine", a.engine},
                        {"isa", a.engine == "fast" || a.engine == "points" ? isa_name(kernel_isa()) : gpu ? gpu->renderer.c_str() : "scalar"},
                        {"gradient", a.gradient},
                        {"threads", threads},
                        {"size", a.size},
                        {"layer", a.layer},
                        {"frames", frames},
                        {"seconds", seconds},
                        {"mpix_per_s", mpix},
                        {"fps", frames / seconds},
                        {"terms_per_pixel", terms},
                        {"cosine_terms_per_s", mpix * 1e6 * terms},
                        {"peak_gflops", peak_gflops(threads)}};
    j["roof_fraction"] = j["cosine_terms_per_s"].get<double>() * 2.0 / (j["peak_gflops"].get<double>() * 1e9);
    std::printf("%s\n", j.dump().c_str());
    return 0;
}

}  // namespace lrp::cli
