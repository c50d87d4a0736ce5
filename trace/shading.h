// SPDX-License-Identifier: BSD-3-Clause
// Shading of `lrpnoise trace` (scene-linear; radiance per unit irradiance of the key light):
// the environment, the materials' BRDFs, the light directions a sample traces its shadow rays
// along, and the bump (eq. M21's gradient through the mapping).
#pragma once

#include <lrp/engine.h>

#include "trace/footprint.h"
#include "trace/trace_options.h"
#include "trace/vec3.h"

namespace lrp::trace {

// The environment's radiance towards -w (w unit): constant, or a sky from a warm horizon to a
// blue zenith over a dim neutral ground.
Rgb environment(const TraceOptions& o, V3 w);

// BRDF value f(wo, wi) for unit n, wo, wi (cosines excluded): Lambert, or a dielectric coat over
// the albedo (GGX with the height-correlated Smith visibility, Schlick's Fresnel at F0 = 0.04, the
// diffuse scaled by 1 - F), which falls back to Lambert where the bump turns n from wo or wi.
Rgb brdf(const TraceOptions& o, Rgb albedo, V3 n, V3 wo, V3 wi);

// The key light: a cone of o.light_angle degrees about `direction` (unit, towards the light).
struct KeyLight {
    V3 direction, t, b;  // its axis and the frame about it
    double cos_max = 1;  // the cosine of the cone's half angle
};
KeyLight key_light(V3 direction, const TraceOptions& o);

// A direction in the key light's cone, uniform in solid angle, from two uniform numbers.
V3 light_sample(const KeyLight& light, double u1, double u2);

// A direction about unit n, cosine-weighted, from two uniform numbers.
V3 cosine_sample(V3 n, double u1, double u2);

// One read's share of the bump's surface gradient (world units): the height's texture gradient
// (dx, dy) through the read's mapping, scaled by the world length of a texture unit (Mikkelsen's
// surface gradient) and by the read's weight; false where the mapping is degenerate there.
bool bump_gradient(const TextureRead& read, const HeightSample& h, V3& term);

}  // namespace lrp::trace
