// SPDX-License-Identifier: BSD-3-Clause
#include "trace/trace_job.h"

#include <string>

#include "trace/aovs.h"
#include "trace/shapes.h"

namespace lrp::trace {

bool TraceJob::prepare(const TraceRequest& request, const Model& model, std::unique_ptr<Mesh> mesh,
                       const std::string& mesh_path, std::string& error) {
    Shape shape;
    if (!trace_options(request, mesh != nullptr, options_, shape, error)) return false;
    const bool from_file = mesh != nullptr;
    mesh_name_ = from_file ? mesh_path : "--shape " + request.shape;
    mesh_ = from_file ? std::move(mesh) : std::make_unique<Mesh>(make_shape(shape));
    if (options_.mapping == Mapping::Uv && !mesh_->has_uvs())
        return error = "\"" + mesh_name_ + "\" has no UVs: use --mapping triplanar or --mapping object", false;
    scene_ = std::make_unique<Scene>();
    if (!scene_->build(*mesh_, error)) return false;
    EvalParams params;
    seed_ = params.seed = request.seed >= 0 ? uint32_t(request.seed) : model.seed;
    texture_ = std::make_unique<PointEvaluator>(model, params);
    names_ = trace_channel_names(options_);
    model_id_ = model_identity(model);
    fingerprint_ = trace_fingerprint(request, model_id_, from_file ? mesh_path : "shape:" + request.shape,
                                     mesh_->triangle_count(), mesh_digest(*mesh_));
    texture_scale_ =
        options_.texture_scale > 0 ? options_.texture_scale : texture_scale_for(*mesh_, model, options_.mapping);
    return true;
}

std::vector<int> TraceJob::colour_channels() const {
    // The beauty (RGB, then A) and the albedo after it (trace_channel_names()).
    if (options_.aov_albedo) return {0, 4};
    return {0};
}

std::vector<FrameAttribute> TraceJob::frame_attributes(int frame, const std::string& colorspace) const {
    using T = FrameAttribute::Type;
    const auto text = [](const char* name, const std::string& value) {
        FrameAttribute a{T::Text, name};
        a.text = value;
        return a;
    };
    const auto integer = [](const char* name, int value) {
        FrameAttribute a{T::Int, name};
        a.integer = value;
        return a;
    };
    FrameAttribute scale{T::Float, "lrp:texture_scale"};
    scale.number = float(texture_scale_);
    FrameAttribute camera{T::Matrix44, "worldToCamera"};
    TraceOptions o = options_;
    o.frame = frame;
    camera_matrix(*mesh_, o, camera.matrix);
    return {text("oiio:ColorSpace", colorspace),
            text("colorspace", colorspace),
            text("lrp:colorspace", colorspace),
            text("lrp:model_id", model_id_),
            integer("lrp:seed", int(seed_)),
            integer("lrp:frame", frame),
            integer("lrp:frames", options_.frames),
            scale,
            text("lrp:trace", fingerprint_),
            text("lrp:engine", "trace (Embree " + std::to_string(RTC_VERSION_MAJOR) + "." +
                                   std::to_string(RTC_VERSION_MINOR) + ", point evaluator)"),
            integer("lrp:skipped_triangles", int(mesh_->skipped_nonfinite + mesh_->skipped_degenerate)),
            text("lrp:normal", "N.X/Y/Z: world space, +Y up, bump included"),
            camera};
}

bool TraceJob::trace_band(int frame, int y0, int rows, std::vector<float>& pixels, TraceStats* stats,
                          const std::atomic<bool>* cancel, const std::function<void(double)>& progress,
                          std::string& error) const {
    TraceOptions o = options_;
    o.frame = frame;
    return trace_frame(*scene_, *texture_, o, y0, y0 + rows, pixels, stats, cancel, progress, error);
}

}  // namespace lrp::trace
