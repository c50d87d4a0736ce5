// SPDX-License-Identifier: BSD-3-Clause
// A trace's options as `lrpnoise trace` and the Python binding's Model.trace() take them
// (docs/trace.md): one table names each option, its help, its range and whether the frames
// depend on it. From the table the command registers its options, both callers check them
// with the same one-line messages (they name the command's options; the binding's keyword
// arguments are the same names with '_' for '-'), and the --resume fingerprint lists every
// option a frame depends on: an option added to the table is in the fingerprint.
#pragma once

#include <string>
#include <vector>

#include "trace/shapes.h"
#include "trace/trace_options.h"

namespace lrp::trace {

// The options as given: text for the choices and sizes, numbers as parsed. Defaults are the
// command's. A sentinel (0, or -1 for the seed) means "automatic" where the table says so.
struct TraceRequest {
    std::string shape = "sphere", size = "960x540", mapping = "uv", filter = "box", projection = "perspective";
    std::string orbit = "object", material = "lambert", environment = "sky", aov, out_colorspace;
    long long spp = 16, seed = -1, turntable = 0, threads = 0;
    double texture_scale = 0, bump = 0, camera_distance = 0, fov = 30, elevation = 20, azimuth = 30;
    double ortho_height = 0, roughness = 0.4, light_intensity = 3, light_angle = 3, light_elevation = 45;
    double light_azimuth = -40, environment_intensity = 0.35;
};

// One row of the table. Exactly one of text, integer and number is set.
struct TraceOptionRow {
    const char* name;  // the command's option without "--" ("light-angle")
    const char* help;
    std::string TraceRequest::*text = nullptr;
    long long TraceRequest::*integer = nullptr;
    double TraceRequest::*number = nullptr;
    // A number's or integer's range: [low, high], or (low, high] where low_open.
    double low = 0, high = 0;
    bool low_open = false;
    // The value that means "automatic" (outside the range), where `has_automatic`.
    bool has_automatic = false;
    double automatic = 0;
    bool show_default = true;    // --help shows the default
    bool in_fingerprint = true;  // false: how the frames are run (threads), not what they hold
};

// Every option of the table, in the command's --help order.
const std::vector<TraceOptionRow>& trace_option_table();

// The option's value as the fingerprint writes it (numbers in the shortest text that reads back
// as the same double).
std::string option_text(const TraceRequest& request, const TraceOptionRow& row);

// The frame options of `request` and its built-in shape, checked in the table's order: false
// with the message naming the first option at fault ("--fov must be a finite number in
// 0.1..170"). `has_mesh`: a mesh file is given (--shape is then not read). The frame number,
// the frame count and out_colorspace's presence in the OCIO config are the caller's.
bool trace_options(const TraceRequest& request, bool has_mesh, TraceOptions& options, Shape& shape, std::string& error);

// What a frame depends on but its number: the model's identity, the mesh (its name, triangles
// and digest) and every option of the table that is in_fingerprint. Written into each frame's
// header (lrp:trace), and what --resume compares a finished frame with.
std::string trace_fingerprint(const TraceRequest& request, const std::string& model_id, const std::string& mesh_name,
                              uint64_t triangles, uint64_t mesh_digest);

}  // namespace lrp::trace
