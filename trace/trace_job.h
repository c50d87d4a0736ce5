// SPDX-License-Identifier: BSD-3-Clause
// The frames of one trace, as `lrpnoise trace` writes them and Model.trace() returns them: made
// once from a checked request (trace_request.h), a model and a mesh (the scene, the texture,
// the channels, the fingerprint), then each frame traced band by band. The two callers differ
// only in where the bands go (an EXR and a preview, or a numpy array).
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lrp/engine.h>

#include "trace/render.h"
#include "trace/trace_request.h"

namespace lrp::trace {

// One attribute of a frame's EXR header.
struct FrameAttribute {
    enum class Type { Text, Int, Float, Matrix44 } type;
    std::string name, text;
    int integer = 0;
    float number = 0;
    float matrix[16] = {};
};

class TraceJob {
  public:
    TraceJob() = default;
    TraceJob(const TraceJob&) = delete;
    TraceJob& operator=(const TraceJob&) = delete;

    // Checks `request` (trace_options(): callers check it first, before they read a mesh) and
    // prepares its frames: `mesh` as read (load_mesh_isolated) from `mesh_path`, or null and ""
    // for request.shape. `model` must validate and outlive the job. Builds
    // Embree's BVH on the calling TBB arena. False with a one-line message: an option at fault,
    // uv mapping on a mesh without UVs, or Embree's.
    bool prepare(const TraceRequest& request, const Model& model, std::unique_ptr<Mesh> mesh,
                 const std::string& mesh_path, std::string& error);

    const TraceOptions& options() const { return options_; }
    const Mesh& mesh() const { return *mesh_; }
    // The mesh as messages name it: its path, or "--shape NAME".
    const std::string& mesh_name() const { return mesh_name_; }
    const std::vector<std::string>& channel_names() const { return names_; }
    const std::string& fingerprint() const { return fingerprint_; }
    uint32_t seed() const { return seed_; }
    // The frame range's count: the turntable's, or 1 for a still.
    int frames() const { return options_.frames; }

    // The offsets of the channels that hold colours (the beauty, and the albedo AOV), three
    // each, for the caller's conversion to the output colourspace.
    std::vector<int> colour_channels() const;

    // The `lrp:*` attributes, colourspace, camera and engine of frame `frame`'s EXR header;
    // `colorspace`: the output colourspace's name.
    std::vector<FrameAttribute> frame_attributes(int frame, const std::string& colorspace) const;

    // Rows [y0, y0 + rows) of frame `frame` (1-based) into `pixels`, scene-linear, as
    // trace_frame() (run on the calling TBB arena).
    bool trace_band(int frame, int y0, int rows, std::vector<float>& pixels, TraceStats* stats,
                    const std::atomic<bool>* cancel, const std::function<void(double)>& progress,
                    std::string& error) const;

  private:
    TraceOptions options_;
    std::unique_ptr<Mesh> mesh_;
    std::unique_ptr<Scene> scene_;
    std::unique_ptr<PointEvaluator> texture_;
    std::vector<std::string> names_;
    std::string mesh_name_, fingerprint_, model_id_;
    uint32_t seed_ = 0;
    double texture_scale_ = 0;
};

}  // namespace lrp::trace
