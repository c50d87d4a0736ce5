// SPDX-License-Identifier: BSD-3-Clause
// The GPU engine's compute shader (docs/glsl.md): lrp_eval() of glsl/lrp.glsl at each pixel of a
// block of a view, or at each point of a list, into an array of floats laid out as the CPU
// engines write a block (view_channels() floats per pixel: the output channels, then the height
// and its gradient when asked). glsl/CMakeLists.txt pastes lrp.glsl where it is included.
#version 430

layout(local_size_x = 8, local_size_y = 8) in;

#include "lrp.glsl"

layout(std430, binding = 2) writeonly buffer LrpOut {
    float lrp_out[];
};
layout(std430, binding = 3) readonly buffer LrpPoints {
    vec4 lrp_points[];  // points mode: per point x and y as two floats each (x hi, x lo, y hi, y lo)
};

uniform vec4 lrp_origin;  // View::origin_x, origin_y: texture position of the view's pixel grid (x hi, x lo, y hi, y lo)
uniform vec4 lrp_scale;   // View::scale_x, scale_y, the same way
uniform ivec2 lrp_first;   // the block's first pixel (x0, y0), or (0, 0)
uniform ivec2 lrp_size;    // the block's size; points mode: (count, 1)
uniform int lrp_aovs;      // bit 0: height, bit 1: gradient
uniform int lrp_points_mode;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= lrp_size.x || p.y >= lrp_size.y) return;
    vec2 x, y;
    if (lrp_points_mode != 0) {
        x = lrp_points[p.x].xy;
        y = lrp_points[p.x].zw;
    } else {
        // pixel_to_texture: origin + (i + 1/2) scale, in two floats (i + 1/2 is exact below 2^23).
        x = lrp_add(lrp_origin.xy, lrp_mul(lrp_scale.xy, float(lrp_first.x + p.x) + 0.5));
        y = lrp_add(lrp_origin.zw, lrp_mul(lrp_scale.zw, float(lrp_first.y + p.y) + 0.5));
    }
    bool grad = (lrp_aovs & 2) != 0;
    float height;
    vec2 gradient;
    vec4 v = lrp_eval(x, y, grad, height, gradient);
    uint n = lrp_outputs + ((lrp_aovs & 1) != 0 ? 1u : 0u) + (grad ? 2u : 0u);
    uint at = (uint(p.y) * uint(lrp_size.x) + uint(p.x)) * n;
    for (uint c = 0u; c < lrp_outputs; ++c) lrp_out[at + c] = v[c];
    at += lrp_outputs;
    if ((lrp_aovs & 1) != 0) lrp_out[at++] = height;
    if (grad) {
        lrp_out[at] = gradient.x;
        lrp_out[at + 1u] = gradient.y;
    }
}
