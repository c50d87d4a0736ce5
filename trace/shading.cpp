// SPDX-License-Identifier: BSD-3-Clause
#include "trace/shading.h"

#include <algorithm>
#include <cmath>

namespace lrp::trace {

Rgb environment(const TraceOptions& o, V3 w) {
    const double k = o.environment_intensity;
    if (o.environment == Environment::Constant) return {k, k, k};
    if (w.y < 0) return k * Rgb{0.22, 0.2, 0.18};
    const double t = std::sqrt(w.y);
    return k * Rgb{1.0 + t * (0.32 - 1.0), 0.97 + t * (0.5 - 0.97), 0.92 + t * (1.0 - 0.92)};
}

Rgb brdf(const TraceOptions& o, Rgb albedo, V3 n, V3 wo, V3 wi) {
    if (o.material == Material::Lambert) return (1.0 / kPi) * albedo;
    // Where the bump tilts the normal away from the viewer the coat is not seen (its Smith
    // term would divide by a vanishing cosine: fireflies on the silhouette).
    if (dot(n, wo) <= 1e-4 || dot(n, wi) <= 0) return (1.0 / kPi) * albedo;
    const double nl = std::max(dot(n, wi), 1e-8), nv = std::max(dot(n, wo), 1e-8);
    const V3 h = normalize(wo + wi);
    const double nh = std::max(dot(n, h), 0.0), vh = std::max(dot(wo, h), 0.0);
    const double a = std::max(o.roughness * o.roughness, 1e-4), a2 = a * a;
    const double dd = nh * nh * (a2 - 1.0) + 1.0;
    const double D = a2 / (kPi * dd * dd);
    const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
    const double F = 0.04 + 0.96 * std::pow(1.0 - vh, 5.0);
    const double spec = D * vis * F;
    return Rgb{spec, spec, spec} + ((1.0 - F) / kPi) * albedo;
}

KeyLight key_light(V3 direction, const TraceOptions& o) {
    KeyLight k;
    k.direction = direction;
    frame_of(direction, k.t, k.b);
    k.cos_max = std::cos(0.5 * o.light_angle * kPi / 180);
    return k;
}

V3 light_sample(const KeyLight& light, double u1, double u2) {
    const double ct = 1.0 - u1 * (1.0 - light.cos_max), st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    return normalize(ct * light.direction + (st * std::cos(2 * kPi * u2)) * light.t +
                     (st * std::sin(2 * kPi * u2)) * light.b);
}

V3 cosine_sample(V3 n, double u1, double u2) {
    V3 t, b;
    frame_of(n, t, b);
    const double rr = std::sqrt(u1), phi = 2 * kPi * u2;
    return normalize((rr * std::cos(phi)) * t + (rr * std::sin(phi)) * b + std::sqrt(std::max(0.0, 1.0 - u1)) * n);
}

bool bump_gradient(const TextureRead& read, const HeightSample& h, V3& term) {
    const double area = std::sqrt(dot(cross(read.gx, read.gy), cross(read.gx, read.gy)));
    if (!(area > 0)) return false;
    term = (read.weight / std::sqrt(area)) * (double(h.dx) * read.gx + double(h.dy) * read.gy);
    return true;
}

}  // namespace lrp::trace
