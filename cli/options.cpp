// SPDX-License-Identifier: BSD-3-Clause
// Every subcommand's options, bound to its Args (cli/commands.h) with CLI11, and the checks on an
// option's text. One file, so that CLI11 (a header library whose every includer compiles its
// options machinery: about 6 s a file) is compiled here and in main.cpp only; what each command
// does is in its own file.
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "src/core/text.h"
#include "src/io/view_text.h"

namespace lrp::cli {

CLI::Validator decimal_integer() {
    return CLI::Validator(
        [](std::string& text) {
            long long v;
            return parse_int(text, v) ? std::string() : "\"" + printable(text) + "\" is not a decimal integer";
        },
        "INT");
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& text) {
            double v;
            return parse_double(text, v) ? std::string() : "\"" + printable(text) + "\" is not a finite number";
        },
        "NUMBER");
}

CLI::Validator positive_at_most(double limit) {
    return CLI::Validator(
        [limit](std::string& text) {
            double v;
            if (!parse_double(text, v) || !(v > 0.0) || v > limit) {
                char bound[32];
                std::snprintf(bound, sizeof bound, "%g", limit);
                return "\"" + printable(text) + "\" is not a number above 0 and at most " + bound;
            }
            return std::string();
        },
        "NUMBER");
}

void add_analyze(CLI::App& app, AnalyzeArgs& a) {
    CLI::App* c = app.add_subcommand("analyze", "Analyse an example image into a model (.lrp)");
    c->add_option("input", a.input, "Example image (any format OpenImageIO reads)")->required();
    c->add_option("-o,--output", a.output, "Model file to write (.lrp)")->required();
    c->add_option("--cosines", a.options.cosines, "J: cosines per local noise, all strata together")
        ->check(decimal_integer())
        ->check(CLI::Range(1u, kMaxCosines))
        ->capture_default_str();
    c->add_option("--strata", a.options.strata, "L: number of strata")
        ->check(decimal_integer())
        ->check(CLI::Range(1u, kMaxStrata))
        ->capture_default_str();
    c->add_option("--seed", a.options.seed, "Default render seed stored in the model (0..4294967295)")
        ->check(decimal_integer())
        ->capture_default_str();
    c->add_option("--structure", a.structure,
                  "r: share of the energy whose phases are kept, 0..1 (paper: 0.30-0.35), or auto: chosen "
                  "for the example by rendering candidates and comparing their texture statistics with it")
        ->check(CLI::Validator(
            [](std::string& v) -> std::string {
                if (v == "auto") return {};
                char* end = nullptr;
                const double r = std::strtod(v.c_str(), &end);
                if (v.empty() || *end || !std::isfinite(r) || r < 0.0 || r > 1.0)
                    return "must be auto or a number in [0, 1]";
                return {};
            },
            "auto|R"))
        ->capture_default_str();
    c->add_option("--colors", a.options.colors, "K: dominant colours of a colour example (supplement section 2)")
        ->check(decimal_integer())
        ->check(CLI::Range(1u, kMaxColors))
        ->capture_default_str();
    c->add_flag("--grey", a.options.grey, "Analyse a colour example's luminance only (one channel)");
    c->add_option("--in-colorspace", a.in_colorspace,
                  "OCIO colourspace of the input (default: the file's metadata, else sRGB for "
                  "8/16-bit, linear for float)");
    c->add_option("--max-pixels", a.max_pixels,
                  "Refuse examples with more pixels than this (read from the header, before any pixel)")
        ->check(decimal_integer())
        ->check(CLI::Range(uint64_t(256), uint64_t(1) << 40))
        ->capture_default_str();
    c->add_option("--max-memory", a.max_memory_mb,
                  "Refuse examples whose analysis would need more than this many MB (estimated from the "
                  "header and the options, before any pixel)")
        ->check(decimal_integer())
        ->check(CLI::Range(uint64_t(256), uint64_t(1) << 30))
        ->capture_default_str();
    c->add_option("--histogram", a.histogram,
                  "auto: keep the example's value distribution (its histogram, eq. M22) as far as the "
                  "spectrum allows (a grey table is weakened where the noise carries the example and the "
                  "whole table would cost spectrum; the summary line says so); on: keep all of it; off: "
                  "Gaussian values, as the random-phase noise makes them")
        ->check(CLI::IsMember({"auto", "on", "off"}))
        ->capture_default_str();
    c->add_option("--max-kb", a.options.max_kb,
                  "Size budget of the model in KB: the structure's raster is made coarser (its finest detail "
                  "left to the random phase) until the model fits; the summary line says what that gave up")
        ->check(positive_at_most(kMaxBudgetKb))
        ->capture_default_str();
    c->add_option("--report", a.report,
                  "Also write a contact sheet (8-bit, e.g. .png): the example beside renders of its size and "
                  "twice it, the layers, the log-PSDs and the histograms");
    c->add_option("--delta-scale", a.options.delta_scale,
                  "Multiply the window size rule by this factor (supplement fig. 9-11)")
        ->check(finite_number())
        ->check(CLI::Range(0.01f, 100.0f))
        ->capture_default_str();
}

void add_render(CLI::App& app, RenderArgs& a) {
    CLI::App* c = app.add_subcommand("render", "Render a model to a tiled float EXR");
    c->add_option("model", a.model, "Model file (.lrp)")->required();
    c->add_option("-o,--output", a.output, "EXR file to write; with --udim, <UDIM> is replaced by each tile's number")
        ->required();
    CLI::Option* size = c->add_option("--size", a.options.size, "Image size WxH in pixels (each side 1..1048576)");
    CLI::Option* origin = c->add_option("--origin", a.options.origin,
                                        "Texture position X,Y of the image's top-left corner (texture units)")
                              ->capture_default_str();
    CLI::Option* udim =
        c->add_option("--udim", a.udim,
                      "A UDIM set instead of one image: tiles 1001-1010, or a list such as 1001,1002,1011 "
                      "(docs/udim.md); one EXR per tile")
            ->excludes(size)
            ->excludes(origin);
    c->add_option("--texels", a.texels, "With --udim: texels per UV unit, each tile's EXR N x N (1..65536)")
        ->check(decimal_integer())
        ->check(CLI::Range(1LL, 65536LL))
        ->needs(udim);
    c->add_flag("--resume", a.resume, "With --udim: keep the tiles whose file is complete (the same render's)")
        ->needs(udim);
    c->add_option("--scale", a.options.scale, "Texture units per pixel (> 0)")
        ->check(finite_number())
        ->capture_default_str();
    c->add_option("--filter", a.options.filter,
                  "box: each pixel shows the texture filtered over its footprint (anti-aliased when "
                  "--scale > 1); none: point samples")
        ->capture_default_str();
    c->add_option("--seed", a.options.seed, "Seed (0..4294967295; default: the model's)")
        ->check(decimal_integer())
        ->check(CLI::Range(0LL, kMaxSeed));
    c->add_option("--layer", a.options.layer, "noise | structure | structure+shift | all (supplement fig. 1)")
        ->capture_default_str();
    c->add_option("--turbulence", a.options.turbulence,
                  "Turbulence sigma in texture units (0: off): structure read at x + sigma n_T(x)")
        ->check(finite_number())
        ->capture_default_str();
    c->add_option("--aov", a.options.aovs,
                  "Extra channels, comma-separated: height (the value, or a colour model's palette "
                  "index), gradient (gradient.X, gradient.Y: its derivatives per texture unit), normal "
                  "(N.X, N.Y, N.Z: tangent-space normal, OpenGL convention)")
        ->delimiter(',');
    c->add_option("--bump-scale", a.options.bump_scale, "Height units per texture unit for --aov normal")
        ->check(finite_number())
        ->capture_default_str();
    c->add_option("--out-colorspace", a.out_colorspace,
                  "OCIO colourspace of the EXR's colour channels (default: the config's scene_linear)");
    c->add_option("--preview", a.preview, "Also write a display-referred 8-bit preview of the same pixels (e.g. .png)");
    c->add_option("--engine", a.engine,
                  "fast (SIMD + TBB, default), reference (scalar) or gpu (the GLSL mirror through headless "
                  "EGL, when built with it)")
        ->check(CLI::IsMember(engine_names()))
        ->capture_default_str();
    c->add_option("--gpu-device", a.gpu_device, "EGL device of --engine gpu (lrpnoise info --gpu lists them)")
        ->check(decimal_integer())
        ->check(CLI::Range(0, 1024));
    c->add_option("--threads", a.options.threads, "Worker threads (0: all cores)")
        ->check(decimal_integer())
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
}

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
    c->add_option("--layer", a.layer, "noise | structure | structure+shift | all")->capture_default_str();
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

void add_info(CLI::App& app, InfoArgs& a) {
    CLI::App* c = app.add_subcommand("info", "Print what a model file holds");
    c->add_option("model", a.model, "Model file (.lrp)");
    c->add_flag("--gpu", a.gpu, "List the EGL devices that --engine gpu can use (vendor, renderer, OpenGL version)");
}

#ifdef LRP_HAVE_OSL
void add_export_osl(CLI::App& app, ExportOslArgs& a) {
    CLI::App* c = app.add_subcommand("export-osl", "Write a model as a self-contained OSL shader (docs/osl.md)");
    c->add_option("model", a.model, "Model file (.lrp)")->required();
    c->add_option("-o,--output", a.output, "Shader source to write (.osl)")->required();
    c->add_option("--shader-name", a.shader_name,
                  "Name of the shader (an OSL identifier; default: from the output's file name)")
        ->each([&a](const std::string&) { a.named = true; });
}
#endif

#ifdef LRP_HAVE_OSL
void add_export_mtlx(CLI::App& app, ExportMtlxArgs& a) {
    CLI::App* c =
        app.add_subcommand("export-mtlx",
                           "Write a model as a MaterialX node: NAME.mtlx and its OSL implementation NAME_genosl.osl "
                           "(docs/materialx.md)");
    c->add_option("model", a.model, "Model file (.lrp)")->required();
    c->add_option("-o,--output", a.output, "Document to write (.mtlx); the implementation goes beside it")->required();
    c->add_option("--node-name", a.node_name,
                  "The node is lrpnoise_NAME (NAME an OSL identifier; default: from the output's file name)")
        ->each([&a](const std::string&) { a.named = true; });
}
#endif

#ifdef LRP_HAVE_TRACE
void add_trace(CLI::App& app, TraceArgs& a) {
    CLI::App* c = app.add_subcommand("trace", "Ray trace a textured mesh (Embree): stills and turntables to EXR");
    c->add_option("--model", a.model, "Model file (.lrp)")->required();
    c->add_option("mesh", a.mesh, "Mesh file: OBJ, PLY, glTF 2 (.gltf, .glb), FBX or Collada (default: --shape)");
    c->add_option("-o,--output", a.output, "Output EXR; with --turntable, #### is replaced by the frame number")
        ->required();
    // The frame's options, from the one table (trace/trace_request.h): their ranges are checked
    // there, for Model.trace() too; here only their spelling (view_text.h's).
    for (const trace::TraceOptionRow& row : trace::trace_option_table()) {
        const std::string name = std::string("--") + row.name;
        CLI::Option* option = row.text ? c->add_option(name, a.request.*row.text, row.help)
                              : row.integer
                                  ? c->add_option(name, a.request.*row.integer, row.help)->check(decimal_integer())
                                  : c->add_option(name, a.request.*row.number, row.help)->check(finite_number());
        if (row.show_default) option->capture_default_str();
    }
    c->add_option("--frames", a.frames, "Frames to render, A-B or A (1-based; default: all)");
    c->add_flag("--resume", a.resume, "Skip frames whose file is complete (the same render's)");
    c->add_option("--preview", a.preview,
                  "Also write an 8-bit preview (PNG, ...) through the OCIO display view; "
                  "#### as in -o");
    c->add_flag("--stats", a.stats, "Print one JSON line per frame on stdout: seconds, texture share, rays");
}
#endif

}  // namespace lrp::cli
