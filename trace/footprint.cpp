// SPDX-License-Identifier: BSD-3-Clause
#include "trace/footprint.h"

#include <cmath>

namespace lrp::trace {

namespace {

V3 tangential(V3 g, V3 n) { return g - dot(g, n) * n; }

}  // namespace

int texture_reads(const Surface& s, const TraceOptions& o, double scale, TextureRead out[3]) {
    const V3 n = v3(s.n), p = v3(s.p);
    const double S = scale;
    switch (o.mapping) {
        case Mapping::Uv:
            out[0].x = S * s.uv[0], out[0].y = S * (1.0 - s.uv[1]);
            out[0].gx = S * v3(s.grad_u), out[0].gy = -S * v3(s.grad_v);
            return 1;
        case Mapping::Object:
            // x right, y down.
            out[0].x = S * p.x, out[0].y = -S * p.y;
            out[0].gx = tangential({S, 0, 0}, n), out[0].gy = tangential({0, -S, 0}, n);
            return 1;
        case Mapping::Triplanar: {
            // Each projection reads its own region of the texture (offsets), so they do not
            // repeat one another on a box's edges.
            double w[3] = {std::pow(std::fabs(n.x), 4.0), std::pow(std::fabs(n.y), 4.0), std::pow(std::fabs(n.z), 4.0)};
            double total = w[0] + w[1] + w[2];
            for (double& x : w) x = x / total < 0.02 ? 0.0 : x;
            total = w[0] + w[1] + w[2];
            int k = 0;
            for (int axis = 0; axis < 3; ++axis) {
                if (w[axis] == 0.0) continue;
                TextureRead& r = out[k++];
                r.weight = w[axis] / total;
                const double off = 4096.0 * axis;
                if (axis == 0) {
                    r.x = S * p.z + off, r.y = -S * p.y;
                    r.gx = tangential({0, 0, S}, n), r.gy = tangential({0, -S, 0}, n);
                } else if (axis == 1) {
                    r.x = S * p.x + off, r.y = S * p.z;
                    r.gx = tangential({S, 0, 0}, n), r.gy = tangential({0, 0, S}, n);
                } else {
                    r.x = S * p.x, r.y = -S * p.y;
                    r.gx = tangential({S, 0, 0}, n), r.gy = tangential({0, -S, 0}, n);
                }
            }
            return k;
        }
    }
    return 0;
}

void surface_differentials(const Ray& ray, V3 p, V3 ng, V3& dpdx, V3& dpdy) {
    dpdx = dpdy = V3{};
    const double ddx = dot(ng, ray.dx), ddy = dot(ng, ray.dy);
    if (std::fabs(ddx) > 1e-12 && std::fabs(ddy) > 1e-12) {
        dpdx = (ray.ox + (dot(ng, p - ray.ox) / ddx) * ray.dx) - p;
        dpdy = (ray.oy + (dot(ng, p - ray.oy) / ddy) * ray.dy) - p;
    }
}

Footprint read_footprint(const TextureRead& read, V3 dpdx, V3 dpdy) {
    const double xdx = dot(read.gx, dpdx), xdy = dot(read.gx, dpdy);
    const double ydx = dot(read.gy, dpdx), ydy = dot(read.gy, dpdy);
    return pixel_footprint(std::sqrt(xdx * xdx + xdy * xdy), std::sqrt(ydx * ydx + ydy * ydy));
}

}  // namespace lrp::trace
