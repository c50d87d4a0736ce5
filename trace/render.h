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

#include "trace/aovs.h"
#include "trace/scene.h"
#include "trace/trace_options.h"

namespace lrp::trace {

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
