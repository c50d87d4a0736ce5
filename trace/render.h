// SPDX-License-Identifier: BSD-3-Clause
// One frame of `lrpnoise trace` (docs/trace.md): a camera framed on the mesh, rays traced by
// Embree, each hit's texture evaluated by the point evaluator (lrp/engine.h) under the
// footprint its ray differentials give (eqs. M17-M20), bump-mapped from the analytic gradient
// (eq. M21), lit by a soft key light and an environment. Every pixel is a pure function of the
// options, the model and the pixel: tiles, threads and the order of frames do not matter.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <lrp/engine.h>

#include "trace/scene.h"

namespace lrp::trace {

enum class Mapping { Uv, Triplanar, Object };
enum class Material { Lambert, Ggx };
enum class Environment { Constant, Sky };
enum class Projection { Perspective, Orthographic };

struct TraceOptions {
    int width = 960, height = 540, spp = 16;
    // Texture placement: texture units per UV unit (uv) or per object unit (object, triplanar);
    // 0: automatic (texture_scale_for()).
    Mapping mapping = Mapping::Uv;
    double texture_scale = 0;
    bool filter = true;  // footprints from ray differentials; false: point samples
    double bump = 0;     // height units per texture unit, as `render --bump-scale`; 0: no bump
    // Camera, looking at the centre of the mesh's bounds: degrees, world units (0: framed).
    Projection projection = Projection::Perspective;
    double fov = 30, distance = 0, elevation = 20, azimuth = 30, ortho_height = 0;
    // Turntable: frame f of n (1-based) turns by 360 (f - 1) / n degrees; with orbit_object the
    // key light turns with the camera, which is the object turning under fixed light.
    int frame = 1, frames = 1;
    bool orbit_object = true;
    Material material = Material::Lambert;
    double roughness = 0.4;
    double light_intensity = 3, light_angle = 3, light_elevation = 45, light_azimuth = -40;
    Environment environment = Environment::Sky;
    double environment_intensity = 0.35;
    bool aov_albedo = false, aov_normal = false, aov_depth = false, aov_uv = false, aov_height = false;
};

// The channels of a frame: R, G, B, A (premultiplied by coverage), then the AOVs asked, in the
// order albedo (albedo.R/G/B), normal (N.X/Y/Z, world space, bump included), depth (Z, along
// the view axis), uv (uv.U, uv.V), height. AOVs are the mean over a pixel's samples that hit;
// 0 where none did.
std::vector<std::string> trace_channel_names(const TraceOptions& options);

// The automatic texture scale: for uv, 2 example widths per UV unit; else one example width
// across the mesh's bounding radius.
double texture_scale_for(const Mesh& mesh, const Model& model, Mapping mapping);

struct TraceStats {
    double texture_seconds = 0, other_seconds = 0;  // thread-seconds, summed over tiles
    uint64_t camera_rays = 0, shadow_rays = 0, texture_points = 0;
};

// Renders rows [row_begin, row_end) of one frame (row_begin a multiple of the 16-pixel tile;
// row_end clamped to the frame's height) into `pixels` (trace_channel_names().size() floats per
// pixel, rows top down), in parallel over 16 x 16 tiles on the calling TBB arena. A band's
// pixels are those of the whole frame: each tile is traced in sample order whatever the band.
// `progress` (if set) is called with the band's share done, from one thread at a time. False
// with `error` if `cancel` was set (the band is then incomplete).
bool trace_frame(const Scene& scene, const PointEvaluator& texture, const TraceOptions& options, int row_begin,
                 int row_end, std::vector<float>& pixels, TraceStats* stats, const std::atomic<bool>* cancel,
                 const std::function<void(double)>& progress, std::string& error);

// The camera of a frame, for the EXR header: world-to-camera (row-major 4x4, camera looking
// down -Z) and the position.
void camera_matrix(const Mesh& mesh, const TraceOptions& options, float world_to_camera[16]);

}  // namespace lrp::trace
