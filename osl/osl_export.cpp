// SPDX-License-Identifier: BSD-3-Clause
#include "osl/osl_export.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <set>
#include <vector>

#include <lrp/evaluate.h>

#include "src/core/constants.h"
#include "src/core/text.h"
#include "src/eval/structure_table.h"
#include "src/eval/structure_value.h"
#include "src/eval/value_table.h"
#include "osl/osl_sources.h"

namespace lrp {

namespace {

// OSL's keywords and the names its standard library and the shader's own symbols take.
const std::set<std::string>& reserved_names() {
    static const std::set<std::string> names = {
        "and", "break", "closure", "color", "continue", "do", "else", "emit", "float", "for", "if", "illuminance",
        "illuminate", "int", "matrix", "normal", "not", "or", "output", "point", "public", "return", "string", "struct",
        "vector", "void", "while", "shader", "surface", "displacement", "volume", "light", "imager", "true", "false",
        "bool", "case", "catch", "char", "class", "const", "delete", "default", "double", "enum", "extern", "friend",
        "goto", "inline", "long", "new", "operator", "private", "protected", "short", "signed", "sizeof", "static",
        "switch", "template", "this", "throw", "try", "typedef", "uniform", "union", "unsigned", "varying", "virtual",
        "volatile",
        // Macros: stdosl.h's (Cycles' and OSL's own; a shader named M_PI became 3.14159...) and
        // the compiler's predefined ones.
        "BUILTIN", "BUILTIN_DERIV", "M_2PI", "M_2_PI", "M_2_SQRTPI", "M_4PI", "M_E", "M_LN10", "M_LN2", "M_LOG10E",
        "M_LOG2E", "M_PI", "M_PI_2", "M_PI_4", "M_SQRT1_2", "M_SQRT2", "PERCOMP1", "PERCOMP2", "PERCOMP2F", "STDOSL_H",
        "OSL_VERSION", "OSL_VERSION_MAJOR", "OSL_VERSION_MINOR", "OSL_VERSION_PATCH", "__OSL__", "__LINE__",
        "__FILE__"};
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

// The writer of the tables and #defines. A table is written twice: as a hidden parameter with its
// values as the default (the shader) and as a local array (the MaterialX function, which has no
// parameters of its own to carry them).
struct Writer {
    std::string defines, tables, locals;
    size_t bytes = 0;

    void define(const std::string& name, const std::string& value) {
        defines += "#define " + name + " " + value + "\n";
    }
    void define(const std::string& name, int value) { define(name, std::to_string(value)); }
    void define_float(const std::string& name, float value) { define(name, literal(value)); }

    // Padded with 0 to two elements: OSL has no empty arrays, and Cycles takes an array of one for
    // a scalar (and fails on it).
    void floats(const std::string& name, std::vector<float> values) {
        values.resize(std::max<size_t>(values.size(), 2), 0.0f);
        std::string list;
        for (size_t i = 0; i < values.size(); ++i) {
            if (i % 8 == 0) list += "\n        ";
            list += literal(values[i]);
            if (i + 1 < values.size()) list += ", ";
        }
        table("float", name, values.size(), list);
    }
    void ints(const std::string& name, std::vector<int32_t> values) {
        values.resize(std::max<size_t>(values.size(), 2), 0);
        std::string list;
        for (size_t i = 0; i < values.size(); ++i) {
            if (i % 12 == 0) list += "\n        ";
            list += std::to_string(values[i]);
            if (i + 1 < values.size()) list += ", ";
        }
        table("int", name, values.size(), list);
    }
    void table(const char* type, const std::string& name, size_t n, const std::string& list) {
        bytes += n * 4;
        const std::string head = std::string("    ") + type + " " + name + "[" + std::to_string(n) + "] = {";
        tables += head + list + "}\n        [[ string widget = \"null\", int lockgeom = 1 ]],\n";
        locals += head + list + "};\n";
    }
};

void write_channel(Writer& w, const Channel& ch, const std::string& suffix) {
    std::vector<float> strata;
    for (const Stratum& s : ch.strata) strata.insert(strata.end(), {s.delta, float(s.first), float(s.count)});
    w.floats("lrp_strata" + suffix, strata);
    w.floats("lrp_amp" + suffix, ch.amplitude);
    w.floats("lrp_freq" + suffix, ch.frequency);
}

// The structure as the shader reads it (docs/osl.md): level 0 the model's raster, level k >= 1
// the filtered table the CPU makes for the footprint of a pixel of scale 2^k (eq. M20,
// make_structure_tables()), up to a footprint of 8 example sides, one array of samples and 3
// floats per level (first sample, nx, ny).
void write_structure(Writer& w, const Model& model, const Channel& ch, const std::string& suffix) {
    const Structure& st = ch.structure;
    w.define("LRP_STRUCTURE" + suffix, st.present() ? 1 : 0);
    w.define_float("LRP_MEAN" + suffix, ch.mean);
    std::vector<float> samples, meta;
    if (st.present()) {
        samples = st.samples;
        meta = {0.0f, float(st.samples_x), float(st.samples_y)};
        std::vector<Footprint> fps;
        for (int k = 1; k < 24; ++k) {
            const Footprint fp = pixel_footprint(std::exp2(k), std::exp2(k));
            fps.push_back(fp);
            if (std::max(fp.x, fp.y) >= 8.0f * float(std::max(model.input_width, model.input_height))) break;
        }
        const std::vector<StructureTable> tables =
            make_structure_tables(st, model.input_width, model.input_height, fps, std::vector<bool>(fps.size(), true));
        for (const StructureTable& t : tables) {
            meta.insert(meta.end(), {float(samples.size()), float(t.nx), float(t.ny)});
            samples.insert(samples.end(), t.values.begin(), t.values.end());
        }
    }
    w.define("LRP_RASTER_LEVELS" + suffix, int(meta.size() / 3));
    w.floats("lrp_raster" + suffix, samples);
    w.floats("lrp_raster_levels" + suffix, meta);
}

// The shift grid (shift_frame(), eq. M12) as #defines.
void write_shift(Writer& w, const Model& model) {
    const ShiftFrame f = shift_frame(model);
    w.define_float("LRP_SHIFT_CELL_X", float(f.present() ? f.cell_x : 1.0));
    w.define_float("LRP_SHIFT_CELL_Y", float(f.present() ? f.cell_y : 1.0));
    w.define_float("LRP_SHIFT_ORIGIN_X", float(f.origin_x));
    w.define_float("LRP_SHIFT_ORIGIN_Y", float(f.origin_y));
    w.define_float("LRP_SHIFT_SHEAR", float(f.shear));
    w.define_float("LRP_SHIFT_SHARE_STEP", float(f.share_step));
    w.define("LRP_SHIFT_SHARE_COUNT", int(f.share_count));
    w.define_float("LRP_SHIFT_FADE_X", f.fade_x);
    w.define_float("LRP_SHIFT_FADE_Y", f.fade_y);
    w.define_float("LRP_SHIFT_CORRELATION_X", f.correlation_x);
    w.define_float("LRP_SHIFT_CORRELATION_Y", f.correlation_y);
    w.define_float("LRP_SHIFT_LO_X", float(f.lo_x));
    w.define_float("LRP_SHIFT_SPAN_X", float(f.span_x));
    w.define_float("LRP_SHIFT_LO_Y", float(f.lo_y));
    w.define_float("LRP_SHIFT_SPAN_Y", float(f.span_y));
    w.define("LRP_SHIFT_RANK", int(f.rank));
    w.define_float("LRP_SHIFT_AX", float(f.a[0]));
    w.define_float("LRP_SHIFT_AY", float(f.a[1]));
    w.define_float("LRP_SHIFT_BX", float(f.b[0]));
    w.define_float("LRP_SHIFT_BY", float(f.b[1]));
    for (int i = 0; i < 4; ++i) w.define_float("LRP_SHIFT_I" + std::to_string(i), float(f.inverse[i]));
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
    out.meta.insert(out.meta.end(),
                    {float(out.knots.size()), float(t.y.size() - 1), t.z_lo, value_lookup(t).inv_step, variance});
    out.knots.insert(out.knots.end(), t.y.begin(), t.y.end());
}
void add_table_levels(TableLevels& out, const ValueTable& t, double largest) {
    add_level(out, t, 0.0f);
    const double step = (double(t.z_hi) - double(t.z_lo)) / double(t.y.size() - 1);
    for (double v = step * step;; v *= 2.0) {
        // As many knots as a quarter standard deviation apart needs, no more than the table's.
        const double sd = std::sqrt(v), span = double(t.z_hi) - double(t.z_lo) + 12.0 * sd;
        const double knots = std::ceil(span / std::max(step, 0.25 * sd)) + 1.0;
        add_level(out, smoothed_value_table(t, v, uint32_t(std::min<double>(knots, kMaxValueTableKnots))), float(v));
        if (v > largest) break;
    }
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
    // The value table's offset under the footprint (EvalPlan::value_offset), of the layers with
    // structure.
    std::vector<float> offset_structure(channels * kOslLevels), offset_shifted(channels * kOslLevels),
        offset_all(channels * kOslLevels);
    const bool grey_table = !model.palette.present() && model.channels[0].histogram.present();
    std::vector<int32_t> flags(channels * kOslLevels, 0);
    EvalParams base;
    const Layer layers[4] = {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All};
    // A few footprints at a time: each prepared plan may hold a structure table of megabytes.
    constexpr size_t kChunk = 8;
    for (size_t from = 0; from < fps.size(); from += kChunk) {
        const std::vector<Footprint> chunk(fps.begin() + from, fps.begin() + std::min(fps.size(), from + kChunk));
        for (const Layer layer : layers) {
            base.layer = layer;
            if (layer == Layer::All && !grey_table) continue;  // only its offset is of use
            const std::vector<EvalPlan> plans = prepare_evals(model, base, chunk, grey_table && layer != Layer::Noise);
            for (size_t i = 0; i < plans.size(); ++i)
                for (uint32_t c = 0; c < channels; ++c) {
                    const size_t at = c * kOslLevels + from + i;
                    const EvalPlan& p = plans[i];
                    if (layer == Layer::Noise) {
                        noise[at] = p.residual_variance[c];
                        flags[at] |= int32_t(p.skipped_strata[c] & 0xffffU);
                    } else if (layer == Layer::Structure) {
                        structure[at] = p.residual_variance[c];
                        offset_structure[at] = p.value_offset[c];
                        if (p.structure_left_out[c]) flags[at] |= 1 << 17;
                    } else if (layer == Layer::All) {
                        offset_all[at] = p.value_offset[c];
                    } else {
                        shifted[at] = p.residual_variance[c];
                        offset_shifted[at] = p.value_offset[c];
                        if (p.structure_left_out[c]) flags[at] |= 1 << 16;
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
    w.floats("lrp_level_offset_structure", offset_structure);
    w.floats("lrp_level_offset_shifted", offset_shifted);
    w.floats("lrp_level_offset_all", offset_all);
    w.ints("lrp_level_flags", flags);
}

void replace(std::string& s, const std::string& from, const std::string& to) {
    for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
        s.replace(at, from.size(), to);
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

bool export_osl(const Model& model, const std::string& name, OslShader& shader, std::string& error, OslForm form) {
    const bool function = form == OslForm::kMaterialXFunction;
    const bool colour = model.palette.present();
    if (!valid_shader_name(name))
        return error =
                   "\"" + name +
                   "\" cannot name a shader (a letter or _, then letters, digits or _; not an OSL keyword, not starting lrp_)",
               false;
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
    w.define("LRP_MATERIALX", function ? 1 : 0);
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
        write_structure(w, model, model.channels[c], suffix);
    }
    write_shift(w, model);
    const bool turbulence = !model.turbulence.strata.empty();
    w.define("LRP_TURBULENCE", turbulence ? 1 : 0);
    if (turbulence) {
        std::vector<float> strata;
        for (const Stratum& s : model.turbulence.strata)
            strata.insert(strata.end(), {s.delta, float(s.first), float(s.count)});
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
    replace(body, "@TABLES@\n", function ? std::string() : w.tables);
    replace(body, "@LOCAL_TABLES@\n", function ? w.locals : std::string());
    const std::string of = (model.source.empty() ? std::string("a model") : "a model of " + printable(model.source)) +
                           " (identity " + model_identity(model) + ")";
    shader.source =
        "// SPDX-License-Identifier: BSD-3-Clause\n" +
        (function ? "// Written by lrpnoise export-mtlx (docs/materialx.md) from " + of +
                        ": the genosl implementation of its MaterialX node, a function that MaterialX's OSL "
                        "generator pastes into the shaders it writes.\n\n"
                  : "// Written by lrpnoise export-osl (docs/osl.md) from " + of +
                        ". Self-contained: compile it with oslc or a host's Script node.\n\n") +
        w.defines + "\n" + osl_eval_source() + "\n" + body;
    shader.table_bytes = w.bytes;
    return true;
}

}  // namespace lrp
