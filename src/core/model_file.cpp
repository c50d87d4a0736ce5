// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/model.h>

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <new>
#include <stdexcept>

#include "src/core/atomic_file.h"

namespace lrp {

namespace {

using nlohmann::json;

constexpr char kMagic[8] = {'L', 'R', 'P', 'N', 'O', 'I', 'S', 'E'};
constexpr size_t kPrologue = 24;              // magic, version, header, payload, crc
constexpr size_t kMaxFileBytes = 256u << 20;  // far above any real model

// Internal only: decode errors unwind to decode_model, which turns them into a return value.
struct FormatError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

void put_u32(std::string& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}

uint32_t get_u32(const std::string& in, size_t at) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= uint32_t(uint8_t(in[at + i])) << (8 * i);
    return v;
}

uint32_t crc_of(const char* data, size_t size) {
    return uint32_t(crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), uInt(size)));
}

void append_floats(std::string& payload, const std::vector<float>& v) {
    for (float f : v) {
        uint32_t u;
        std::memcpy(&u, &f, 4);
        put_u32(payload, u);
    }
}

json table_ref(size_t& offset, size_t count) {
    json j = {{"offset", offset}, {"count", count}};
    offset += count;
    return j;
}

// ---- strict JSON accessors: a missing key, a wrong type or an unknown key is an error ----

const json& member(const json& obj, const char* key, const std::string& where) {
    auto it = obj.find(key);
    if (it == obj.end()) throw FormatError(where + "missing key \"" + key + "\"");
    return *it;
}

uint32_t get_uint(const json& obj, const char* key, const std::string& where) {
    const json& v = member(obj, key, where);
    if (!v.is_number_unsigned() || v.get<uint64_t>() > 0xffffffffULL)
        throw FormatError(where + "\"" + key + "\" is not an unsigned 32-bit integer");
    return v.get<uint32_t>();
}

float get_float(const json& obj, const char* key, const std::string& where) {
    const json& v = member(obj, key, where);
    if (!v.is_number()) throw FormatError(where + "\"" + key + "\" is not a number");
    double d = v.get<double>();
    if (!std::isfinite(d) || std::fabs(d) > 3.0e38) throw FormatError(where + "\"" + key + "\" is out of float range");
    return float(d);
}

std::string get_string(const json& obj, const char* key, const std::string& where) {
    const json& v = member(obj, key, where);
    if (!v.is_string()) throw FormatError(where + "\"" + key + "\" is not a string");
    return v.get<std::string>();
}

std::vector<float> get_float_array(const json& obj, const char* key, const std::string& where) {
    const json& v = member(obj, key, where);
    if (!v.is_array() || v.size() > 4096)
        throw FormatError(where + "\"" + key + "\" is not an array of at most 4096 numbers");
    std::vector<float> out;
    for (const json& x : v) {
        if (!x.is_number()) throw FormatError(where + "\"" + key + "\" holds a non-number");
        const double d = x.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 3.0e38)
            throw FormatError(where + "\"" + key + "\" holds a value out of float range");
        out.push_back(float(d));
    }
    return out;
}

void only_keys(const json& obj, std::initializer_list<const char*> keys, const std::string& where) {
    if (!obj.is_object()) throw FormatError(where + "expected a JSON object");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        bool known = false;
        for (const char* k : keys) known = known || it.key() == k;
        if (!known) throw FormatError(where + "unknown key \"" + it.key() + "\"");
    }
}

std::vector<float> get_table(const json& obj, const char* key, const std::string& where, const std::string& payload) {
    const json& ref = member(obj, key, where);
    std::string w = where + key + ": ";
    only_keys(ref, {"offset", "count"}, w);
    uint64_t offset = get_uint(ref, "offset", w);
    uint64_t count = get_uint(ref, "count", w);
    if ((offset + count) * 4 > payload.size()) throw FormatError(w + "table runs past the end of the payload");
    std::vector<float> out(count);
    for (size_t i = 0; i < count; ++i) {
        uint32_t u = get_u32(payload, size_t(offset + i) * 4);
        std::memcpy(&out[i], &u, 4);
    }
    return out;
}

json encode_random_phase(const Channel& ch, size_t& offset, std::string& payload) {
    json strata = json::array();
    for (const Stratum& s : ch.strata)
        strata.push_back({{"delta", s.delta},
                          {"first", s.first},
                          {"count", s.count},
                          {"bins", s.bins},
                          {"effective_bins", s.effective_bins},
                          {"energy", s.energy}});
    json c = {{"strata", strata}};
    c["amplitude"] = table_ref(offset, ch.amplitude.size());
    append_floats(payload, ch.amplitude);
    c["frequency"] = table_ref(offset, ch.frequency.size());
    append_floats(payload, ch.frequency);
    return c;
}

// A value table (eq. M22): {"z_lo", "z_hi", "y": table}, or null when absent.
json encode_value_table(const ValueTable& t, size_t& offset, std::string& payload) {
    if (!t.present()) return nullptr;
    json j = {{"z_lo", t.z_lo}, {"z_hi", t.z_hi}};
    j["y"] = table_ref(offset, t.y.size());
    append_floats(payload, t.y);
    return j;
}

// The raster's codes (docs/model-format.md, "Structure raster"): each sample's 8-bit level index,
// each row as differences from the previous index (the first from 0) modulo 256, deflated.
// Differences of neighbouring samples are small, which is what deflate packs well (PNG's "Sub"
// filter).
std::string encode_raster(const Structure& st) {
    std::string raw;
    raw.reserve(st.samples.size());
    for (uint32_t y = 0; y < st.samples_y; ++y) {
        uint32_t previous = 0;
        for (uint32_t x = 0; x < st.samples_x; ++x) {
            const float v = st.samples[size_t(y) * st.samples_x + x];
            const uint32_t code = uint32_t(std::lower_bound(st.levels.begin(), st.levels.end(), v) - st.levels.begin());
            raw.push_back(char((code - previous) & 0xffu));
            previous = code;
        }
    }
    uLongf size = compressBound(uLong(raw.size()));
    std::string packed(size, '\0');
    if (compress2(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(raw.data()),
                  uLong(raw.size()), 9) != Z_OK)
        throw std::bad_alloc();  // with a compressBound() buffer, zlib fails only for want of memory
    packed.resize(size);
    return packed;
}

json encode_structure(const Structure& st, size_t& offset, std::string& payload) {
    json j = {{"proportion", st.proportion},
              {"energy", st.energy},
              {"region_fraction", st.region_fraction},
              {"relative_error", st.relative_error},
              {"raster", nullptr}};
    if (!st.present()) return j;
    json r = {{"width", st.samples_x}, {"height", st.samples_y}};
    r["levels"] = table_ref(offset, st.levels.size());
    append_floats(payload, st.levels);
    // The deflated codes, padded with zero bytes to whole floats.
    const std::string packed = encode_raster(st);
    r["codes"] = {{"offset", offset}, {"bytes", packed.size()}};
    payload += packed;
    payload.append((4 - packed.size() % 4) % 4, '\0');
    offset += (packed.size() + 3) / 4;
    j["raster"] = r;
    return j;
}

void decode_random_phase(const json& cj, const std::string& w, const std::string& payload, Channel& ch) {
    const json& sj = member(cj, "strata", w);
    if (!sj.is_array() || sj.size() > kMaxChannelStrata)
        throw FormatError(w + "\"strata\" is not an array of at most " + std::to_string(kMaxChannelStrata) + " strata");
    for (size_t s = 0; s < sj.size(); ++s) {
        std::string ws = w + "stratum " + std::to_string(s) + ": ";
        only_keys(sj[s], {"delta", "first", "count", "bins", "effective_bins", "energy"}, ws);
        Stratum st;
        st.delta = get_float(sj[s], "delta", ws);
        st.first = get_uint(sj[s], "first", ws);
        st.count = get_uint(sj[s], "count", ws);
        st.bins = get_uint(sj[s], "bins", ws);
        st.effective_bins = get_float(sj[s], "effective_bins", ws);
        st.energy = get_float(sj[s], "energy", ws);
        ch.strata.push_back(st);
    }
    ch.amplitude = get_table(cj, "amplitude", w, payload);
    ch.frequency = get_table(cj, "frequency", w, payload);
}

ValueTable decode_value_table(const json& j, const std::string& w, const std::string& payload) {
    ValueTable t;
    if (j.is_null()) return t;
    only_keys(j, {"z_lo", "z_hi", "y"}, w);
    t.z_lo = get_float(j, "z_lo", w);
    t.z_hi = get_float(j, "z_hi", w);
    t.y = get_table(j, "y", w, payload);
    if (t.y.empty()) throw FormatError(w + "value table has no knots (use null)");
    return t;
}

// The inverse of encode_raster(): the samples of a raster of `st`'s size and levels from the
// deflated codes at byte `at` (count `bytes`) of the payload.
void decode_raster(const std::string& payload, size_t at, size_t bytes, const std::string& w, Structure& st) {
    const size_t n = size_t(st.samples_x) * st.samples_y;
    std::string raw(n, '\0');
    uLongf got = uLongf(n);
    if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &got, reinterpret_cast<const Bytef*>(payload.data() + at),
                   uLong(bytes)) != Z_OK ||
        got != n)
        throw FormatError(w + "the raster's codes do not inflate to its " + std::to_string(n) + " samples");
    st.samples.resize(n);
    for (uint32_t y = 0; y < st.samples_y; ++y) {
        uint32_t code = 0;
        for (uint32_t x = 0; x < st.samples_x; ++x) {
            const size_t i = size_t(y) * st.samples_x + x;
            code = (code + uint32_t(uint8_t(raw[i]))) & 0xffu;
            if (code >= st.levels.size())
                throw FormatError(w + "a raster code is beyond its " + std::to_string(st.levels.size()) + " levels");
            st.samples[i] = st.levels[code];
        }
    }
}

Structure decode_structure(const json& j, const std::string& where, const std::string& payload) {
    const std::string w = where + "structure: ";
    only_keys(j, {"proportion", "energy", "region_fraction", "relative_error", "raster"}, w);
    Structure st;
    st.proportion = get_float(j, "proportion", w);
    st.energy = get_float(j, "energy", w);
    st.region_fraction = get_float(j, "region_fraction", w);
    st.relative_error = get_float(j, "relative_error", w);
    const json& r = member(j, "raster", w);
    if (r.is_null()) return st;
    const std::string wr = w + "raster: ";
    only_keys(r, {"width", "height", "levels", "codes"}, wr);
    st.samples_x = get_uint(r, "width", wr);
    st.samples_y = get_uint(r, "height", wr);
    if (st.samples_x < kMinStructureSide || st.samples_y < kMinStructureSide || st.samples_x > kMaxStructureSide ||
        st.samples_y > kMaxStructureSide || uint64_t(st.samples_x) * st.samples_y > kMaxStructureSamples)
        throw FormatError(wr + "size " + std::to_string(st.samples_x) + "x" + std::to_string(st.samples_y) +
                          " is outside " + std::to_string(kMinStructureSide) + ".." +
                          std::to_string(kMaxStructureSide) + " per side or above " +
                          std::to_string(kMaxStructureSamples) + " samples");
    st.levels = get_table(r, "levels", wr, payload);
    if (st.levels.empty() || st.levels.size() > 256) throw FormatError(wr + "has not 1..256 levels");
    const json& codes = member(r, "codes", wr);
    only_keys(codes, {"offset", "bytes"}, wr + "codes: ");
    const uint64_t at = uint64_t(get_uint(codes, "offset", wr + "codes: ")) * 4;
    const uint64_t bytes = get_uint(codes, "bytes", wr + "codes: ");
    if (at + bytes > payload.size()) throw FormatError(wr + "codes: run past the end of the payload");
    decode_raster(payload, size_t(at), size_t(bytes), wr, st);
    return st;
}

// The shift grid: null (no structure) or {"cell": [x, y], "origin": [x, y], "shear", "quantum",
// "fade": [x, y], "lattice": [[ax, ay], ...], "correlation": [x, y]} ("correlation" may be absent:
// 0, as in the first models of this format, whose fades assumed decorrelated copies).
json encode_shift(const ShiftGrid& g) {
    if (!g.present()) return nullptr;
    json lattice = json::array();
    for (uint32_t v = 0; v < g.lattice_rank; ++v) lattice.push_back({g.lattice[2 * v], g.lattice[2 * v + 1]});
    return {{"cell", {g.cell_x, g.cell_y}},
            {"origin", {g.origin_x, g.origin_y}},
            {"shear", g.shear},
            {"quantum", g.quantum},
            {"fade", {g.fade_x, g.fade_y}},
            {"lattice", lattice},
            {"correlation", {g.correlation_x, g.correlation_y}}};
}

// A JSON pair of numbers.
void get_pair(const json& obj, const char* key, const std::string& where, float& a, float& b) {
    const json& v = member(obj, key, where);
    if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
        throw FormatError(where + "\"" + key + "\" is not a pair of numbers");
    for (int i = 0; i < 2; ++i) {
        const double d = v[i].get<double>();
        if (!std::isfinite(d) || std::fabs(d) > 3.0e38)
            throw FormatError(where + "\"" + key + "\" is out of float range");
        (i ? b : a) = float(d);
    }
}

ShiftGrid decode_shift(const json& j) {
    ShiftGrid g;
    if (j.is_null()) return g;
    const std::string w = "shift: ";
    only_keys(j, {"cell", "origin", "shear", "quantum", "fade", "lattice", "correlation"}, w);
    get_pair(j, "cell", w, g.cell_x, g.cell_y);
    if (!(g.cell_x > 0)) throw FormatError(w + "\"cell\" is not positive (use null for none)");
    get_pair(j, "origin", w, g.origin_x, g.origin_y);
    g.shear = get_float(j, "shear", w);
    g.quantum = get_float(j, "quantum", w);
    get_pair(j, "fade", w, g.fade_x, g.fade_y);
    if (j.contains("correlation")) get_pair(j, "correlation", w, g.correlation_x, g.correlation_y);
    const json& l = member(j, "lattice", w);
    if (!l.is_array() || l.size() > 2) throw FormatError(w + "\"lattice\" is not an array of at most 2 vectors");
    g.lattice_rank = uint32_t(l.size());
    for (size_t v = 0; v < l.size(); ++v) {
        if (!l[v].is_array() || l[v].size() != 2 || !l[v][0].is_number() || !l[v][1].is_number())
            throw FormatError(w + "a lattice vector is not a pair of numbers");
        for (int i = 0; i < 2; ++i) {
            const double d = l[v][i].get<double>();
            if (!std::isfinite(d) || std::fabs(d) > 3.0e38) throw FormatError(w + "a lattice vector is out of range");
            g.lattice[2 * v + i] = float(d);
        }
    }
    return g;
}

}  // namespace

std::string encode_model(const Model& m) {
    std::string payload;
    size_t offset = 0;  // in floats
    json channels = json::array();
    for (const Channel& ch : m.channels) {
        json c = encode_random_phase(ch, offset, payload);
        c["name"] = ch.name;
        c["mean"] = ch.mean;
        c["variance"] = ch.variance;
        c["structure"] = encode_structure(ch.structure, offset, payload);
        // Written only when present: a model analysed with `--histogram off` keeps the bytes (and
        // the identity) it had before value tables existed.
        if (ch.histogram.present()) c["histogram"] = encode_value_table(ch.histogram, offset, payload);
        channels.push_back(c);
    }
    json palette = nullptr;
    if (m.palette.present()) {
        palette = {
            {"colour", m.palette.colour}, {"variation", m.palette.variation},     {"v_min", m.palette.v_min},
            {"v_max", m.palette.v_max},   {"index_value", m.palette.index_value}, {"threshold", m.palette.threshold},
            {"share", m.palette.share}};
        if (!m.palette.coordinate.empty()) {
            json tables = json::array();
            for (const ValueTable& t : m.palette.coordinate) tables.push_back(encode_value_table(t, offset, payload));
            palette["coordinate"] = tables;
        }
    }
    json turbulence = m.turbulence.strata.empty() ? json(nullptr) : encode_random_phase(m.turbulence, offset, payload);
    json header = {{"format", "lrpnoise-model"},
                   {"input", {{"width", m.input_width}, {"height", m.input_height}, {"source", m.source}}},
                   {"analysis",
                    {{"cosines", m.cosines},
                     {"strata", m.strata_asked},
                     {"welch_block", m.welch_block},
                     {"table_size", m.table_size},
                     {"delta_scale", m.delta_scale},
                     {"seed", m.seed},
                     {"choice", m.choice}}},
                   {"channels", channels},
                   {"palette", palette},
                   {"turbulence", turbulence},
                   {"shift", encode_shift(m.shift)}};
    // A source name that is not UTF-8 (a file name's bytes) has its bad bytes replaced by U+FFFD:
    // the header is JSON, which must be UTF-8; the model is the same otherwise.
    std::string text = header.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);

    std::string out(kMagic, kMagic + 8);
    put_u32(out, Model::kFormatVersion);
    put_u32(out, uint32_t(text.size()));
    put_u32(out, uint32_t(payload.size()));
    std::string body = text + payload;
    put_u32(out, crc_of(body.data(), body.size()));
    out += body;
    return out;
}

std::string model_identity(const Model& model) {
    const std::string bytes = encode_model(model);
    char hex[9];
    std::snprintf(hex, sizeof hex, "%08x", unsigned(crc_of(bytes.data() + kPrologue, bytes.size() - kPrologue)));
    return hex;
}

namespace {

// The prologue (docs/model-format.md): magic, version, sizes and checksum; on success the header
// text and the payload.
bool decode_prologue(const std::string& bytes, std::string& text, std::string& payload, std::string& error) {
    if (bytes.empty()) return error = "empty file", false;
    if (std::memcmp(bytes.data(), kMagic, std::min<size_t>(8, bytes.size())) != 0)
        return error = "not an lrpnoise model (bad magic number)", false;
    if (bytes.size() < kPrologue)
        return error = "truncated file (" + std::to_string(bytes.size()) + " bytes, shorter than the 24-byte prologue)",
               false;
    const uint32_t version = get_u32(bytes, 8);
    if (version == 1)
        return error =
                   "model format version 1 (a structure of cosine blocks) is no longer read: analyse the "
                   "example again",
               false;
    if (version != Model::kFormatVersion)
        return error = "unsupported model format version " + std::to_string(version) + " (this build reads version " +
                       std::to_string(Model::kFormatVersion) + ")",
               false;
    const uint64_t header_size = get_u32(bytes, 12), payload_size = get_u32(bytes, 16);
    const uint64_t expected = kPrologue + header_size + payload_size;
    if (bytes.size() < expected)
        return error = "truncated file (" + std::to_string(bytes.size()) + " bytes, header says " +
                       std::to_string(expected) + ")",
               false;
    if (bytes.size() > expected)
        return error = "trailing bytes after the model (" + std::to_string(bytes.size()) + " bytes, header says " +
                       std::to_string(expected) + ")",
               false;
    if (payload_size % 4)
        return error = "payload size " + std::to_string(payload_size) + " is not a multiple of 4", false;
    if (crc_of(bytes.data() + kPrologue, header_size + payload_size) != get_u32(bytes, 20))
        return error = "checksum mismatch: the file is corrupted", false;
    text = bytes.substr(kPrologue, header_size);
    payload = bytes.substr(kPrologue + header_size);
    return true;
}

// The header's "input" and "analysis" objects.
void decode_analysis(const json& h, Model& m) {
    const json& in = member(h, "input", "header: ");
    only_keys(in, {"width", "height", "source"}, "input: ");
    m.input_width = get_uint(in, "width", "input: ");
    m.input_height = get_uint(in, "height", "input: ");
    m.source = get_string(in, "source", "input: ");
    const json& an = member(h, "analysis", "header: ");
    only_keys(an, {"cosines", "strata", "welch_block", "table_size", "delta_scale", "seed", "choice"}, "analysis: ");
    m.cosines = get_uint(an, "cosines", "analysis: ");
    m.strata_asked = get_uint(an, "strata", "analysis: ");
    m.welch_block = get_uint(an, "welch_block", "analysis: ");
    m.table_size = get_uint(an, "table_size", "analysis: ");
    m.delta_scale = get_float(an, "delta_scale", "analysis: ");
    m.seed = get_uint(an, "seed", "analysis: ");
    m.choice = get_string(an, "choice", "analysis: ");
}

Channel decode_channel(const json& cj, size_t c, const std::string& payload) {
    const std::string w = "channel " + std::to_string(c) + ": ";
    only_keys(cj, {"name", "mean", "variance", "structure", "strata", "amplitude", "frequency", "histogram"}, w);
    Channel ch;
    ch.name = get_string(cj, "name", w);
    ch.mean = get_float(cj, "mean", w);
    ch.variance = get_float(cj, "variance", w);
    ch.structure = decode_structure(member(cj, "structure", w), w, payload);
    decode_random_phase(cj, w, payload, ch);
    if (cj.contains("histogram")) ch.histogram = decode_value_table(cj["histogram"], w + "histogram: ", payload);
    return ch;
}

Palette decode_palette(const json& pj, const std::string& payload) {
    Palette p;
    if (pj.is_null()) return p;
    only_keys(pj, {"colour", "variation", "v_min", "v_max", "index_value", "threshold", "share", "coordinate"},
              "palette: ");
    p.colour = get_float_array(pj, "colour", "palette: ");
    p.variation = get_float_array(pj, "variation", "palette: ");
    p.v_min = get_float_array(pj, "v_min", "palette: ");
    p.v_max = get_float_array(pj, "v_max", "palette: ");
    p.index_value = get_float_array(pj, "index_value", "palette: ");
    p.threshold = get_float_array(pj, "threshold", "palette: ");
    p.share = get_float_array(pj, "share", "palette: ");
    if (p.v_min.empty()) throw FormatError("palette: has no colours (use null)");
    if (pj.contains("coordinate")) {
        const json& tables = pj["coordinate"];
        if (!tables.is_array() || tables.size() != p.v_min.size())
            throw FormatError("palette: \"coordinate\" is not an array of one table per colour");
        for (size_t k = 0; k < tables.size(); ++k) {
            const std::string w = "palette: coordinate " + std::to_string(k) + ": ";
            if (tables[k].is_null()) throw FormatError(w + "is null");
            p.coordinate.push_back(decode_value_table(tables[k], w, payload));
        }
    }
    return p;
}

Channel decode_turbulence(const json& tj, const std::string& payload) {
    Channel t;
    if (tj.is_null()) return t;
    only_keys(tj, {"strata", "amplitude", "frequency"}, "turbulence: ");
    t.name = "turbulence";
    decode_random_phase(tj, "turbulence: ", payload, t);
    if (t.strata.empty()) throw FormatError("turbulence: has no strata (use null for none)");
    return t;
}

}  // namespace

bool decode_model(const std::string& bytes, Model& model, std::string& error) {
    std::string text, payload;
    if (!decode_prologue(bytes, text, payload, error)) return false;
    Model m;
    try {
        const json h = json::parse(text);
        only_keys(h, {"format", "input", "analysis", "channels", "palette", "turbulence", "shift"}, "header: ");
        if (get_string(h, "format", "header: ") != "lrpnoise-model")
            throw FormatError("header: \"format\" is not \"lrpnoise-model\"");
        decode_analysis(h, m);
        const json& chs = member(h, "channels", "header: ");
        if (!chs.is_array() || chs.empty() || chs.size() > kMaxChannels)
            throw FormatError("header: \"channels\" is not an array of 1 to 4 channels");
        for (size_t c = 0; c < chs.size(); ++c) m.channels.push_back(decode_channel(chs[c], c, payload));
        m.palette = decode_palette(member(h, "palette", "header: "), payload);
        m.turbulence = decode_turbulence(member(h, "turbulence", "header: "), payload);
        m.shift = decode_shift(member(h, "shift", "header: "));
    } catch (const nlohmann::json::exception& e) {
        error = std::string("header is not valid JSON: ") + e.what();
        return false;
    } catch (const FormatError& e) {
        error = e.what();
        return false;
    }
    if (!validate_model(m, error)) return false;
    model = std::move(m);
    return true;
}

bool read_model(const std::string& path, Model& model, std::string& error, ReadFault* fault) {
    ReadFault unused;
    ReadFault& at = fault ? *fault : unused;
    at = ReadFault::File;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) return error = path + ": model file does not exist", false;
    if (!std::filesystem::is_regular_file(path, ec)) return error = path + ": not a regular file", false;
    std::ifstream in(path, std::ios::binary);
    if (!in) return error = path + ": cannot open model file: " + std::strerror(errno), false;
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) return error = path + ": cannot read model file (not a regular file?)", false;
    if (size_t(size) > kMaxFileBytes) {
        at = ReadFault::Contents;
        return error = path + ": file of " + std::to_string(size) + " bytes is too large to be a model", false;
    }
    in.seekg(0);
    std::string bytes(size_t(size), '\0');
    if (!in.read(bytes.data(), size)) return error = path + ": read error", false;
    std::string why;
    at = ReadFault::Contents;
    if (!decode_model(bytes, model, why)) return error = path + ": " + why, false;
    at = ReadFault::None;
    return true;
}

bool write_model(const std::string& path, const Model& model, std::string& error) {
    std::string why;
    if (!validate_model(model, why)) return error = path + ": refusing to write: " + why, false;
    return write_file_atomic(path, encode_model(model), error);
}

}  // namespace lrp
