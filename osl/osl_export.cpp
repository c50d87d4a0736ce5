// SPDX-License-Identifier: BSD-3-Clause
#include "osl_export.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <vector>

#include <lrp/evaluate.h>

#include "core/constants.h"
#include "core/fft.h"
#include "core/text.h"
#include "eval/structure_table.h"
#include "eval/value_table.h"
#include "osl_sources.h"

namespace lrp {

namespace {

// OSL's keywords and the names its standard library and the shader's own symbols take.
const std::set<std::string>& reserved_names() {
    static const std::set<std::string> names = {
        "and", "break", "closure", "color", "continue", "do", "else", "emit", "float", "for", "if",
        "illuminance", "illuminate", "int", "matrix", "normal", "not", "or", "output", "point", "public",
        "return", "string", "struct", "vector", "void", "while", "shader", "surface", "displacement", "volume",
        "light", "imager", "true", "false", "bool", "case", "catch", "char", "class", "const", "delete",
        "default", "double", "enum", "extern", "friend", "goto", "inline", "long", "new", "operator", "private",
        "protected", "short", "signed", "sizeof", "static", "switch", "template", "this", "throw", "try",
        "typedef", "uniform", "union", "unsigned", "varying", "virtual", "volatile"};
    return names;
}

bool identifier_char(char c, bool first) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || (!first && c >= '0' && c <= '9');
}

// A float literal that reads back as the same float, and that OSL takes as a float.
std::string literal(float v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", double(v));
    std::string s = buf;
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
}

// The writer of the parameters and #defines.
struct Writer {
    std::string defines, tables;
    size_t bytes = 0;

    void define(const std::string& name, const std::string& value) { defines += "#define " + name + " " + value + "\n"; }
    void define(const std::string& name, int value) { define(name, std::to_string(value)); }
    void define_float(const std::string& name, float value) { define(name, literal(value)); }

    // A hidden array parameter with its values as the default, padded with 0 to two elements:
    // OSL has no empty arrays, and Cycles takes an array of one for a scalar (and fails on it).
    void floats(const std::string& name, std::vector<float> values) {
        values.resize(std::max<size_t>(values.size(), 2), 0.0f);
        bytes += values.size() * 4;
        tables += "    float " + name + "[" + std::to_string(values.size()) + "] = {";
        for (size_t i = 0; i < values.size(); ++i) {
            if (i % 8 == 0) tables += "\n        ";
            tables += literal(values[i]);
            if (i + 1 < values.size()) tables += ", ";
        }
        tables += "}\n        [[ string widget = \"null\", int lockgeom = 1 ]],\n";
    }
    void ints(const std::string& name, std::vector<int32_t> values) {
        values.resize(std::max<size_t>(values.size(), 2), 0);
        bytes += values.size() * 4;
        tables += "    int " + name + "[" + std::to_string(values.size()) + "] = {";
        for (size_t i = 0; i < values.size(); ++i) {
            if (i % 12 == 0) tables += "\n        ";
            tables += std::to_string(values[i]);
            if (i + 1 < values.size()) tables += ", ";
        }
        tables += "}\n        [[ string widget = \"null\", int lockgeom = 1 ]],\n";
    }
};

void write_channel(Writer& w, const Channel& ch, const std::string& suffix) {
    std::vector<float> strata;
    for (const Stratum& s : ch.strata) strata.insert(strata.end(), {s.delta, float(s.first), float(s.count)});
    w.floats("lrp_strata" + suffix, strata);
    w.floats("lrp_amp" + suffix, ch.amplitude);
    w.floats("lrp_freq" + suffix, ch.frequency);
}

void write_structure(Writer& w, const Channel& ch, const std::string& suffix) {
    const Structure& st = ch.structure;
    w.define("LRP_STRUCTURE" + suffix, st.present() ? 1 : 0);
    w.define("LRP_BLOCKS_X" + suffix, int(st.present() ? st.blocks_x : 1));
    w.define("LRP_BLOCKS_Y" + suffix, int(st.present() ? st.blocks_y : 1));
    w.define("LRP_COSINES" + suffix, int(st.cosines));
    w.define_float("LRP_MEAN" + suffix, ch.mean);
    w.floats("lrp_terms" + suffix, st.present() ? st.terms : std::vector<float>{});
}


// The structure as the Fourier series of its period (what make_structure_tables() filters, eq.
// M19): the Hermitian half of the spectrum of structure_period(), the strongest terms until all
// but kFourierResidual of the energy is kept (at most kMaxFourierTerms), as cosines (fx, fy, A,
// phase in cycles at texture position (0.5, 0.5)), by increasing frequency, so that the shader
// stops at the first one its footprint removes.
constexpr double kFourierResidual = 1e-5;
constexpr size_t kMaxFourierTerms = 1024;
std::vector<float> structure_series(const Model& model, const Structure& st) {
    std::vector<float> out;
    if (!st.present()) return out;
    const uint32_t w = model.input_width, h = model.input_height;
    const uint32_t mx = period_samples(w), my = period_samples(h);
    // Where the CPU never reads n_R from a table (structure_table_wanted(): periods beyond
    // kMaxPeriodSamples), the shader never reads the series either: none is made.
    if (uint64_t(mx) * my > kMaxPeriodSamples) return out;
    const std::vector<float> period = structure_period(st, w, h, mx, my);
    std::vector<Complex> in(period.begin(), period.end()), spectrum(in.size());
    Fft2d(int(mx), int(my), false).transform(in.data(), spectrum.data());
    struct Term {
        int sx, sy;
        double amplitude, phase, energy;
    };
    std::vector<Term> half;
    double total = 0;
    const double scale = 1.0 / (double(mx) * my);
    for (uint32_t ky = 0; ky < my; ++ky)
        for (uint32_t kx = 0; kx < mx; ++kx) {
            // One bin of each conjugate pair (the DC and Nyquist bins are their own), at the
            // signed frequency make_structure_tables() gives it.
            const uint32_t cx = (mx - kx) % mx, cy = (my - ky) % my;
            if (ky > cy || (ky == cy && kx > cx)) continue;
            const bool self = kx == cx && ky == cy;
            const int sx = int(kx) <= int(mx) / 2 ? int(kx) : int(kx) - int(mx);
            const int sy = int(ky) <= int(my) / 2 ? int(ky) : int(ky) - int(my);
            const std::complex<double> c = std::complex<double>(spectrum[size_t(ky) * mx + kx]) * scale;
            const double a = (self ? 1.0 : 2.0) * std::abs(c);
            const double e = self ? std::norm(c) : 2.0 * std::norm(c);
            total += e;
            half.push_back({sx, sy, a, std::arg(c) / kTwoPiD, e});
        }
    std::sort(half.begin(), half.end(), [](const Term& a, const Term& b) { return a.energy > b.energy; });
    double kept = 0;
    size_t n = 0;
    while (n < half.size() && n < kMaxFourierTerms && kept < (1.0 - kFourierResidual) * total) kept += half[n++].energy;
    half.resize(n);
    std::sort(half.begin(), half.end(), [w, h](const Term& a, const Term& b) {
        const double fa = std::hypot(a.sx / double(w), a.sy / double(h)), fb = std::hypot(b.sx / double(w), b.sy / double(h));
        return fa < fb;
    });
    for (const Term& t : half)
        out.insert(out.end(), {float(t.sx / double(w)), float(t.sy / double(h)), float(t.amplitude),
                                           float(t.phase - std::floor(t.phase))});
    return out;
}

// A value table and its expectations under growing variances (eq. M23), which the shader reads
// instead of integrating the table per point: level j > 0 is smoothed_value_table() at variance
// v_j = v_1 2^(j - 1), v_1 the squared knot spacing, until v_j exceeds `largest`, with knots a
// quarter of its standard deviation apart where that is coarser than the table's own. A
// point under variance v reads the largest v_j <= v and integrates the rest, v - v_j <= v_j, by
// Gauss-Hermite quadrature, which that much smoother table makes accurate (docs/osl.md).
struct TableLevels {
    std::vector<float> knots;  // every level's knots, one after the other
    std::vector<float> meta;   // per level: first knot, last index, z_lo, 1 / step, variance
};
void add_level(TableLevels& out, const ValueTable& t, float variance) {
    out.meta.insert(out.meta.end(), {float(out.knots.size()), float(t.y.size() - 1), t.z_lo, value_lookup(t).inv_step, variance});
    out.knots.insert(out.knots.end(), t.y.begin(), t.y.end());
}
void add_table_levels(TableLevels& out, const ValueTable& t, double largest) {
    add_level(out, t, 0.0f);
    const double step = (double(t.z_hi) - double(t.z_lo)) / double(t.y.size() - 1);
    for (double v = step * step; ; v *= 2.0) {
        // As many knots as a quarter standard deviation apart needs, no more than the table's.
        const double sd = std::sqrt(v), span = double(t.z_hi) - double(t.z_lo) + 12.0 * sd;
        const double knots = std::ceil(span / std::max(step, 0.25 * sd)) + 1.0;
        add_level(out, smoothed_value_table(t, v, uint32_t(std::min<double>(knots, kMaxValueTableKnots))), float(v));
        if (v > largest) break;
    }
}

void write_series(Writer& w, const Model& model, const Channel& ch, const std::string& suffix) {
    const std::vector<float> terms = structure_series(model, ch.structure);
    w.define("LRP_SERIES" + suffix, int(terms.size() / 4));
    w.floats("lrp_series" + suffix, terms);
}

// What prepare_evals() derives from a footprint, at each tabulated isotropic footprint: per
// channel the residual variance of the noise, of the structure and of the shifted structure
// (eq. M18), and the flags (strata skipped, structure left out; eqs. M17, M19).
void write_levels(Writer& w, const Model& model) {
    const uint32_t channels = uint32_t(model.channels.size());
    std::vector<Footprint> fps;
    for (int l = 0; l < kOslLevels; ++l) {
        const float s = float(std::exp2(kOslLevelLog2Min + double(l) / kOslLevelSteps));
        fps.push_back({s, s});
    }
    std::vector<float> noise(channels * kOslLevels), structure(channels * kOslLevels), shifted(channels * kOslLevels);
    std::vector<int32_t> flags(channels * kOslLevels, 0);
    EvalParams base;
    const Layer layers[3] = {Layer::Noise, Layer::Structure, Layer::StructureShift};
    // A few footprints at a time: each prepared plan may hold a structure table of megabytes.
    constexpr size_t kChunk = 8;
    for (size_t from = 0; from < fps.size(); from += kChunk) {
        const std::vector<Footprint> chunk(fps.begin() + from, fps.begin() + std::min(fps.size(), from + kChunk));
        for (const Layer layer : layers) {
            base.layer = layer;
            const std::vector<EvalPlan> plans = prepare_evals(model, base, chunk, false);
            for (size_t i = 0; i < plans.size(); ++i)
                for (uint32_t c = 0; c < channels; ++c) {
                    const size_t at = c * kOslLevels + from + i;
                    const EvalPlan& p = plans[i];
                    if (layer == Layer::Noise) {
                        noise[at] = p.residual_variance[c];
                        flags[at] |= int32_t(p.skipped_strata[c] & 0xffffU);
                    } else if (layer == Layer::Structure) {
                        structure[at] = p.residual_variance[c];
                        if (p.structure_left_out[c]) flags[at] |= 1 << 17;
                        if (p.structure_table[c]) flags[at] |= 1 << 19;
                    } else {
                        shifted[at] = p.residual_variance[c];
                        if (p.structure_left_out[c]) flags[at] |= 1 << 16;
                        if (p.structure_table[c]) flags[at] |= 1 << 18;
                    }
                }
        }
    }
    w.define("LRP_LEVELS", kOslLevels);
    w.define("LRP_LEVEL_STEPS", literal(float(kOslLevelSteps)));
    w.define("LRP_LEVEL_LOG2_MIN", literal(float(kOslLevelLog2Min)));
    w.floats("lrp_level_noise", noise);
    w.floats("lrp_level_structure", structure);
    w.floats("lrp_level_shifted", shifted);
    w.ints("lrp_level_flags", flags);
}

void replace(std::string& s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
}

}  // namespace

bool valid_shader_name(const std::string& name) {
    if (name.empty() || name.size() > 64) return false;
    for (size_t i = 0; i < name.size(); ++i)
        if (!identifier_char(name[i], i == 0)) return false;
    return !reserved_names().count(name) && name.rfind("lrp_", 0) != 0 && name.rfind("LRP_", 0) != 0;
}

std::string shader_name_from(const std::string& stem) {
    std::string s;
    for (size_t i = 0; i < stem.size() && s.size() < 48; ++i) s += identifier_char(stem[i], false) ? stem[i] : '_';
    if (s.empty()) s = "texture";
    if (!valid_shader_name(s)) s = "lrpnoise_" + s;
    return s;
}

bool export_osl(const Model& model, const std::string& name, OslShader& shader, std::string& error) {
    const bool colour = model.palette.present();
    if (!valid_shader_name(name))
        return error = "\"" + name + "\" cannot name a shader (a letter or _, then letters, digits or _; not an OSL keyword, not starting lrp_)", false;
    if (colour ? model.channels.size() != 2 : model.channels.size() != 1)
        return error = "a shader carries a grey model of one channel or a palette of two; this model has " +
                       std::to_string(model.channels.size()) + " channels",
               false;
    for (const Channel& ch : model.channels)
        if (ch.strata.size() > 16)
            return error = "channel " + ch.name + " has " + std::to_string(ch.strata.size()) +
                           " strata; a shader carries at most 16",
                   false;
    if (model.turbulence.strata.size() > 16) return error = "the turbulence has more than 16 strata", false;

    Writer w;
    w.define("LRP_CHANNELS", int(model.channels.size()));
    w.define("LRP_COLOUR", colour ? 1 : 0);
    w.define_float("LRP_WIDTH", float(model.input_width));
    w.define_float("LRP_HEIGHT", float(model.input_height));
    w.define("LRP_TABLE_SIZE", int(model.table_size));
    w.define("LRP_TABLE_BITS", int(model.table_bits()));
    w.define_float("LRP_BIN_WIDTH", model.bin_width());
    for (size_t c = 0; c < model.channels.size(); ++c) {
        const std::string suffix = std::to_string(c);
        write_channel(w, model.channels[c], suffix);
        write_structure(w, model.channels[c], suffix);
        write_series(w, model, model.channels[c], suffix);
    }
    const bool turbulence = !model.turbulence.strata.empty();
    w.define("LRP_TURBULENCE", turbulence ? 1 : 0);
    if (turbulence) {
        std::vector<float> strata;
        for (const Stratum& s : model.turbulence.strata) strata.insert(strata.end(), {s.delta, float(s.first), float(s.count)});
        w.floats("lrp_turbulence_strata", strata);
        w.floats("lrp_turbulence_amp", model.turbulence.amplitude);
        w.floats("lrp_turbulence_freq", model.turbulence.frequency);
    }
    if (colour) {
        const Palette& p = model.palette;
        w.floats("lrp_palette_colour", p.colour);
        w.floats("lrp_palette_variation", p.variation);
        w.floats("lrp_palette_vmin", p.v_min);
        w.floats("lrp_palette_vmax", p.v_max);
        w.floats("lrp_palette_threshold", p.threshold);
        // Per colour: its table's levels, and where they start in lrp_coordinate_levels (in
        // levels); the coordinate's variance bounds what a footprint removes.
        TableLevels levels;
        std::vector<float> first;
        for (const ValueTable& t : p.coordinate) {
            first.push_back(float(levels.meta.size() / 5));
            add_table_levels(levels, t, double(model.channels[1].variance));
        }
        first.push_back(float(levels.meta.size() / 5));
        w.define("LRP_PALETTE_COLOURS", int(p.size()));
        w.define("LRP_COORDINATE_TABLES", p.coordinate.empty() ? 0 : 1);
        w.floats("lrp_coordinate_y", levels.knots);
        w.floats("lrp_coordinate_levels", levels.meta);
        w.floats("lrp_coordinate_first", first);
    } else {
        const ValueTable& t = model.channels[0].histogram;
        w.define("LRP_HISTOGRAM", t.present() ? 1 : 0);
        if (t.present()) {
            TableLevels levels;
            add_table_levels(levels, t, double(model.channels[0].variance));
            w.define("LRP_HISTOGRAM_LEVELS", int(levels.meta.size() / 5));
            w.floats("lrp_histogram", levels.knots);
            w.floats("lrp_histogram_levels", levels.meta);
        }
    }
    if (w.bytes > kMaxOslTableBytes)
        return error = "the model's tables take " + std::to_string(w.bytes / 1024) +
                       " KB, more than the 1024 KB a practical shader carries; analyse it with a smaller --max-kb",
               false;
    write_levels(w, model);

    std::string body = osl_shader_template();
    replace(body, "@NAME@", name);
    replace(body, "@SEED@", std::to_string(int32_t(model.seed)));
    replace(body, "@TABLES@\n", w.tables);
    shader.source = "// SPDX-License-Identifier: BSD-3-Clause\n"
                    "// Written by lrpnoise export-osl (docs/osl.md) from " +
                    (model.source.empty() ? std::string("a model") : "a model of " + printable(model.source)) + " (identity " +
                    model_identity(model) + "). Self-contained: compile it with oslc or a host's Script node.\n\n" +
                    w.defines + "\n" + osl_eval_source() + "\n" + body;
    shader.table_bytes = w.bytes;
    return true;
}

}  // namespace lrp
