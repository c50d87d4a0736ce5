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
