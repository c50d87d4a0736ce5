// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise trace: stills and turntables of a textured mesh, ray traced with Embree
// (docs/trace.md). Every frame is a pure function of the arguments: a farm splits a turntable
// with --frames and the frames are the same bits as a full run's; --resume skips frames whose
// file is complete.
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>
#include <sstream>

#include <lrp/lrp.h>

#include "cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/text.h"
#include "src/io/colour_spaces.h"
#include "src/io/image_output.h"
#include "src/io/view_text.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "trace/render.h"
#include "trace/shapes.h"

namespace lrp::cli {

namespace {

constexpr int kExrTile = 64;

// The path of frame f: the last run of '#' in `pattern` replaced by f, zero-padded to the run's
// length; the pattern itself when it has none.
std::string frame_path(const std::string& pattern, int f) {
    const size_t end = pattern.find_last_of('#');
    if (end == std::string::npos) return pattern;
    size_t begin = end;
    while (begin > 0 && pattern[begin - 1] == '#') --begin;
    // Any run length: a fixed buffer cut 32 or more '#' short, and every frame went to one file.
    std::string digits = std::to_string(f);
    if (digits.size() < end - begin + 1) digits.insert(0, end - begin + 1 - digits.size(), '0');
    return pattern.substr(0, begin) + digits + pattern.substr(end + 1);
}

bool parse_frames(const std::string& text, int frames, int& first, int& last, std::string& error) {
    first = 1, last = frames;
    if (text.empty()) return true;
    long long a = 0, b = 0;
    const size_t dash = text.find('-');
    const bool ok = dash == std::string::npos ? parse_int(text, a) && (b = a, true)
                                              : parse_int(text.substr(0, dash), a) && parse_int(text.substr(dash + 1), b);
    if (!ok || a > b) return error = "--frames \"" + text + "\" is not A-B or A (frame numbers, A <= B)", false;
    if (a < 1 || b > frames)
        return error = "--frames " + text + " is outside the turntable's frames 1-" + std::to_string(frames), false;
    first = int(a), last = int(b);
    return true;
}

std::vector<std::string> split(const std::string& text, char sep) {
    std::vector<std::string> out;
    std::string item;
    std::istringstream in(text);
    while (std::getline(in, item, sep)) out.push_back(item);
    return out;
}

template <class E>
bool pick(const std::string& what, const std::string& text, const std::vector<std::pair<const char*, E>>& names,
          E& out, std::string& error) {
    std::string list;
    for (const auto& [n, e] : names) {
        if (text == n) return out = e, true;
        list += list.empty() ? n : std::string(", ") + n;
    }
    return error = what + " \"" + text + "\" is not one of " + list, false;
}

// A description of everything a frame depends on but its number: written into each frame's
// header, and what --resume compares a finished frame with.
std::string fingerprint(const TraceArgs& a, const std::string& model_id, const trace::Mesh& mesh) {
    std::ostringstream s;
    s.precision(17);
    char digest[17];
    std::snprintf(digest, sizeof digest, "%016llx", (unsigned long long)trace::mesh_digest(mesh));
    s << "model " << model_id << "; mesh " << (a.mesh.empty() ? "shape:" + a.shape : a.mesh) << " ("
      << mesh.triangle_count() << " triangles, digest " << digest << "); size " << a.size << "; spp " << a.spp << "; seed " << a.seed
      << "; mapping " << a.mapping << " scale " << a.texture_scale << "; filter " << a.filter << "; bump " << a.bump
      << "; camera " << a.projection << " fov " << a.fov << " distance " << a.camera_distance << " elevation "
      << a.elevation << " azimuth " << a.azimuth << " ortho " << a.ortho_height << "; turntable " << a.turntable
      << " orbit " << a.orbit << "; material " << a.material << " roughness " << a.roughness << "; light "
      << a.light_intensity << " angle " << a.light_angle << " at " << a.light_elevation << "/" << a.light_azimuth
      << "; environment " << a.environment << " " << a.environment_intensity << "; aov " << a.aovs << "; colorspace "
      << a.out_colorspace;
    return s.str();
}

}  // namespace

void add_trace(CLI::App& app, TraceArgs& a) {
    CLI::App* c = app.add_subcommand("trace", "Ray trace a textured mesh (Embree): stills and turntables to EXR");
    c->add_option("--model", a.model, "Model file (.lrp)")->required();
    c->add_option("mesh", a.mesh, "Mesh file: OBJ, PLY, glTF 2 (.gltf, .glb), FBX or Collada (default: --shape)");
    c->add_option("-o,--output", a.output, "Output EXR; with --turntable, #### is replaced by the frame number")
        ->required();
    c->add_option("--shape", a.shape, "Built-in shape without a mesh file: sphere, torus, box or plane")
        ->capture_default_str();
    c->add_option("--size", a.size, "Frame size WxH")->capture_default_str();
    c->add_option("--spp", a.spp, "Samples per pixel")->check(decimal_integer())->check(CLI::Range(1, 65536))
        ->capture_default_str();
    c->add_option("--threads", a.threads, "Worker threads (0: all cores)")->check(decimal_integer())
        ->check(CLI::Range(0, 1024));
    c->add_option("--seed", a.seed, "Texture seed (default: the model's)")->check(decimal_integer())
        ->check(CLI::Range(0LL, 4294967295LL));
    c->add_option("--mapping", a.mapping, "uv, triplanar or object (planar along the object's Z)")
        ->capture_default_str();
    c->add_option("--texture-scale", a.texture_scale,
                  "Texture units (example pixels) per UV unit or object unit (default: 2 example widths per UV; "
                  "one example width per bounding radius)")
        ->check(positive_at_most(1e9));
    c->add_option("--filter", a.filter, "box (footprints from ray differentials) or none (point samples)")
        ->capture_default_str();
    c->add_option("--bump", a.bump, "Bump strength: height units per texture unit, as render --bump-scale; 0: off")
        ->check(finite_number())->check(CLI::Range(0.0, 1e6));
    c->add_option("--projection", a.projection, "perspective or orthographic")->capture_default_str();
    c->add_option("--camera-distance", a.camera_distance, "Camera distance from the bounds' centre (default: framed)")
        ->check(positive_at_most(1e12));
    c->add_option("--fov", a.fov, "Vertical field of view, degrees")->check(finite_number())
        ->check(CLI::Range(0.1, 170.0))->capture_default_str();
    c->add_option("--elevation", a.elevation, "Camera elevation, degrees")->check(finite_number())
        ->check(CLI::Range(-90.0, 90.0))->capture_default_str();
    c->add_option("--azimuth", a.azimuth, "Camera azimuth, degrees (0: from +Z, 90: from +X)")
        ->check(finite_number())->check(CLI::Range(-3600.0, 3600.0))->capture_default_str();
    c->add_option("--ortho-height", a.ortho_height, "World height of an orthographic view (default: framed)")
        ->check(positive_at_most(1e12));
    c->add_option("--turntable", a.turntable, "Frames of a 360-degree turntable")->check(decimal_integer())
        ->check(CLI::Range(1, 100000));
    c->add_option("--frames", a.frames, "Frames to render, A-B or A (1-based; default: all)");
    c->add_flag("--resume", a.resume, "Skip frames whose file is complete (the same render's)");
    c->add_option("--orbit", a.orbit, "object (the object turns under fixed light) or camera (the camera orbits)")
        ->capture_default_str();
    c->add_option("--material", a.material, "lambert or ggx (a dielectric coat over the albedo)")
        ->capture_default_str();
    c->add_option("--roughness", a.roughness, "GGX roughness")->check(finite_number())
        ->check(CLI::Range(0.01, 1.0))->capture_default_str();
    c->add_option("--light-intensity", a.light_intensity, "Key light irradiance (scene-linear)")
        ->check(finite_number())->check(CLI::Range(0.0, 1e6))->capture_default_str();
    c->add_option("--light-angle", a.light_angle, "Key light angular diameter, degrees (soft shadows)")
        ->check(finite_number())->check(CLI::Range(0.0, 90.0))->capture_default_str();
    c->add_option("--light-elevation", a.light_elevation, "Key light elevation, degrees")->check(finite_number())
        ->check(CLI::Range(-90.0, 90.0))->capture_default_str();
    c->add_option("--light-azimuth", a.light_azimuth, "Key light azimuth, degrees")->check(finite_number())
        ->check(CLI::Range(-3600.0, 3600.0))->capture_default_str();
    c->add_option("--environment", a.environment, "sky (gradient) or constant")->capture_default_str();
    c->add_option("--environment-intensity", a.environment_intensity, "Environment radiance scale")
        ->check(finite_number())->check(CLI::Range(0.0, 1e6))->capture_default_str();
    c->add_option("--aov", a.aovs, "Extra channels, comma-separated: albedo, normal, depth, uv, height");
    c->add_option("--out-colorspace", a.out_colorspace, "OCIO colourspace of the EXR's colours (default: scene_linear)");
    c->add_option("--preview", a.preview, "Also write an 8-bit preview (PNG, ...) through the OCIO display view; "
                                          "#### as in -o");
    c->add_flag("--stats", a.stats, "Print one JSON line per frame on stdout: seconds, texture share, rays");
}

int run_trace(const TraceArgs& a) {
    // Bad option values and options that do not go together: exit status 2 (docs/cli.md).
    std::string error;
    trace::TraceOptions o;
    long long w = 0, h = 0;
    if (!parse_size(a.size, w, h) || w < 1 || h < 1 || w > 16384 || h > 16384)
        return report_usage("--size \"" + a.size + "\" is not WxH with sides in 1..16384");
    o.width = int(w), o.height = int(h), o.spp = a.spp;
    if (!pick<trace::Mapping>("--mapping", a.mapping,
                              {{"uv", trace::Mapping::Uv}, {"triplanar", trace::Mapping::Triplanar},
                               {"object", trace::Mapping::Object}},
                              o.mapping, error) ||
        !pick<trace::Projection>("--projection", a.projection,
                                 {{"perspective", trace::Projection::Perspective},
                                  {"orthographic", trace::Projection::Orthographic}},
                                 o.projection, error) ||
        !pick<trace::Material>("--material", a.material, {{"lambert", trace::Material::Lambert}, {"ggx", trace::Material::Ggx}},
                               o.material, error) ||
        !pick<trace::Environment>("--environment", a.environment,
                                  {{"sky", trace::Environment::Sky}, {"constant", trace::Environment::Constant}},
                                  o.environment, error) ||
        !pick<bool>("--filter", a.filter, {{"box", true}, {"none", false}}, o.filter, error) ||
        !pick<bool>("--orbit", a.orbit, {{"object", true}, {"camera", false}}, o.orbit_object, error))
        return report_usage(error);
    trace::Shape shape;
    if (a.mesh.empty() && !trace::parse_shape(a.shape, shape))
        return report_usage("--shape \"" + a.shape + "\" is not one of sphere, torus, box, plane");
    for (const std::string& name : split(a.aovs, ',')) {
        if (name == "albedo") o.aov_albedo = true;
        else if (name == "normal") o.aov_normal = true;
        else if (name == "depth") o.aov_depth = true;
        else if (name == "uv") o.aov_uv = true;
        else if (name == "height") o.aov_height = true;
        else if (!name.empty()) return report_usage("--aov \"" + name + "\" is not one of albedo, normal, depth, uv, height");
    }
    o.texture_scale = a.texture_scale, o.bump = a.bump;
    o.fov = a.fov, o.distance = a.camera_distance, o.elevation = a.elevation, o.azimuth = a.azimuth;
    o.ortho_height = a.ortho_height, o.roughness = a.roughness;
    o.light_intensity = a.light_intensity, o.light_angle = a.light_angle;
    o.light_elevation = a.light_elevation, o.light_azimuth = a.light_azimuth;
    o.environment_intensity = a.environment_intensity;
    o.frames = a.turntable > 0 ? a.turntable : 1;
    int first = 1, last = 1;
    if (!parse_frames(a.frames, o.frames, first, last, error)) return report_usage(error);
    if (o.frames > 1 && a.output.find('#') == std::string::npos)
        return report_usage("-o \"" + a.output + "\" needs #### (the frame number) for a turntable of " +
                            std::to_string(o.frames) + " frames");
    if (o.frames > 1 && !a.preview.empty() && a.preview.find('#') == std::string::npos)
        return report_usage("--preview \"" + a.preview + "\" needs #### (the frame number) for a turntable of " +
                            std::to_string(o.frames) + " frames");
    if (std::filesystem::path(frame_path(a.output, 1)).extension() != ".exr")
        return report_usage("-o \"" + a.output + "\": the output must be an .exr file (--preview writes the 8-bit image)");
    // No output may be an input or another output: two frames (or previews) whose paths resolve
    // to one file, through a symbolic link or `..`, would overwrite each other, and --resume
    // would keep the survivor for both.
    std::map<std::string, std::string> targets;  // resolved path -> the output it is
    const auto distinct = [&](const std::string& path, std::string& error) {
        const auto [at, inserted] = targets.emplace(resolve_output_path(path), path);
        if (inserted) return true;
        return error = "\"" + path + "\" and \"" + at->second + "\" are one file (" + at->first +
                       "): each frame needs its own",
               false;
    };
    for (int f = first; f <= last; ++f) {
        std::vector<std::string> inputs = {a.model};
        if (!a.mesh.empty()) inputs.push_back(a.mesh);
        if (!check_output_path(frame_path(a.output, f), inputs, error)) return report_error(error);
        if (!a.preview.empty()) {
            inputs.push_back(frame_path(a.output, f));
            if (!check_output_path(frame_path(a.preview, f), inputs, error)) return report_error(error);
            if (same_target(frame_path(a.preview, f), frame_path(a.output, f)))
                return report_error("--preview must not be the output file");
        }
        if (!distinct(frame_path(a.output, f), error)) return report_error(error);
        if (!a.preview.empty() && !distinct(frame_path(a.preview, f), error)) return report_error(error);
    }
    // The mesh first, in a child process (a crash inside assimp's readers is an error, not the
    // end of this one), before anything here starts a thread.
    trace::Mesh mesh;
    if (!a.mesh.empty()) {
        if (!trace::load_mesh_isolated(a.mesh, mesh, error)) return report_error(error);
    } else {
        mesh = trace::make_shape(shape);
    }
    ColourSpaces spaces;
    if (!spaces.load(error)) return report_error(error);
    const std::string out_cs = a.out_colorspace.empty() ? spaces.scene_linear() : a.out_colorspace;
    if (!spaces.has(out_cs))
        return report_error("--out-colorspace \"" + out_cs + "\" is not in the OCIO config " + spaces.config_path());

    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    const std::string mesh_name = a.mesh.empty() ? "--shape " + a.shape : a.mesh;
    if (o.mapping == trace::Mapping::Uv && !mesh.has_uvs())
        return report_error("\"" + mesh_name + "\" has no UVs: use --mapping triplanar or --mapping object");
    if (mesh.skipped_nonfinite || mesh.skipped_degenerate)
        std::fprintf(stderr, "lrpnoise: warning: %s: skipped %llu triangles with a NaN or infinite vertex and %llu "
                             "degenerate ones\n",
                     printable(mesh_name).c_str(), (unsigned long long)mesh.skipped_nonfinite,
                     (unsigned long long)mesh.skipped_degenerate);
    const int threads = a.threads > 0 ? a.threads : tbb::info::default_concurrency();
    tbb::task_arena arena(threads);
    trace::Scene scene;
    bool built = false;
    arena.execute([&] { built = scene.build(mesh, error); });
    if (!built) return report_error(error);
    EvalParams params;
    params.seed = a.seed >= 0 ? uint32_t(a.seed) : model.seed;
    PointEvaluator texture(model, params);
    const std::vector<std::string> names = trace::trace_channel_names(o);
    const int channels = int(names.size());
    const std::string model_id = model_identity(model);
    const std::string print = fingerprint(a, model_id, mesh);
    const double scale = o.texture_scale > 0 ? o.texture_scale : trace::texture_scale_for(mesh, model, o.mapping);

    std::vector<float> pixels, display;
    for (int f = first; f <= last; ++f) {
        const std::string path = frame_path(a.output, f);
        // A frame cut short by a killed task is redone: every pixel must read back.
        if (a.resume && finished_output(path, o.width, o.height, channels, "lrp:frame", f, "lrp:trace", print, true))
            continue;
        o.frame = f;
        OIIO::ParamValueList attrs;
        attrs.attribute("oiio:ColorSpace", out_cs);
        attrs.attribute("colorspace", out_cs);
        attrs.attribute("lrp:colorspace", out_cs);
        attrs.attribute("lrp:model_id", model_id);
        attrs.attribute("lrp:seed", int(params.seed));
        attrs.attribute("lrp:frame", f);
        attrs.attribute("lrp:frames", o.frames);
        attrs.attribute("lrp:texture_scale", float(scale));
        attrs.attribute("lrp:trace", print);
        attrs.attribute("lrp:engine", "trace (Embree " + std::to_string(RTC_VERSION_MAJOR) + "." +
                                          std::to_string(RTC_VERSION_MINOR) + ", point evaluator)");
        attrs.attribute("lrp:skipped_triangles", int(mesh.skipped_nonfinite + mesh.skipped_degenerate));
        attrs.attribute("lrp:normal", "N.X/Y/Z: world space, +Y up, bump included");
        float m[16];
        trace::camera_matrix(mesh, o, m);
        attrs.attribute("worldToCamera", OIIO::TypeMatrix44, m);

        // Streamed: a band of one row of EXR tiles (64 rows) is traced, converted and written
        // (and its preview rows), then the next: memory is one band's whatever the frame's size.
        trace::TraceStats stats;
        const uint64_t frame_pixels = uint64_t(o.width) * uint64_t(o.height);
        Progress progress(frame_pixels);
        const auto t0 = std::chrono::steady_clock::now();
        BandedImageWriter exr, preview;
        if (!exr.open_tiled_exr(path, o.width, o.height, names, kExrTile, attrs, error)) return report_error(error);
        if (!a.preview.empty() && !preview.open_preview(frame_path(a.preview, f), o.width, o.height, 3, error))
            return report_error(error);
        for (int y0 = 0; y0 < o.height; y0 += kExrTile) {
            const int rows = std::min(kExrTile, o.height - y0);
            const uint64_t before = uint64_t(y0) * uint64_t(o.width), band = uint64_t(rows) * uint64_t(o.width);
            const std::atomic<bool>* cancel = begin_cancellable();
            bool ok = false;
            arena.execute([&] {
                ok = trace::trace_frame(scene, texture, o, y0, y0 + rows, pixels, &stats, cancel,
                                        [&](double done) { progress.update(before + uint64_t(done * double(band))); },
                                        error);
            });
            end_cancellable();
            if (!ok) {
                progress.finish();
                if (interrupted()) return report_error(path + ": interrupted; no file written") + 129;
                return report_error(error);
            }
            const size_t count = size_t(band);
            if (!a.preview.empty()) {
                // The beauty over black, through the display view.
                display.resize(count * 3);
                for (size_t i = 0; i < count; ++i)
                    for (int c = 0; c < 3; ++c) display[i * 3 + c] = pixels[i * channels + c];
                if (!spaces.to_display(display.data(), count, 3, 3, error) ||
                    !preview.write_band(y0, rows, display.data(), error))
                    return report_error(error);
            }
            if (!spaces.convert(pixels.data(), count, channels, 3, spaces.scene_linear(), out_cs, error))
                return report_error(error);
            if (o.aov_albedo &&
                !spaces.convert(pixels.data() + 4, count, channels, 3, spaces.scene_linear(), out_cs, error))
                return report_error(error);
            if (!exr.write_band(y0, rows, pixels.data(), error)) return report_error(error);
        }
        progress.finish();
        if (!exr.finish(error)) return report_error(error);
        if (!a.preview.empty() && !preview.finish(error)) return report_error(error);
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (a.stats) {
            const double busy = stats.texture_seconds + stats.other_seconds;
            nlohmann::json j = {{"frame", f},
                                {"seconds", seconds},
                                {"texture_share", busy > 0 ? stats.texture_seconds / busy : 0.0},
                                {"camera_rays", stats.camera_rays},
                                {"shadow_rays", stats.shadow_rays},
                                {"texture_points", stats.texture_points},
                                {"threads", threads}};
            std::printf("%s\n", j.dump().c_str());
            std::fflush(stdout);
        }
    }
    return 0;
}

}  // namespace lrp::cli
