// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/render_options.h"

#include <cmath>

namespace lrp {

bool layer_option(const std::string& text, Layer& layer, std::string& error) {
    if (parse_layer(text, layer)) return true;
    return error = "--layer \"" + text + "\" is not one of noise, structure, structure+shift, all", false;
}

bool filter_option(const std::string& text, Filter& filter, std::string& error) {
    if (parse_filter(text, filter)) return true;
    return error = "--filter \"" + text + "\" is not box or none", false;
}

bool turbulence_option(double sigma, std::string& error) {
    if (std::isfinite(sigma) && valid_turbulence(sigma)) return true;
    return error = "--turbulence must be a finite number in 0..1e6", false;
}

// The command's parser refuses these before (its own messages); a host passes numbers.
bool seed_option(long long seed, std::string& error, bool model_default) {
    if ((model_default && seed == -1) || valid_seed(seed)) return true;
    return error = "--seed must be in 0.." + std::to_string(kMaxSeed) + (model_default ? " (or -1: the model's)" : ""),
           false;
}

bool threads_option(long long threads, std::string& error) {
    if (threads >= 0 && threads <= kMaxThreads) return true;
    return error = "--threads must be in 0.." + std::to_string(kMaxThreads) + " (0: all cores)", false;
}

bool view_request(const RenderOptions& o, ViewRequest& r, std::string& error) {
    if (!parse_size(o.size, r.width, r.height)) return error = "--size \"" + o.size + "\" is not WxH", false;
    if (r.width < 1 || r.height < 1) return error = "--size " + o.size + " has a zero side", false;
    if (!valid_side(r.width) || !valid_side(r.height))
        return error = "--size " + o.size + " is too large (each side at most " + std::to_string(kMaxSide) + ")", false;
    if (!parse_pair(o.origin, r.origin_x, r.origin_y))
        return error = "--origin \"" + o.origin + "\" is not X,Y (two finite numbers)", false;
    if (!valid_scale(o.scale) || !std::isfinite(o.scale)) return error = "--scale must be a finite number > 0", false;
    r.scale = o.scale;
    if (!within_reach(r)) return error = "--origin/--scale reach texture coordinates beyond 1e9", false;
    if (!layer_option(o.layer, r.layer, error) || !turbulence_option(o.turbulence, error)) return false;
    r.turbulence = o.turbulence;
    if (!filter_option(o.filter, r.filter, error) || !seed_option(o.seed, error) || !threads_option(o.threads, error))
        return false;
    r.seed = o.seed;
    return true;
}

bool aov_request(const RenderOptions& o, AovRequest& aov, std::string& error) {
    for (const std::string& name : o.aovs) {
        if (name == "height")
            aov.height = true;
        else if (name == "gradient")
            aov.gradient = true;
        else if (name == "normal")
            aov.normal = true;
        else
            return error = "--aov \"" + name + "\" is not one of height, gradient, normal", false;
    }
    if (!std::isfinite(o.bump_scale) || !(o.bump_scale > 0) || o.bump_scale > kMaxBumpScale)
        return error = "--bump-scale must be a finite number in (0, 1e6]", false;
    aov.bump_scale = o.bump_scale;
    return true;
}

void set_aov_planes(View& view, const AovRequest& aov) {
    view.aovs.height = aov.height;
    view.aovs.gradient = aov.gradient || aov.normal;
}

View make_render_view(const Model& model, const ViewRequest& request, const AovRequest& aov) {
    View view = make_view(model, request);
    set_aov_planes(view, aov);
    return view;
}

bool channel_names(const Model& model, const AovRequest& aov, std::vector<std::string>& names, std::string& error) {
    names = model.output_names();
    const size_t colours = names.size();
    if (aov.height) names.push_back("height");
    if (aov.gradient) names.insert(names.end(), {"gradient.X", "gradient.Y"});
    if (aov.normal) names.insert(names.end(), {"N.X", "N.Y", "N.Z"});
    for (size_t i = colours; i < names.size(); ++i)
        for (size_t c = 0; c < colours; ++c)
            if (names[c] == names[i])
                return error = "--aov: the model has a channel named \"" + names[c] + "\" already", false;
    return true;
}

void compose(const Model& model, const View& view, const AovRequest& aov, const float* in, size_t count,
             int out_channels, float* out) {
    const int in_channels = int(view_channels(model, view)), colours = int(model.output_channels());
    const int gradient_at = colours + (view.aovs.height ? 1 : 0);
    for (size_t i = 0; i < count; ++i) {
        const float* p = &in[i * in_channels];
        float* o = &out[i * out_channels];
        for (int c = 0; c < gradient_at; ++c) *o++ = p[c];
        if (aov.gradient) *o++ = p[gradient_at], *o++ = p[gradient_at + 1];
        if (aov.normal) {
            const double nx = -aov.bump_scale * p[gradient_at], ny = aov.bump_scale * p[gradient_at + 1];
            const double inv = 1.0 / std::sqrt(nx * nx + ny * ny + 1.0);
            *o++ = float(nx * inv), *o++ = float(ny * inv), *o++ = float(inv);
        }
    }
}

}  // namespace lrp
