// SPDX-License-Identifier: BSD-3-Clause
// A render's options as `lrpnoise render` and the Python binding's Model.render() take them
// (and the parts that `lrpnoise bench` and Model.sample() share): checked in one place, with the
// one-line messages the command prints (they name the command's options; the binding's keyword
// arguments have the same names), and turned into the evaluator's View, the image's channels
// and its AOV planes. The size and origin come as text, in the spellings of view_text.h, so
// that both callers accept exactly the same values.
#pragma once

#include <string>
#include <vector>

#include <lrp/evaluate.h>

#include "src/io/view_spec.h"

namespace lrp {

constexpr int kMaxThreads = 1024;
constexpr double kMaxBumpScale = 1.0e6;

struct RenderOptions {
    std::string size;               // "WxH"
    std::string origin = "0,0";     // "X,Y", texture units
    double scale = 1.0;             // texture units per pixel
    long long seed = -1;            // -1: the model's default seed
    std::string layer = "all";      // noise | structure | structure+shift | all
    double turbulence = 0;          // sigma, texture units
    std::string filter = "box";     // box | none
    std::vector<std::string> aovs;  // height, gradient, normal
    double bump_scale = 1.0;        // height units per texture unit, for the normal
    int threads = 0;                // 0: all cores
};

// The extra planes asked for with --aov.
struct AovRequest {
    bool height = false, gradient = false, normal = false;
    double bump_scale = 1;
};

// The single options, each false with its message ("--layer \"x\" is not one of ...").
bool layer_option(const std::string& text, Layer& layer, std::string& error);
bool filter_option(const std::string& text, Filter& filter, std::string& error);
bool turbulence_option(double sigma, std::string& error);
// A seed in 0..4294967295, or -1 for the model's where `model_default` (a render's seed; not the
// one an analysis stores).
bool seed_option(long long seed, std::string& error, bool model_default = true);
bool threads_option(long long threads, std::string& error);

// The view of `options` (size, origin, scale, reach, layer, turbulence, filter, seed, threads,
// in this order), checked: false with the message naming the first option at fault.
bool view_request(const RenderOptions& options, ViewRequest& request, std::string& error);
// The AOVs of `options` and the normal's bump scale, checked.
bool aov_request(const RenderOptions& options, AovRequest& aov, std::string& error);

// The planes `aov` needs of the engine (the normal is made from the gradient), set in `view`.
void set_aov_planes(View& view, const AovRequest& aov);
// The evaluator's view of `request` with those planes.
View make_render_view(const Model& model, const ViewRequest& request, const AovRequest& aov);

// The image's channels: the model's, then the AOVs asked for. False when an AOV's name is also
// one of the model's channels (a grey model's channel may be called "height").
bool channel_names(const Model& model, const AovRequest& aov, std::vector<std::string>& names, std::string& error);

// True when the engine's planes (render_fast of make_render_view's view) are the image's
// channels as they are: compose() is needed only for the normal.
inline bool planes_are_channels(const AovRequest& aov) { return !aov.normal; }

// `count` pixels of the engine's output (`in`: colours, height?, gradient?) into the image's
// `out_channels` channels (`out`, count * out_channels floats): colours, height?, gradient?,
// normal?, the normal derived from the gradient (OpenGL tangent space, +Y up the image; the
// texture's y runs down the rows): N = normalize(-S dh/dx, S dh/dy, 1).
void compose(const Model& model, const View& view, const AovRequest& aov, const float* in, size_t count,
             int out_channels, float* out);

}  // namespace lrp
