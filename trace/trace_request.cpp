// SPDX-License-Identifier: BSD-3-Clause
#include "trace/trace_request.h"

#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <utility>

#include "src/io/view_text.h"

namespace lrp::trace {

namespace {

using R = TraceRequest;

TraceOptionRow text(const char* name, std::string R::*member, const char* help, bool show_default = true) {
    TraceOptionRow row{name, help};
    row.text = member, row.show_default = show_default;
    return row;
}

TraceOptionRow integer(const char* name, long long R::*member, double low, double high, const char* help) {
    TraceOptionRow row{name, help};
    row.integer = member, row.low = low, row.high = high;
    return row;
}

TraceOptionRow number(const char* name, double R::*member, double low, double high, const char* help) {
    TraceOptionRow row{name, help};
    row.number = member, row.low = low, row.high = high;
    return row;
}

// A row whose sentinel value means "automatic" (framed, the model's seed, a still).
TraceOptionRow automatic(TraceOptionRow row, double value, bool low_open) {
    row.has_automatic = true, row.automatic = value, row.low_open = low_open, row.show_default = false;
    return row;
}

TraceOptionRow run_only(TraceOptionRow row) {
    row.in_fingerprint = false, row.show_default = false;
    return row;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, sep)) out.push_back(item);
    return out;
}

template <class E>
bool pick(const char* option, const std::string& text, std::initializer_list<std::pair<const char*, E>> names, E& out,
          std::string& error) {
    std::string list;
    for (const auto& [n, e] : names) {
        if (text == n) return out = e, true;
        list += list.empty() ? n : std::string(", ") + n;
    }
    return error = std::string("--") + option + " \"" + text + "\" is not one of " + list, false;
}

// The shortest text that reads back as `v`: exact for the fingerprint, short for messages.
std::string number_text(double v) {
    char text[32];
    const auto end = std::to_chars(text, text + sizeof text, v).ptr;
    return std::string(text, end);
}

// A number's or integer's range check, with the message that names the option.
bool in_range(const TraceOptionRow& row, double v, std::string& error) {
    if (row.has_automatic && v == row.automatic) return true;
    const bool above = row.low_open ? v > row.low : v >= row.low;
    if (std::isfinite(v) && above && v <= row.high) return true;
    const std::string range = row.low_open ? "(" + number_text(row.low) + ", " + number_text(row.high) + "]"
                                           : number_text(row.low) + ".." + number_text(row.high);
    return error = std::string("--") + row.name + " must be " + (row.integer ? "an integer" : "a finite number") +
                   " in " + range,
           false;
}

}  // namespace

// The command's order; the help texts are docs/cli.md's.
const std::vector<TraceOptionRow>& trace_option_table() {
    static const std::vector<TraceOptionRow> table = {
        text("shape", &R::shape, "Built-in shape without a mesh file: sphere, torus, box or plane"),
        text("size", &R::size, "Frame size WxH"),
        integer("spp", &R::spp, 1, 65536, "Samples per pixel"),
        run_only(integer("threads", &R::threads, 0, 1024, "Worker threads (0: all cores)")),
        automatic(integer("seed", &R::seed, 0, 4294967295.0, "Texture seed (default: the model's)"), -1, false),
        text("mapping", &R::mapping, "uv, triplanar or object (planar along the object's Z)"),
        automatic(number("texture-scale", &R::texture_scale, 0, 1e9,
                         "Texture units (example pixels) per UV unit or object unit (default: 2 example widths per "
                         "UV; one example width per bounding radius)"),
                  0, true),
        text("filter", &R::filter, "box (footprints from ray differentials) or none (point samples)"),
        number("bump", &R::bump, 0, 1e6,
               "Bump strength: height units per texture unit, as render --bump-scale; 0: off"),
        text("projection", &R::projection, "perspective or orthographic"),
        automatic(number("camera-distance", &R::camera_distance, 0, 1e12,
                         "Camera distance from the bounds' centre (default: framed)"),
                  0, true),
        number("fov", &R::fov, 0.1, 170, "Vertical field of view, degrees"),
        number("elevation", &R::elevation, -90, 90, "Camera elevation, degrees"),
        number("azimuth", &R::azimuth, -3600, 3600, "Camera azimuth, degrees (0: from +Z, 90: from +X)"),
        automatic(
            number("ortho-height", &R::ortho_height, 0, 1e12, "World height of an orthographic view (default: framed)"),
            0, true),
        automatic(integer("turntable", &R::turntable, 1, 100000, "Frames of a 360-degree turntable"), 0, false),
        text("orbit", &R::orbit, "object (the object turns under fixed light) or camera (the camera orbits)"),
        text("material", &R::material, "lambert or ggx (a dielectric coat over the albedo)"),
        number("roughness", &R::roughness, 0.01, 1, "GGX roughness"),
        number("light-intensity", &R::light_intensity, 0, 1e6, "Key light irradiance (scene-linear)"),
        number("light-angle", &R::light_angle, 0, 90, "Key light angular diameter, degrees (soft shadows)"),
        number("light-elevation", &R::light_elevation, -90, 90, "Key light elevation, degrees"),
        number("light-azimuth", &R::light_azimuth, -3600, 3600, "Key light azimuth, degrees"),
        text("environment", &R::environment, "sky (gradient) or constant"),
        number("environment-intensity", &R::environment_intensity, 0, 1e6, "Environment radiance scale"),
        text("aov", &R::aov, "Extra channels, comma-separated: albedo, normal, depth, uv, height", false),
        text("out-colorspace", &R::out_colorspace, "OCIO colourspace of the EXR's colours (default: scene_linear)",
             false),
    };
    return table;
}

std::string option_text(const TraceRequest& r, const TraceOptionRow& row) {
    if (row.text) return r.*row.text;
    if (row.integer) return std::to_string(r.*row.integer);
    return number_text(r.*row.number);
}

bool trace_options(const TraceRequest& r, bool has_mesh, TraceOptions& o, Shape& shape, std::string& error) {
    // The ranges first, in the table's order; then the texts.
    for (const TraceOptionRow& row : trace_option_table()) {
        if (row.integer && !in_range(row, double(r.*row.integer), error)) return false;
        if (row.number && !in_range(row, r.*row.number, error)) return false;
    }
    o = TraceOptions();
    long long w = 0, h = 0;
    if (!parse_size(r.size, w, h) || w < 1 || h < 1 || w > 16384 || h > 16384)
        return error = "--size \"" + r.size + "\" is not WxH with sides in 1..16384", false;
    o.width = int(w), o.height = int(h), o.spp = int(r.spp);
    if (!has_mesh && !parse_shape(r.shape, shape))
        return error = "--shape \"" + r.shape + "\" is not one of sphere, torus, box, plane", false;
    if (!pick<Mapping>("mapping", r.mapping,
                       {{"uv", Mapping::Uv}, {"triplanar", Mapping::Triplanar}, {"object", Mapping::Object}}, o.mapping,
                       error) ||
        !pick<bool>("filter", r.filter, {{"box", true}, {"none", false}}, o.filter, error) ||
        !pick<Projection>("projection", r.projection,
                          {{"perspective", Projection::Perspective}, {"orthographic", Projection::Orthographic}},
                          o.projection, error) ||
        !pick<bool>("orbit", r.orbit, {{"object", true}, {"camera", false}}, o.orbit_object, error) ||
        !pick<Material>("material", r.material, {{"lambert", Material::Lambert}, {"ggx", Material::Ggx}}, o.material,
                        error) ||
        !pick<Environment>("environment", r.environment,
                           {{"sky", Environment::Sky}, {"constant", Environment::Constant}}, o.environment, error))
        return false;
    for (const std::string& name : split(r.aov, ',')) {
        if (name == "albedo")
            o.aov_albedo = true;
        else if (name == "normal")
            o.aov_normal = true;
        else if (name == "depth")
            o.aov_depth = true;
        else if (name == "uv")
            o.aov_uv = true;
        else if (name == "height")
            o.aov_height = true;
        else if (!name.empty())
            return error = "--aov \"" + name + "\" is not one of albedo, normal, depth, uv, height", false;
    }
    o.texture_scale = r.texture_scale, o.bump = r.bump;
    o.fov = r.fov, o.distance = r.camera_distance, o.elevation = r.elevation, o.azimuth = r.azimuth;
    o.ortho_height = r.ortho_height, o.roughness = r.roughness;
    o.light_intensity = r.light_intensity, o.light_angle = r.light_angle;
    o.light_elevation = r.light_elevation, o.light_azimuth = r.light_azimuth;
    o.environment_intensity = r.environment_intensity;
    o.frames = r.turntable > 0 ? int(r.turntable) : 1;
    return true;
}

std::string trace_fingerprint(const TraceRequest& r, const std::string& model_id, const std::string& mesh_name,
                              uint64_t triangles, uint64_t mesh_digest) {
    char digest[17];
    std::snprintf(digest, sizeof digest, "%016" PRIx64, mesh_digest);
    std::string s = "model " + model_id + "; mesh " + mesh_name + " (" + std::to_string(triangles) +
                    " triangles, digest " + digest + ")";
    for (const TraceOptionRow& row : trace_option_table())
        if (row.in_fingerprint) s += std::string("; ") + row.name + " " + option_text(r, row);
    return s;
}

}  // namespace lrp::trace
