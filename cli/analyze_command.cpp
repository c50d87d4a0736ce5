// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise analyze INPUT -o MODEL.lrp: example image -> spectral model.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cli/commands.h"
#include "cli/report.h"
#include "src/analysis/example_file.h"
#include "src/core/atomic_file.h"
#include "src/core/text.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_input.h"
#include <lrp/lrp.h>

namespace lrp::cli {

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

int run_analyze(const AnalyzeArgs& a) {
    ColourSpaces spaces;
    std::string colorspace, error;
    if (!load_input_spaces(spaces, a.in_colorspace, error)) return report_error(error);
    // Before the (possibly long) analysis: the model must not replace the example, nor anything
    // that is not a regular file.
    if (!check_output_path(a.output, {a.input}, error)) return report_error(error);
    if (!a.report.empty()) {
        if (!check_output_path(a.report, {a.input}, error)) return report_error(error);
        if (same_target(a.report, a.output)) return report_error("--report must not be the model file");
    }
    Image image;
    ReadOptions ro;
    ro.spaces = &spaces;
    ro.in_colorspace = a.in_colorspace;
    ro.max_pixels = a.max_pixels;
    AnalysisOptions opt = a.options;
    opt.histogram = a.histogram != "off";
    opt.histogram_strength = a.histogram == "on" ? 1.0 : kHistogramAuto;
    opt.structure = a.structure == "auto" ? kStructureAuto : std::strtod(a.structure.c_str(), nullptr);
    // The memory the analysis will take, from the header, against --max-memory: refused before
    // any pixel is read, with what would fit.
    ro.admit = [&](int w, int h, int channels, std::string& why) {
        const uint64_t need = analysis_memory_estimate(w, h, channels, opt);
        if (need <= a.max_memory_mb << 20) return true;
        AnalysisOptions fixed = opt;
        fixed.structure = 0;
        const uint64_t without = analysis_memory_estimate(w, h, channels, fixed);
        char hint[64] = "", text[320];
        if (opt.structure == kStructureAuto && without < need)
            std::snprintf(hint, sizeof hint, "; --structure 0 needs %.1f GB", double(without) / 1e9);
        std::snprintf(text, sizeof text,
                      "analysing %dx%d needs about %.1f GB, over --max-memory %llu MB: raise --max-memory, or "
                      "give a smaller example (a crop or a resize)%s",
                      w, h, double(need) / 1e9, (unsigned long long)a.max_memory_mb, hint);
        why = text;
        return false;
    };
    if (!read_example(a.input, image, colorspace, error, ro)) return report_error(error);
    Model model;
    std::string note, budget;
    if (!analyze_example_file(image, a.input, opt, model, error, &note, &budget)) return report_error(error);
    if (!note.empty()) std::fprintf(stderr, "lrpnoise: note: %s: %s\n", printable(a.input).c_str(), note.c_str());
    if (!write_model(a.output, model, error)) return report_error(error);
    if (!a.report.empty() && !write_report(a.report, image, model, spaces, error))
        return report_error("--report: " + error);

    std::error_code ec;
    const auto bytes = std::filesystem::file_size(a.output, ec);
    const auto example_bytes = std::filesystem::file_size(a.input, ec);
    const Channel& ch = model.channels[0];
    const Structure& st = ch.structure;
    char structure[160];
    if (st.present())
        std::snprintf(structure, sizeof structure, "structure r = %.0f%% |R| = %.3f%% (raster %ux%u)",
                      100.0 * st.proportion, 100.0 * st.region_fraction, st.samples_x, st.samples_y);
    else
        std::snprintf(structure, sizeof structure, "no structure (r = 0)");
    std::printf(
        "%s (%.1f KB): %dx%d %s -> %s (%.1f KB): J = %u, %zu strata, Welch blocks %u, variance %.6g, "
        "%s%s%s; %s; %s\n",
        printable(a.input).c_str(), ec ? 0.0 : double(example_bytes) / 1024.0, image.width, image.height,
        colorspace.c_str(), printable(a.output).c_str(), double(bytes) / 1024.0, model.cosines, ch.strata.size(),
        model.welch_block, double(ch.variance), structure,
        model.palette.present() ? (", " + std::to_string(model.palette.size()) + " colours").c_str() : ", grey",
        opt.histogram ? ", histogram kept" : ", Gaussian values", budget.c_str(), printable(model.choice).c_str());
    return 0;
}

}  // namespace lrp::cli
