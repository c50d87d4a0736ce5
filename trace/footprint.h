// SPDX-License-Identifier: BSD-3-Clause
// Where a hit reads the texture and over what (docs/trace.md, "Footprints"): the mapping's
// planar reads (up to three, triplanar), each a texture position with the surface gradients of
// its coordinates, and the pixel's footprint there from the ray differentials (pbrt-v4's
// offset rays against the tangent plane), the filter width of eqs. M17-M20.
#pragma once

#include <lrp/evaluate.h>

#include "trace/camera.h"
#include "trace/scene.h"
#include "trace/trace_options.h"
#include "trace/vec3.h"

namespace lrp::trace {

struct TextureRead {
    double x = 0, y = 0;
    V3 gx, gy;  // world-space surface gradients of x and y (texture units per world unit)
    double weight = 1;
};

// The reads of surface point s under o.mapping at `scale` texture units per UV or object unit,
// into out (at most 3); their count. uv: one read, x along u, y down the image as v rises;
// object: planar along the object's Z; triplanar: the three axis planes blended by |n_axis|^4,
// weights under 2% dropped, each plane in its own region of the texture.
int texture_reads(const Surface& s, const TraceOptions& o, double scale, TextureRead out[3]);

// The world-space offsets of the surface point p (geometric normal ng) for a pixel right and a
// pixel down: the ray's offset rays against the tangent plane at p; zero where an offset ray
// runs along the plane.
void surface_differentials(const Ray& ray, V3 p, V3 ng, V3& dpdx, V3& dpdy);

// The footprint of one read: the pixel's parallelogram in texture space, per axis the box of its
// variance (M20 then subtracts the example's own pixel).
Footprint read_footprint(const TextureRead& read, V3 dpdx, V3 dpdy);

}  // namespace lrp::trace
