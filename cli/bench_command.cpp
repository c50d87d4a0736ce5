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

#include "cli/commands.h"
#include "src/engine/fma_roof.h"
#include "src/engine/isa.h"
#include "cli/gpu_run.h"
#include "src/io/render_options.h"

namespace lrp::cli {

namespace {

// Pixels of one band of a benchmarked frame (16 MB a channel), and points of one batch.
constexpr uint64_t kBenchBandPixels = uint64_t(1) << 22;
constexpr size_t kPointBatch = 4096;

}  // namespace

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
    // The frame is rendered band by band into one band's buffer: memory is the same at any size
    // (a frame of 16384^2 RGB is 3 GB), and a band is large enough for every engine's tiles and
    // threads.
    const size_t channels = view_channels(model, view);
    const long long band = std::clamp<long long>(static_cast<long long>(kBenchBandPixels) / w, 1, h);
    std::vector<float> frame(size_t(w) * band * channels);
    tbb::task_arena arena(threads);
    std::unique_ptr<GpuRun> gpu;
    if (a.gpu_device >= 0 && a.engine != "gpu") return report_usage("--gpu-device needs --engine gpu");
    if (a.engine == "gpu" && !(gpu = gpu_open(a.gpu_device, model, view, error))) return report_error(error);
    // --engine points: the pixel centres in a fixed shuffled order (a multiplicative permutation),
    // each under the view's footprint, in batches of kPointBatch over the threads; each batch
    // makes its positions (a few operations a point, under 1% of an evaluation) into its own
    // buffers.
    std::unique_ptr<PointEvaluator> points;
    const size_t count = size_t(w) * size_t(h);
    uint64_t step = 1;
    if (a.engine == "points") {
        points = std::make_unique<PointEvaluator>(model, view.plan.params);
        step = 2654435761ULL % count;
        while (std::gcd(step, uint64_t(count)) != 1) ++step;
    }
    const std::vector<Footprint> fps(kPointBatch, view.plan.params.footprint);
    bool failed = false;
    auto render_points = [&] {
        const uint32_t nc = model.output_channels();
        tbb::parallel_for(size_t(0), (count + kPointBatch - 1) / kPointBatch, [&](size_t b) {
            const size_t first = b * kPointBatch, m = std::min<size_t>(kPointBatch, count - first);
            std::vector<double> xy(2 * m);
            std::vector<float> out(m * nc);
            std::vector<HeightSample> heights(a.gradient ? m : 0);
            for (size_t i = 0; i < m; ++i) {
                const size_t p = size_t((uint64_t(first + i) * step) % count);
                xy[2 * i] = pixel_to_texture(view.origin_x, view.scale_x, int64_t(p % size_t(w)));
                xy[2 * i + 1] = pixel_to_texture(view.origin_y, view.scale_y, int64_t(p / size_t(w)));
            }
            points->evaluate(m, xy.data(), fps.data(), out.data(), a.gradient ? heights.data() : nullptr);
        });
    };
    auto render = [&] {
        if (points) return arena.execute(render_points);
        for (long long y0 = 0; y0 < h && !failed; y0 += band) {
            const int rows = int(std::min(band, h - y0));
            if (gpu) {
                failed = !gpu_render(*gpu, 0, y0, int(w), rows, frame.data(), error);
                continue;
            }
            arena.execute([&] {
                if (a.engine == "reference")
                    render_reference(model, view, 0, y0, int(w), rows, frame.data());
                else
                    render_fast(model, view, 0, y0, int(w), rows, frame.data(), kFastTile);
            });
        }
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
                        {"isa", a.engine == "fast" || a.engine == "points" ? isa_name(kernel_isa())
                                : gpu                                      ? gpu->renderer.c_str()
                                                                           : "scalar"},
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
                        {"peak_gflops", fma_peak_gflops(threads)}};
    j["roof_fraction"] = j["cosine_terms_per_s"].get<double>() * 2.0 / (j["peak_gflops"].get<double>() * 1e9);
    std::printf("%s\n", j.dump().c_str());
    return 0;
}

}  // namespace lrp::cli
