// SPDX-License-Identifier: BSD-3-Clause
#include "trace/camera.h"

#include <algorithm>
#include <cmath>

#include "src/core/hash.h"

namespace lrp::trace {

Bounds bounds_of(const Mesh& m) {
    Bounds b;
    b.centre = {0.5 * (double(m.bounds_min[0]) + m.bounds_max[0]), 0.5 * (double(m.bounds_min[1]) + m.bounds_max[1]),
                0.5 * (double(m.bounds_min[2]) + m.bounds_max[2])};
    double r2 = 0;
    for (size_t i = 0; i < m.vertex_count; ++i) {
        const V3 p = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
        r2 = std::max(r2, dot(p - b.centre, p - b.centre));
    }
    b.radius = std::max(std::sqrt(r2), 1e-30);
    return b;
}

Camera make_camera(const Mesh& mesh, const TraceOptions& o) {
    const Bounds b = bounds_of(mesh);
    const double turn = 360.0 * double(o.frame - 1) / double(std::max(o.frames, 1));
    Camera c;
    const double aspect = double(o.width) / o.height;
    c.ortho = o.projection == Projection::Orthographic;
    const double half_v = std::tan(0.5 * o.fov * kPi / 180);
    // Framed: the bounding sphere fits the narrower side of the view, with a margin.
    const double fit = std::min(half_v, half_v * aspect);
    const double distance = o.distance > 0 ? o.distance : 1.05 * b.radius / std::sin(std::atan(fit));
    const V3 back = direction(o.elevation, o.azimuth + turn);
    c.position = b.centre + distance * back;
    c.forward = -1.0 * back;
    const V3 world_up = {0, 1, 0};
    V3 r = cross(c.forward, world_up);
    if (dot(r, r) < 1e-12) {
        // Looking straight down or up: the image's up is the horizontal direction of the view.
        const V3 h = direction(0, o.azimuth + turn);
        r = cross(c.forward, o.elevation > 0 ? -1.0 * h : h);
    }
    c.right = normalize(r);
    c.up = cross(c.right, c.forward);
    if (c.ortho) {
        const double height = o.ortho_height > 0 ? o.ortho_height : 2.2 * b.radius / std::min(1.0, aspect);
        c.half_h = 0.5 * height, c.half_w = c.half_h * aspect;
    } else {
        c.half_h = half_v, c.half_w = half_v * aspect;
    }
    c.light = direction(o.light_elevation, o.light_azimuth + (o.orbit_object ? turn : 0.0));
    return c;
}

Ray camera_ray(const Camera& c, const TraceOptions& opt, double px, double py, double differential) {
    const double sx = 2.0 / opt.width, sy = 2.0 / opt.height;
    const double u = px * sx - 1.0, v = 1.0 - py * sy;
    Ray r;
    if (c.ortho) {
        r.o = c.position + (u * c.half_w) * c.right + (v * c.half_h) * c.up;
        r.d = c.forward;
        r.ox = r.o + (differential * sx * c.half_w) * c.right, r.dx = r.d;
        r.oy = r.o - (differential * sy * c.half_h) * c.up, r.dy = r.d;
    } else {
        r.o = r.ox = r.oy = c.position;
        r.d = c.forward + (u * c.half_w) * c.right + (v * c.half_h) * c.up;
        r.dx = r.d + (differential * sx * c.half_w) * c.right;
        r.dy = r.d - (differential * sy * c.half_h) * c.up;
    }
    return r;
}

double ray_differential_scale(int spp) { return std::max(0.125, 1.0 / std::sqrt(double(spp))); }

double uniform(uint32_t frame, int x, int y, int sample, uint32_t dim) {
    uint32_t h =
        hash_u32(frame * 0x9E3779B9u ^ hash_u32(uint32_t(x) * 0x85EBCA6Bu ^ hash_u32(uint32_t(y) + 0x27D4EB2Fu)));
    h = hash_u32(h ^ hash_u32(uint32_t(sample) * 0xC2B2AE35u + dim));
    return (h >> 8) * (1.0 / 16777216.0);
}

void pixel_sample(uint32_t frame, int px, int py, int k, int spp, double& sx, double& sy) {
    sx = 0.5, sy = 0.5;
    if (spp <= 1) return;
    // The R2 sequence (the plastic number's powers), rotated by the pixel's own numbers.
    sx = uniform(frame, px, py, -1, 0) + 0.7548776662466927 * k,
    sy = uniform(frame, px, py, -1, 1) + 0.5698402909980532 * k;
    sx -= std::floor(sx), sy -= std::floor(sy);
}

}  // namespace lrp::trace
