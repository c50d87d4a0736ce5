// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/model_info.h"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "src/core/text.h"

namespace lrp {

namespace {

using nlohmann::json;

json nullable(const std::string& s) { return s.empty() ? json(nullptr) : json(s); }

// Every figure derived here, once; the text below only formats them (a percentage is 100 times
// the stored fraction, as the CLI always printed it).
json model_info(const Model& m, const std::string& file, uint64_t bytes) {
    json j;
    j["file"] = nullable(file);
    j["format_version"] = Model::kFormatVersion;
    j["kb"] = double(bytes) / 1024.0;
    j["source"] = nullable(m.source);
    j["input_width"] = m.input_width;
    j["input_height"] = m.input_height;
    j["cosines"] = m.cosines;
    j["strata_asked"] = m.strata_asked;
    j["welch_block"] = m.welch_block;
    j["table_size"] = m.table_size;
    j["delta_scale"] = double(m.delta_scale);
    j["seed"] = m.seed;
    j["choice"] = nullable(m.choice);
    j["shift"] = nullptr;
    if (m.shift.present()) {
        json lattice = json::array();
        for (uint32_t v = 0; v < m.shift.lattice_rank; ++v)
            lattice.push_back({m.shift.lattice[2 * v], m.shift.lattice[2 * v + 1]});
        const ShiftGrid& g = m.shift;
        j["shift"] = {{"cell", {g.cell_x, g.cell_y}},
                      {"origin", {g.origin_x, g.origin_y}},
                      {"shear", g.shear},
                      {"quantum", g.quantum},
                      {"fade", {g.fade_x, g.fade_y}},
                      {"lattice", lattice},
                      {"correlation", {g.correlation_x, g.correlation_y}}};
    }
    j["palette"] = nullptr;
    if (m.palette.present()) {
        const Palette& p = m.palette;
        json colours = json::array();
        for (size_t k = 0; k < p.size(); ++k)
            colours.push_back({{"k", k},
                               {"colour", {p.colour[3 * k], p.colour[3 * k + 1], p.colour[3 * k + 2]}},
                               {"variation", {p.variation[3 * k], p.variation[3 * k + 1], p.variation[3 * k + 2]}},
                               {"share", p.share[k]},
                               {"v_min", p.v_min[k]},
                               {"v_max", p.v_max[k]},
                               {"index_value", p.index_value[k]}});
        j["palette"] = {
            {"colours", colours},
            {"thresholds", p.threshold},
            {"coordinate_knots", p.coordinate.empty() ? json(nullptr) : json(p.coordinate.front().y.size())}};
    }
    json channels = json::array();
    for (const Channel& ch : m.channels) {
        json c = {{"name", ch.name},
                  {"mean", ch.mean},
                  {"variance", ch.variance},
                  {"std", std::sqrt(double(ch.variance))},
                  {"cosines", ch.amplitude.size()},
                  {"histogram", nullptr},
                  {"structure", nullptr}};
        if (ch.histogram.present())
            c["histogram"] = {{"knots", ch.histogram.y.size()},
                              {"z_lo", ch.histogram.z_lo},
                              {"z_hi", ch.histogram.z_hi},
                              {"y_lo", ch.histogram.y.front()},
                              {"y_hi", ch.histogram.y.back()}};
        const Structure& st = ch.structure;
        if (st.present())
            c["structure"] = {{"proportion", st.proportion},
                              {"region_fraction", st.region_fraction},
                              {"energy", st.energy},
                              {"share_percent", 100.0 * double(st.energy) / double(ch.variance)},
                              {"samples_x", st.samples_x},
                              {"samples_y", st.samples_y},
                              {"sample_spacing", double(m.input_width) / st.samples_x},
                              {"levels", st.levels.size()},
                              {"relative_error", st.relative_error}};
        json strata = json::array();
        for (const Stratum& s : ch.strata)
            strata.push_back({{"delta", s.delta},
                              {"count", s.count},
                              {"bins", s.bins},
                              {"effective_bins", s.effective_bins},
                              {"energy", s.energy},
                              {"share_percent", 100.0 * double(s.energy) / double(ch.variance)}});
        c["strata"] = strata;
        channels.push_back(c);
    }
    j["channels"] = channels;
    j["turbulence"] = nullptr;
    if (!m.turbulence.strata.empty())
        j["turbulence"] = {{"strata", m.turbulence.strata.size()}, {"cosines", m.turbulence.amplitude.size()}};
    return j;
}

// printf into a string.
__attribute__((format(printf, 2, 3))) void put(std::string& out, const char* format, ...) {
    char line[512];
    va_list args;
    va_start(args, format);
    const int n = std::vsnprintf(line, sizeof line, format, args);
    va_end(args);
    if (n < 0) return;
    if (size_t(n) < sizeof line) {
        out.append(line, size_t(n));
        return;
    }
    std::string big(size_t(n) + 1, '\0');
    va_start(args, format);
    std::vsnprintf(big.data(), big.size(), format, args);
    va_end(args);
    out.append(big.data(), size_t(n));
}

double num(const json& j) { return j.get<double>(); }
unsigned whole(const json& j) { return j.get<unsigned>(); }
size_t count(const json& j) { return j.get<size_t>(); }

}  // namespace

std::string model_info_json(const Model& model, const std::string& file, uint64_t bytes) {
    return model_info(model, file, bytes).dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string model_info_text(const Model& model, const std::string& file, uint64_t bytes) {
    const json j = model_info(model, file, bytes);
    std::string out;
    const std::string source = j["source"].is_null() ? "-" : printable(j["source"].get<std::string>());
    put(out, "%s: lrpnoise model, format version %u, %.1f KB\n", printable(file).c_str(), whole(j["format_version"]),
        num(j["kb"]));
    put(out, "  input          %s, %u x %u px\n", source.c_str(), whole(j["input_width"]), whole(j["input_height"]));
    put(out, "  cosines J      %u asked, strata L %u asked\n", whole(j["cosines"]), whole(j["strata_asked"]));
    put(out, "  Welch blocks   %u x %u (bins 1/%u cycle/px)\n", whole(j["welch_block"]), whole(j["welch_block"]),
        whole(j["welch_block"]));
    put(out, "  table          %u frequencies per sub-stratum, delta scale %g\n", whole(j["table_size"]),
        num(j["delta_scale"]));
    put(out, "  default seed   %u\n", whole(j["seed"]));
    if (!j["choice"].is_null()) put(out, "  chosen         %s\n", printable(j["choice"].get<std::string>()).c_str());
    if (!j["shift"].is_null()) {
        const json& g = j["shift"];
        std::string lattice;
        for (const json& v : g["lattice"]) {
            char text[64];
            std::snprintf(text, sizeof text, "%s(%.2f, %.2f)", lattice.empty() ? "" : ", ", num(v[0]), num(v[1]));
            lattice += text;
        }
        char stagger[64];
        if (num(g["quantum"]) > 0)
            std::snprintf(stagger, sizeof stagger, " + a random multiple of %.2f px", num(g["quantum"]));
        else
            std::snprintf(stagger, sizeof stagger, " + a random share of the cell");
        put(out,
            "  shift cells    %.1f x %.1f px from (%.2f, %.2f), rows staggered by %.2f px a row%s, fades %.3g x %.3g "
            "of a cell for copies correlated %.2f x %.2f; lattice %s\n",
            num(g["cell"][0]), num(g["cell"][1]), num(g["origin"][0]), num(g["origin"][1]), num(g["shear"]), stagger,
            num(g["fade"][0]), num(g["fade"][1]), num(g["correlation"][0]), num(g["correlation"][1]),
            lattice.empty() ? "none" : lattice.c_str());
    }
    if (!j["palette"].is_null()) {
        const json& p = j["palette"];
        put(out, "  palette        %zu colours (scene-linear RGB, by luminance)\n", p["colours"].size());
        put(out, "    %-3s %-26s %-26s %7s %15s %9s\n", "k", "D_k", "V_k", "share", "v range", "I(k)");
        for (const json& c : p["colours"])
            put(out, "    %-3zu %8.4f %8.4f %8.4f %8.4f %8.4f %8.4f %6.1f%% %7.2f %7.2f %9.3f\n", count(c["k"]),
                num(c["colour"][0]), num(c["colour"][1]), num(c["colour"][2]), num(c["variation"][0]),
                num(c["variation"][1]), num(c["variation"][2]), 100.0 * num(c["share"]), num(c["v_min"]),
                num(c["v_max"]), num(c["index_value"]));
        std::string t;
        for (const json& x : p["thresholds"]) t += (t.empty() ? "" : ", ") + std::to_string(num(x));
        put(out, "    index thresholds: %s\n", t.empty() ? "-" : t.c_str());
        if (p["coordinate_knots"].is_null())
            put(out, "    coordinate: clamped to [v_min, v_max] (no value tables)\n");
        else
            put(out, "    coordinate: one value table per colour (eq. M22), %zu knots each\n",
                count(p["coordinate_knots"]));
    }
    for (const json& ch : j["channels"]) {
        put(out, "  channel %s: mean %.6g, variance %.6g (std %.6g), %zu strata, %zu cosines\n",
            ch["name"].get<std::string>().c_str(), num(ch["mean"]), num(ch["variance"]), num(ch["std"]),
            ch["strata"].size(), count(ch["cosines"]));
        if (!ch["histogram"].is_null()) {
            const json& h = ch["histogram"];
            put(out,
                "    values: Gaussianised; value table of %zu knots on z in [%.3f, %.3f] back to "
                "[%.6g, %.6g] (eq. M22)\n",
                count(h["knots"]), num(h["z_lo"]), num(h["z_hi"]), num(h["y_lo"]), num(h["y_hi"]));
        }
        if (!ch["structure"].is_null()) {
            const json& st = ch["structure"];
            put(out, "    structure: r = %.1f%%, |R| = %.3f%% of the spectrum, energy %.6g (%.1f%%)\n",
                100.0 * num(st["proportion"]), 100.0 * num(st["region_fraction"]), num(st["energy"]),
                num(st["share_percent"]));
            put(out,
                "    structure raster: %u x %u samples (every %.3g px), 8-bit codes of %zu levels, relative RMS error %.4f\n",
                whole(st["samples_x"]), whole(st["samples_y"]), num(st["sample_spacing"]), count(st["levels"]),
                num(st["relative_error"]));
        } else {
            put(out, "    structure: none (r = 0)\n");
        }
        put(out, "    %-8s %10s %6s %10s %10s %12s %8s\n", "stratum", "Delta(px)", "J_S", "bins", "eff.bins", "energy",
            "share");
        size_t s = 0;
        for (const json& st : ch["strata"])
            put(out, "    %-8zu %10.3f %6u %10u %10.1f %12.6g %7.1f%%\n", s++, num(st["delta"]), whole(st["count"]),
                whole(st["bins"]), num(st["effective_bins"]), num(st["energy"]), num(st["share_percent"]));
    }
    if (!j["turbulence"].is_null())
        put(out, "  turbulence n_T: %zu strata, %zu cosines, unit variance\n", count(j["turbulence"]["strata"]),
            count(j["turbulence"]["cosines"]));
    return out;
}

}  // namespace lrp
