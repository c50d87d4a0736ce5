// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise trace: stills and turntables of a textured mesh, ray traced with Embree
// (docs/trace.md). Every frame is a pure function of the arguments: a farm splits a turntable
// with --frames and the frames are the same bits as a full run's; --resume skips frames whose
// file is complete.
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include <lrp/lrp.h>

#include "cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/text.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_output.h"
#include "src/io/view_text.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "trace/trace_job.h"

namespace lrp::cli {

namespace {

constexpr int kExrTile = 64;

// The path of frame f: the last run of '#' in `pattern` replaced by f, zero-padded to the run's
// length; the pattern itself when it has none.
std::string frame_path(const std::string& pattern, int f) {
    const size_t end = pattern.find_last_of('#');
    if (end == std::string::npos) return pattern;
    size_t begin = end;
    while (begin > 0 && pattern[begin - 1] == '#') --begin;
    // Any run length: a fixed buffer cut 32 or more '#' short, and every frame went to one file.
    std::string digits = std::to_string(f);
    if (digits.size() < end - begin + 1) digits.insert(0, end - begin + 1 - digits.size(), '0');
    return pattern.substr(0, begin) + digits + pattern.substr(end + 1);
}

bool parse_frames(const std::string& text, int frames, int& first, int& last, std::string& error) {
    first = 1, last = frames;
    if (text.empty()) return true;
    long long a = 0, b = 0;
    const size_t dash = text.find('-');
    const bool ok = dash == std::string::npos
                        ? parse_int(text, a) && (b = a, true)
                        : parse_int(text.substr(0, dash), a) && parse_int(text.substr(dash + 1), b);
    if (!ok || a > b) return error = "--frames \"" + text + "\" is not A-B or A (frame numbers, A <= B)", false;
    if (a < 1 || b > frames)
        return error = "--frames " + text + " is outside the turntable's frames 1-" + std::to_string(frames), false;
    first = int(a), last = int(b);
    return true;
}

}  // namespace

namespace {

// No output may be an input or another output: two frames (or previews) whose paths resolve
// to one file, through a symbolic link or `..`, would overwrite each other, and --resume
// would keep the survivor for both.
bool check_outputs(const TraceArgs& a, int first, int last, std::string& error) {
    std::map<std::string, std::string> targets;  // resolved path -> the output it is
    const auto distinct = [&](const std::string& path) {
        const auto [at, inserted] = targets.emplace(resolve_output_path(path), path);
        if (inserted) return true;
        return error = "\"" + path + "\" and \"" + at->second + "\" are one file (" + at->first +
                       "): each frame needs its own",
               false;
    };
    for (int f = first; f <= last; ++f) {
        std::vector<std::string> inputs = {a.model};
        if (!a.mesh.empty()) inputs.push_back(a.mesh);
        if (!check_output_path(frame_path(a.output, f), inputs, error)) return false;
        if (!a.preview.empty()) {
            inputs.push_back(frame_path(a.output, f));
            if (!check_output_path(frame_path(a.preview, f), inputs, error)) return false;
            if (same_target(frame_path(a.preview, f), frame_path(a.output, f)))
                return error = "--preview must not be the output file", false;
        }
        if (!distinct(frame_path(a.output, f))) return false;
        if (!a.preview.empty() && !distinct(frame_path(a.preview, f))) return false;
    }
    return true;
}

OIIO::ParamValueList header(const std::vector<trace::FrameAttribute>& attributes) {
    OIIO::ParamValueList attrs;
    for (const trace::FrameAttribute& x : attributes) {
        switch (x.type) {
            case trace::FrameAttribute::Type::Text: attrs.attribute(x.name, x.text); break;
            case trace::FrameAttribute::Type::Int: attrs.attribute(x.name, x.integer); break;
            case trace::FrameAttribute::Type::Float: attrs.attribute(x.name, x.number); break;
            case trace::FrameAttribute::Type::Matrix44: attrs.attribute(x.name, OIIO::TypeMatrix44, x.matrix); break;
        }
    }
    return attrs;
}

void print_stats(int frame, double seconds, const trace::TraceStats& stats, int threads) {
    const double busy = stats.texture_seconds + stats.other_seconds;
    nlohmann::json j = {{"frame", frame},
                        {"seconds", seconds},
                        {"texture_share", busy > 0 ? stats.texture_seconds / busy : 0.0},
                        {"camera_rays", stats.camera_rays},
                        {"shadow_rays", stats.shadow_rays},
                        {"texture_points", stats.texture_points},
                        {"threads", threads}};
    std::printf("%s\n", j.dump().c_str());
    std::fflush(stdout);
}

// Frame f, streamed: a band of one row of EXR tiles (64 rows) is traced, converted and written
// (and its preview rows), then the next: memory is one band's whatever the frame's size. The
// exit status (0 when written).
int write_frame(const TraceArgs& a, const trace::TraceJob& job, int f, const ColourSpaces& spaces,
                const std::string& out_cs, tbb::task_arena& arena, int threads) {
    std::string error;
    const std::string path = frame_path(a.output, f);
    const trace::TraceOptions& o = job.options();
    const int channels = int(job.channel_names().size());
    trace::TraceStats stats;
    Progress progress(uint64_t(o.width) * uint64_t(o.height));
    const auto t0 = std::chrono::steady_clock::now();
    BandedImageWriter exr, preview;
    if (!exr.open_tiled_exr(path, o.width, o.height, job.channel_names(), kExrTile,
                            header(job.frame_attributes(f, out_cs)), error))
        return report_error(error);
    if (!a.preview.empty() && !preview.open_preview(frame_path(a.preview, f), o.width, o.height, 3, error))
        return report_error(error);
    std::vector<float> pixels, display;
    for (int y0 = 0; y0 < o.height; y0 += kExrTile) {
        const int rows = std::min(kExrTile, o.height - y0);
        const uint64_t before = uint64_t(y0) * uint64_t(o.width), band = uint64_t(rows) * uint64_t(o.width);
        const std::atomic<bool>* cancel = begin_cancellable();
        bool ok = false;
        arena.execute([&] {
            ok = job.trace_band(
                f, y0, rows, pixels, &stats, cancel,
                [&](double done) { progress.update(before + uint64_t(done * double(band))); }, error);
        });
        end_cancellable();
        if (!ok) {
            progress.finish();
            if (interrupted()) return report_error(path + ": interrupted; no file written") + 129;
            return report_error(error);
        }
        const size_t count = size_t(band);
        if (!a.preview.empty()) {
            // The beauty over black, through the display view.
            display.resize(count * 3);
            for (size_t i = 0; i < count; ++i)
                for (int c = 0; c < 3; ++c) display[i * 3 + c] = pixels[i * channels + c];
            if (!spaces.to_display(display.data(), count, 3, 3, error) ||
                !preview.write_band(y0, rows, display.data(), error))
                return report_error(error);
        }
        for (const int at : job.colour_channels())
            if (!spaces.convert(pixels.data() + at, count, channels, 3, spaces.scene_linear(), out_cs, error))
                return report_error(error);
        if (!exr.write_band(y0, rows, pixels.data(), error)) return report_error(error);
    }
    progress.finish();
    if (!exr.finish(error)) return report_error(error);
    if (!a.preview.empty() && !preview.finish(error)) return report_error(error);
    if (a.stats)
        print_stats(f, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), stats, threads);
    return 0;
}

}  // namespace

int run_trace(const TraceArgs& a) {
    // Bad option values and options that do not go together: exit status 2 (docs/cli.md).
    std::string error;
    trace::TraceOptions o;
    trace::Shape shape;
    if (!trace::trace_options(a.request, !a.mesh.empty(), o, shape, error)) return report_usage(error);
    int first = 1, last = 1;
    if (!parse_frames(a.frames, o.frames, first, last, error)) return report_usage(error);
    for (const auto& [option, pattern] : {std::pair<const char*, const std::string&>{"-o", a.output},
                                          std::pair<const char*, const std::string&>{"--preview", a.preview}})
        if (o.frames > 1 && !pattern.empty() && pattern.find('#') == std::string::npos)
            return report_usage(std::string(option) + " \"" + pattern + "\" needs #### (the frame number) for a " +
                                "turntable of " + std::to_string(o.frames) + " frames");
    if (std::filesystem::path(frame_path(a.output, 1)).extension() != ".exr")
        return report_usage("-o \"" + a.output +
                            "\": the output must be an .exr file (--preview writes the 8-bit image)");
    if (!check_outputs(a, first, last, error)) return report_error(error);
    // The mesh first, in a child process (a crash inside assimp's readers is an error, not the
    // end of this one), before anything here starts a thread.
    std::unique_ptr<trace::Mesh> mesh;
    if (!a.mesh.empty()) {
        mesh = std::make_unique<trace::Mesh>();
        if (!trace::load_mesh_isolated(a.mesh, *mesh, error)) return report_error(error);
    }
    ColourSpaces spaces;
    if (!spaces.load(error)) return report_error(error);
    const std::string out_cs = a.request.out_colorspace.empty() ? spaces.scene_linear() : a.request.out_colorspace;
    if (!spaces.has(out_cs))
        return report_error("--out-colorspace \"" + out_cs + "\" is not in the OCIO config " + spaces.config_path());
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    const int threads = a.request.threads > 0 ? int(a.request.threads) : tbb::info::default_concurrency();
    tbb::task_arena arena(threads);
    trace::TraceJob job;
    bool prepared = false;
    arena.execute([&] { prepared = job.prepare(a.request, model, std::move(mesh), a.mesh, error); });
    if (!prepared) return report_error(error);
    const trace::Mesh& m = job.mesh();
    if (m.skipped_nonfinite || m.skipped_degenerate)
        std::fprintf(stderr,
                     "lrpnoise: warning: %s: skipped %llu triangles with a NaN or infinite vertex and %llu "
                     "degenerate ones\n",
                     printable(job.mesh_name()).c_str(), (unsigned long long)m.skipped_nonfinite,
                     (unsigned long long)m.skipped_degenerate);
    const int channels = int(job.channel_names().size());
    for (int f = first; f <= last; ++f) {
        // A frame cut short by a killed task is redone: every pixel must read back.
        if (a.resume && finished_output(frame_path(a.output, f), o.width, o.height, channels, "lrp:frame", f,
                                        "lrp:trace", job.fingerprint(), true))
            continue;
        if (const int status = write_frame(a, job, f, spaces, out_cs, arena, threads)) return status;
    }
    return 0;
}

}  // namespace lrp::cli
