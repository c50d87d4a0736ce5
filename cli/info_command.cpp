// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise info MODEL.lrp: what a model holds.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "gpu_run.h"
#include "core/text.h"
#include <lrp/lrp.h>

namespace lrp::cli {

void add_info(CLI::App& app, InfoArgs& a) {
    CLI::App* c = app.add_subcommand("info", "Print what a model file holds");
    c->add_option("model", a.model, "Model file (.lrp)");
    c->add_flag("--gpu", a.gpu, "List the EGL devices that --engine gpu can use (vendor, renderer, OpenGL version)");
}

int run_info(const InfoArgs& a) {
    std::string error;
    if (a.gpu) {
        std::string text;
        if (!gpu_device_lines(text, error)) return report_error(error);
        std::printf("EGL devices:\n%s", text.c_str());
        if (a.model.empty()) return 0;
    }
    if (a.model.empty()) {
        std::fprintf(stderr, "lrpnoise: error: info: a model file is required (or --gpu)\n");
        return 2;
    }
    Model m;
    if (!read_model(a.model, m, error)) return report_error(error);
    std::error_code ec;
    auto bytes = std::filesystem::file_size(a.model, ec);
    std::printf("%s: lrpnoise model, format version %u, %.1f KB\n", printable(a.model).c_str(),
                Model::kFormatVersion, double(bytes) / 1024.0);
    std::printf("  input          %s, %u x %u px\n", m.source.empty() ? "-" : printable(m.source).c_str(),
                m.input_width, m.input_height);
    std::printf("  cosines J      %u asked, strata L %u asked\n", m.cosines, m.strata_asked);
    std::printf("  Welch blocks   %u x %u (bins 1/%u cycle/px)\n", m.welch_block, m.welch_block,
                m.welch_block);
    std::printf("  table          %u frequencies per sub-stratum, delta scale %g\n", m.table_size,
                double(m.delta_scale));
    std::printf("  default seed   %u\n", m.seed);
    if (m.palette.present()) {
        const Palette& p = m.palette;
        std::printf("  palette        %zu colours (scene-linear RGB, by luminance)\n", p.size());
        std::printf("    %-3s %-26s %-26s %7s %15s %9s\n", "k", "D_k", "V_k", "share", "v range",
                    "I(k)");
        for (size_t k = 0; k < p.size(); ++k)
            std::printf("    %-3zu %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.1f%% %7.2f %7.2f %9.3f\n", k,
                        double(p.colour[3 * k]), double(p.colour[3 * k + 1]),
                        double(p.colour[3 * k + 2]), double(p.variation[3 * k]),
                        double(p.variation[3 * k + 1]), double(p.variation[3 * k + 2]),
                        100.0 * double(p.share[k]), double(p.v_min[k]), double(p.v_max[k]),
                        double(p.index_value[k]));
        std::string t;
        for (float x : p.threshold) t += (t.empty() ? "" : ", ") + std::to_string(x);
        std::printf("    index thresholds: %s\n", t.empty() ? "-" : t.c_str());
        if (p.coordinate.empty())
            std::printf("    coordinate: clamped to [v_min, v_max] (no value tables)\n");
        else
            std::printf("    coordinate: one value table per colour (eq. M22), %zu knots each\n",
                        p.coordinate.front().y.size());
    }
    for (const Channel& ch : m.channels) {
        std::printf("  channel %s: mean %.6g, variance %.6g (std %.6g), %zu strata, %zu cosines\n",
                    ch.name.c_str(), double(ch.mean), double(ch.variance),
                    std::sqrt(double(ch.variance)), ch.strata.size(), ch.amplitude.size());
        if (ch.histogram.present())
            std::printf("    values: Gaussianised; value table of %zu knots on z in [%.3f, %.3f] back to "
                        "[%.6g, %.6g] (eq. M22)\n",
                        ch.histogram.y.size(), double(ch.histogram.z_lo), double(ch.histogram.z_hi),
                        double(ch.histogram.y.front()), double(ch.histogram.y.back()));
        const Structure& st = ch.structure;
        if (st.present()) {
            std::printf("    structure: r = %.1f%%, |R| = %.3f%% of the spectrum, energy %.6g "
                        "(%.1f%%)\n",
                        100.0 * st.proportion, 100.0 * st.region_fraction, double(st.energy),
                        100.0 * double(st.energy) / double(ch.variance));
            std::printf("    structure blocks: %u x %u of %.1f x %.1f px after %u halvings, J_R = "
                        "%u, %zu amplitudes and phases, %.1f KB, relative RMS error %.4f\n",
                        st.blocks_x, st.blocks_y, double(m.input_width) / st.blocks_x,
                        double(m.input_height) / st.blocks_y, st.halvings, st.cosines,
                        st.block_count() * st.cosines, double(st.terms.size()) * 4.0 / 1024.0,
                        double(st.relative_error));
        } else {
            std::printf("    structure: none (r = 0)\n");
        }
        std::printf("    %-8s %10s %6s %10s %10s %12s %8s\n", "stratum", "Delta(px)", "J_S",
                    "bins", "eff.bins", "energy", "share");
        for (size_t s = 0; s < ch.strata.size(); ++s) {
            const Stratum& st = ch.strata[s];
            std::printf("    %-8zu %10.3f %6u %10u %10.1f %12.6g %7.1f%%\n", s,
                        double(st.delta), st.count, st.bins, double(st.effective_bins),
                        double(st.energy),
                        100.0 * double(st.energy) / double(ch.variance));
        }
    }
    if (!m.turbulence.strata.empty())
        std::printf("  turbulence n_T: %zu strata, %zu cosines, unit variance\n",
                    m.turbulence.strata.size(), m.turbulence.amplitude.size());
    return 0;
}

}  // namespace lrp::cli
