// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise render MODEL.lrp -o OUT.exr --size WxH: a tiled float EXR of the texture.
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <vector>

#include <lrp/lrp.h>

#include "cli/commands.h"
#include "src/core/atomic_file.h"
#include "cli/gpu_run.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_output.h"
#include "src/io/udim.h"
#include "src/io/view_spec.h"
#include "cli/progress.h"
#include "cli/signals.h"

namespace lrp::cli {

namespace {

constexpr int kTile = 64;         // EXR tiles
constexpr int kBand = kFastTile;  // rows rendered (and streamed) at a time: whole EXR tile rows
static_assert(kBand % kTile == 0, "bands hold whole rows of EXR tiles");
// A band is rendered and written in blocks at most this wide, so that memory does not grow with
// the image's width (docs/engine.md, "Memory"): whole EXR tiles, and 32 fast-engine tiles, enough
// tasks for a 32-core machine.
constexpr int kBlockWidth = 32 * kFastTile;
static_assert(kBlockWidth % kTile == 0, "blocks hold whole EXR tiles");
// An 8-bit preview is written in whole scanlines, so its band is as wide as the image: it is
// for looking at, and limited to this width (a 65536 x 256 band of RGB floats is 192 MiB).
constexpr long long kMaxPreviewWidth = 65536;

// The options as a view, checked (the output's extension first, the preview's width last):
// false with the one-line message naming the option.
bool render_request(const RenderArgs& a, ViewRequest& r, AovRequest& aov, std::string& error) {
    std::string ext = a.output.size() >= 4 ? a.output.substr(a.output.size() - 4) : "";
    for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != ".exr") return error = a.output + ": the output must be an .exr file", false;
    if (!view_request(a.options, r, error)) return false;
    if (!a.preview.empty() && r.width > kMaxPreviewWidth)
        return error = "--preview is limited to images at most " + std::to_string(kMaxPreviewWidth) + " pixels wide",
               false;
    return aov_request(a.options, aov, error);
}

}  // namespace

namespace {

// The EXR header: which texture (view_spec.h), its colourspace, the engine, the normal's convention.
OIIO::ParamValueList exr_attributes(const Model& model, const ViewRequest& request, const View& view,
                                    const std::string& out_cs, const std::string& ocio_config,
                                    const std::string& engine, const AovRequest& aov) {
    OIIO::ParamValueList attrs;
    add_view_attributes(attrs, model, model_identity(model), request, view.plan.params.seed);
    // OIIO's EXR writer keeps no "oiio:ColorSpace" (it reads every EXR back as linear), so the
    // colourspace also goes in plain string attributes that survive the file.
    attrs.attribute("oiio:ColorSpace", out_cs);
    attrs.attribute("colorspace", out_cs);
    attrs.attribute("lrp:colorspace", out_cs);
    attrs.attribute("lrp:ocio_config", ocio_config);
    attrs.attribute("lrp:engine", engine);
    if (aov.normal) {
        attrs.attribute("lrp:normal",
                        "tangent space, OpenGL convention (+Y up the image; the texture's y runs down "
                        "the rows): N = normalize(-S dh/dx, S dh/dy, 1), components in [-1, 1], "
                        "S = lrp:bump_scale height units per texture unit");
        attrs.attribute("lrp:bump_scale", float(aov.bump_scale));
    }
    return attrs;
}

// The open outputs of a render and what goes into them.
struct Outputs {
    BandedImageWriter exr, preview;
    bool with_preview = false;
    std::string out_cs;
    const ColourSpaces* spaces = nullptr;
};

// Renders the view band by band (kBand rows), each band block by block (kBlockWidth columns,
// TBB-parallel inside a block on `threads`), streaming each block to the EXR as whole tiles; the
// preview takes whole bands. False with `error`, or with `cancel` set.
bool render_bands(const Model& model, const View& view, const AovRequest& aov, const RenderArgs& a, long long w,
                  long long h, int channels, Outputs& out, const std::atomic<bool>* cancel, GpuRun* gpu,
                  std::string& error) {
    const int colours = int(model.output_channels());
    const int threads = a.options.threads > 0 ? a.options.threads : tbb::info::default_concurrency();
    const int block_width = int(std::min<long long>(kBlockWidth, w));
    Progress progress(uint64_t(w) * uint64_t(h));
    tbb::task_arena arena(threads);
    std::vector<float> block(size_t(block_width) * kBand * view_channels(model, view)), composed, display;
    if (out.with_preview) display.resize(size_t(w) * kBand * size_t(colours));
    for (long long y0 = 0; y0 < h; y0 += kBand) {
        const int rows = int(std::min<long long>(kBand, h - y0));
        for (long long x0 = 0; x0 < w; x0 += block_width) {
            const int cols = int(std::min<long long>(block_width, w - x0));
            if (gpu) {
                if (!gpu_render(*gpu, x0, y0, cols, rows, block.data(), error)) {
                    progress.finish();
                    return false;
                }
            } else {
                arena.execute([&] {
                    if (a.engine == "reference")
                        render_reference(model, view, x0, y0, cols, rows, block.data(), kTile, cancel);
                    else
                        render_fast(model, view, x0, y0, cols, rows, block.data(), kFastTile, cancel);
                });
            }
            if (cancel->load()) {
                progress.finish();
                return false;
            }
            const size_t count = size_t(cols) * size_t(rows);
            composed.resize(count * size_t(channels));
            compose(model, view, aov, block.data(), count, channels, composed.data());
            if (out.with_preview)
                for (size_t i = 0; i < count; ++i)
                    for (int c = 0; c < colours; ++c)
                        display[((i / cols) * size_t(w) + size_t(x0) + i % cols) * colours + c] =
                            composed[i * channels + c];
            if (!out.spaces->convert(composed.data(), count, channels, colours, out.spaces->scene_linear(), out.out_cs,
                                     error) ||
                !out.exr.write_block(int(x0), int(y0), cols, rows, composed.data(), error))
                return false;
            progress.update(uint64_t(y0) * uint64_t(w) + uint64_t(x0 + cols) * uint64_t(rows));
        }
        if (out.with_preview) {
            const size_t count = size_t(w) * size_t(rows);
            if (!out.spaces->to_display(display.data(), count, colours, colours, error) ||
                !out.preview.write_band(int(y0), rows, display.data(), error))
                return false;
        }
    }
    progress.finish();
    return true;
}

}  // namespace

namespace {

// One image of `request` to `output` (and its preview, where named): the EXR written then renamed,
// nothing left at either path on failure or interruption. `extra` joins the header.
int render_image(const RenderArgs& a, const Model& model, const ViewRequest& request, const AovRequest& aov,
                 const std::string& output, const std::string& preview, const ColourSpaces& spaces,
                 const std::string& out_cs, const OIIO::ParamValueList& extra) {
    std::string error;
    Outputs out;
    out.spaces = &spaces;
    out.out_cs = out_cs;
    const View view = make_render_view(model, request, aov);
    std::vector<std::string> names;
    if (!channel_names(model, aov, names, error)) return report_error(error);
    const int w = int(request.width), h = int(request.height);
    // The GPU opens before the output does: no device, no file.
    std::unique_ptr<GpuRun> gpu;
    if (a.gpu_device >= 0 && a.engine != "gpu") return report_usage("--gpu-device needs --engine gpu");
    if (a.engine == "gpu" && !(gpu = gpu_open(a.gpu_device, model, view, error))) return report_error(error);
    OIIO::ParamValueList attrs = exr_attributes(model, request, view, out.out_cs, spaces.config_path(),
                                                gpu ? "gpu (" + gpu->renderer + ")" : a.engine, aov);
    for (const OIIO::ParamValue& p : extra) attrs.add_or_replace(p);
    if (!out.exr.open_tiled_exr(output, w, h, names, kTile, attrs, error)) return report_error(error);
    out.with_preview = !preview.empty();
    if (out.with_preview && !out.preview.open_preview(preview, w, h, int(model.output_channels()), error))
        return report_error(error);

    const std::atomic<bool>* cancel = begin_cancellable();
    const bool rendered = render_bands(model, view, aov, a, w, h, int(names.size()), out, cancel, gpu.get(), error);
    end_cancellable();
    if (!rendered) {
        out.exr.abandon();
        out.preview.abandon();
        if (!interrupted()) return report_error(error);
        return report_error(output + ": interrupted; no file written") + 129;
    }
    if (!out.exr.finish(error)) return report_error(error);
    if (out.with_preview && !out.preview.finish(error)) return report_error(error);
    return 0;
}

// The colourspaces and the output's, checked.
bool output_colourspace(const RenderArgs& a, ColourSpaces& spaces, std::string& out_cs, std::string& error) {
    if (!spaces.load(error)) return false;
    out_cs = a.out_colorspace.empty() ? spaces.scene_linear() : a.out_colorspace;
    if (!spaces.has(out_cs))
        return error = "--out-colorspace \"" + out_cs + "\" is not in the OCIO config " + spaces.config_path(), false;
    return true;
}

std::string exact(double v) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
}

// Everything a UDIM tile's pixels depend on but its number: written into each tile's header, and
// what --resume compares a finished tile with.
std::string udim_fingerprint(const RenderArgs& a, const Model& model, const std::string& out_cs) {
    std::string aovs;
    for (const std::string& v : a.options.aovs) aovs += (aovs.empty() ? "" : ",") + v;
    return "model " + model_identity(model) + "; engine " + a.engine + "; seed " + std::to_string(a.options.seed) +
           "; layer " + a.options.layer + "; turbulence " + exact(a.options.turbulence) + "; filter " +
           a.options.filter + "; scale " + exact(a.options.scale) + "; texels " + std::to_string(a.texels) + "; aov " +
           aovs + "; bump " + exact(a.options.bump_scale) + "; colorspace " + out_cs;
}

// render --udim: one tiled EXR per tile of the set (io/udim.h), each its own view.
int run_udim_render(const RenderArgs& a) {
    std::string error;
    std::vector<UdimTile> tiles;
    if (!parse_udims(a.udim, tiles, error)) return report_usage(error);
    if (a.texels < 1) return report_usage("--udim needs --texels N (texels per UV unit)");
    if (!a.preview.empty()) return report_usage("--preview writes one image; it cannot be used with --udim");
    std::vector<std::string> paths(tiles.size());
    for (size_t k = 0; k < tiles.size(); ++k) {
        if (!udim_path(a.output, tiles[k], paths[k], error)) return report_usage(error);
        if (!check_output_path(paths[k], {a.model}, error)) return report_error(error);
    }
    // Every tile's view checked before the first is written.
    std::vector<ViewRequest> requests(tiles.size());
    AovRequest aov;
    for (size_t k = 0; k < tiles.size(); ++k) {
        RenderArgs b = a;
        double x = 0, y = 0;
        udim_origin(tiles[k], a.texels, a.options.scale, x, y);
        b.options.size = std::to_string(a.texels) + "x" + std::to_string(a.texels);
        b.options.origin = exact(x) + "," + exact(y);
        if (!render_request(b, requests[k], aov, error)) return report_error(error);
    }
    ColourSpaces spaces;
    std::string out_cs;
    if (!output_colourspace(a, spaces, out_cs, error)) return report_error(error);
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    std::vector<std::string> names;
    if (!channel_names(model, aov, names, error)) return report_error(error);
    const std::string print = udim_fingerprint(a, model, out_cs);
    for (size_t k = 0; k < tiles.size(); ++k) {
        // A tile cut short by a killed task is redone: every pixel must read back.
        if (a.resume && finished_output(paths[k], int(a.texels), int(a.texels), int(names.size()), "lrp:udim",
                                        tiles[k].number, "lrp:render", print, true))
            continue;
        OIIO::ParamValueList extra;
        extra.attribute("lrp:udim", tiles[k].number);
        extra.attribute("lrp:texels", int(a.texels));
        extra.attribute("lrp:render", print);
        const int rc = render_image(a, model, requests[k], aov, paths[k], "", spaces, out_cs, extra);
        if (rc != 0) return rc;
    }
    return 0;
}

}  // namespace

int run_render(const RenderArgs& a) {
    if (!a.udim.empty()) return run_udim_render(a);
    if (a.options.size.empty()) return report_usage("render needs --size WxH (or --udim with --texels)");
    ViewRequest request;
    AovRequest aov;
    std::string error;
    // Neither output may destroy the model, nor be the other output; checked first, so that a
    // folder given as the output is named as such.
    if (!check_output_path(a.output, {a.model}, error)) return report_error(error);
    if (!render_request(a, request, aov, error)) return report_error(error);
    ColourSpaces spaces;
    std::string out_cs;
    if (!output_colourspace(a, spaces, out_cs, error)) return report_error(error);
    if (!a.preview.empty()) {
        if (!check_output_path(a.preview, {a.model, a.output}, error)) return report_error(error);
        if (same_target(a.preview, a.output)) return report_error("--preview must not be the output file");
    }
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    return render_image(a, model, request, aov, a.output, a.preview, spaces, out_cs, {});
}

}  // namespace lrp::cli
