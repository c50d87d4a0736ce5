// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise render MODEL.lrp -o OUT.exr --size WxH: a tiled float EXR of the texture.
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <vector>

#include "commands.h"
#include "colour_spaces.h"
#include "fast_engine.h"
#include "image_output.h"
#include "lrp.h"
#include "progress.h"

namespace lrp::cli {

namespace {

constexpr long long kMaxSide = 1LL << 20;  // 1048576: the largest side lrpnoise renders
constexpr int kTile = 64;                 // EXR tiles
constexpr int kBand = kFastTile;  // rows rendered (and streamed) at a time: whole EXR tile rows
static_assert(kBand % kTile == 0, "bands hold whole rows of EXR tiles");

std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int sig) {
    g_interrupted.store(true);
    std::signal(sig, SIG_DFL);  // a second signal ends the process at once
}

}  // namespace

void add_render(CLI::App& app, RenderArgs& a) {
    CLI::App* c = app.add_subcommand("render", "Render a model to a tiled float EXR");
    c->add_option("model", a.model, "Model file (.lrp)")->required();
    c->add_option("-o,--output", a.output, "EXR file to write")->required();
    c->add_option("--size", a.size, "Image size WxH in pixels (each side 1..1048576)")->required();
    c->add_option("--origin", a.origin,
                  "Texture position X,Y of the image's top-left corner (texture units)")
        ->capture_default_str();
    c->add_option("--scale", a.scale, "Texture units per pixel (> 0)")->capture_default_str();
    c->add_option("--seed", a.seed, "Seed (0..4294967295; default: the model's)")
        ->check(CLI::Range(0LL, 4294967295LL));
    c->add_option("--layer", a.layer,
                  "noise | structure | structure+shift | all (supplement fig. 1)")
        ->capture_default_str();
    c->add_option("--turbulence", a.turbulence,
                  "Turbulence sigma in texture units (0: off): structure read at x + sigma n_T(x)")
        ->capture_default_str();
    c->add_option("--out-colorspace", a.out_colorspace,
                  "OCIO colourspace of the EXR (default: the config's scene_linear)");
    c->add_option("--preview", a.preview,
                  "Also write a display-referred 8-bit preview of the same pixels (e.g. .png)");
    c->add_option("--engine", a.engine, "fast (SIMD + TBB, default) or reference (scalar)")
        ->check(CLI::IsMember({"fast", "reference"}))
        ->capture_default_str();
    c->add_option("--threads", a.threads, "Worker threads (0: all cores)")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
}

int run_render(const RenderArgs& a) {
    std::string ext = a.output.size() >= 4 ? a.output.substr(a.output.size() - 4) : "";
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".exr") return report_error(a.output + ": the output must be an .exr file");
    long long w = 0, h = 0;
    if (!parse_size(a.size, w, h)) return report_error("--size \"" + a.size + "\" is not WxH");
    if (w < 1 || h < 1) return report_error("--size " + a.size + " has a zero side");
    if (w > kMaxSide || h > kMaxSide)
        return report_error("--size " + a.size + " is too large (each side at most 1048576)");
    View view;
    if (!parse_pair(a.origin, view.origin_x, view.origin_y))
        return report_error("--origin \"" + a.origin + "\" is not X,Y (two finite numbers)");
    if (!(a.scale > 0) || !std::isfinite(a.scale))
        return report_error("--scale must be a finite number > 0");
    view.scale_x = view.scale_y = a.scale;
    double reach_x = std::fabs(view.origin_x) + double(w) * a.scale;
    double reach_y = std::fabs(view.origin_y) + double(h) * a.scale;
    if (reach_x > kMaxTextureCoordinate || reach_y > kMaxTextureCoordinate)
        return report_error("--origin/--scale reach texture coordinates beyond 1e9");

    if (!parse_layer(a.layer, view.params.layer))
        return report_error("--layer \"" + a.layer +
                            "\" is not one of noise, structure, structure+shift, all");
    if (!(a.turbulence >= 0) || !std::isfinite(a.turbulence) || a.turbulence > 1e6)
        return report_error("--turbulence must be a finite number in 0..1e6");
    view.params.turbulence = float(a.turbulence);

    ColourSpaces spaces;
    std::string error;
    if (!spaces.load(error)) return report_error(error);
    const std::string out_cs = a.out_colorspace.empty() ? spaces.scene_linear() : a.out_colorspace;
    if (!spaces.has(out_cs))
        return report_error("--out-colorspace \"" + out_cs + "\" is not in the OCIO config " +
                            spaces.config_path());
    if (!a.preview.empty() && a.preview == a.output)
        return report_error("--preview must not be the output file");

    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    view.params.seed = a.seed >= 0 ? uint32_t(a.seed) : model.seed;
    const int threads = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    const int nc = int(model.output_channels());
    const std::vector<std::string> names = model.output_names();
    OIIO::ParamValueList attrs;
    // OIIO's EXR writer keeps no "oiio:ColorSpace" (it reads every EXR back as linear), so the
    // colourspace also goes in plain string attributes that survive the file.
    attrs.attribute("oiio:ColorSpace", out_cs);
    attrs.attribute("colorspace", out_cs);
    attrs.attribute("lrp:colorspace", out_cs);
    attrs.attribute("lrp:ocio_config", spaces.config_path());
    attrs.attribute("software", "lrpnoise " LRP_VERSION);
    attrs.attribute("lrp:source", model.source);
    attrs.attribute("lrp:cosines", int(model.cosines));
    attrs.attribute("lrp:strata", int(model.channels[0].strata.size()));
    attrs.attribute("lrp:welch_block", int(model.welch_block));
    attrs.attribute("lrp:seed", int(view.params.seed));  // as int32 bits; lrp:seed_text is exact
    attrs.attribute("lrp:seed_text", std::to_string(view.params.seed));
    attrs.attribute("lrp:origin", OIIO::TypeDesc(OIIO::TypeDesc::DOUBLE, 2),
                    std::vector<double>{view.origin_x, view.origin_y}.data());
    attrs.attribute("lrp:scale", OIIO::TypeDesc::DOUBLE, &view.scale_x);
    attrs.attribute("lrp:engine", a.engine);
    attrs.attribute("lrp:layer", layer_name(view.params.layer));
    attrs.attribute("lrp:turbulence", view.params.turbulence);
    attrs.attribute("lrp:structure", model.channels[0].structure.proportion);
    std::string deltas;
    for (const Stratum& st : model.channels[0].strata)
        deltas += (deltas.empty() ? "" : ",") + std::to_string(st.delta);
    attrs.attribute("lrp:delta", deltas);

    BandedImageWriter writer;
    if (!writer.open_tiled_exr(a.output, int(w), int(h), names, kTile, attrs, error))
        return report_error(error);
    BandedImageWriter preview;
    if (!a.preview.empty() && !preview.open_preview(a.preview, int(w), int(h), nc, error))
        return report_error(error);

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    Progress progress(uint64_t(w) * uint64_t(h));
    tbb::task_arena arena(threads);
    std::vector<float> band(size_t(w) * kBand * nc), display;
    for (long long y0 = 0; y0 < h; y0 += kBand) {
        const int rows = int(std::min<long long>(kBand, h - y0));
        arena.execute([&] {
            if (a.engine == "reference")
                render_reference(model, view, 0, y0, int(w), rows, band.data(), kTile,
                                 &g_interrupted);
            else
                render_fast(model, view, 0, y0, int(w), rows, band.data(), kFastTile,
                            &g_interrupted);
        });
        if (g_interrupted.load()) break;
        const size_t count = size_t(w) * size_t(rows);
        if (!a.preview.empty()) {
            display = band;
            if (!spaces.to_display(display.data(), count, nc, error) ||
                !preview.write_band(int(y0), rows, display.data(), error))
                return report_error(error);
        }
        if (!spaces.convert(band.data(), count, nc, spaces.scene_linear(), out_cs, error))
            return report_error(error);
        if (!writer.write_band(int(y0), rows, band.data(), error)) return report_error(error);
        progress.update(uint64_t(y0 + rows) * uint64_t(w));
    }
    progress.finish();
    if (g_interrupted.load()) {
        writer.abandon();
        preview.abandon();
        return report_error(a.output + ": interrupted; no file written") + 129;
    }
    if (!writer.finish(error)) return report_error(error);
    if (!a.preview.empty() && !preview.finish(error)) return report_error(error);
    return 0;
}

}  // namespace lrp::cli
