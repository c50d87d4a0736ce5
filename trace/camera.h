// SPDX-License-Identifier: BSD-3-Clause
// Cameras and samples of `lrpnoise trace`: the camera framed on the mesh's bounding sphere (or
// placed by the options), the turntable's turn, the rays through image positions with their
// differentials, the samples in a pixel and the random numbers of a sample, each a pure function
// of (frame, pixel, sample, dimension).
#pragma once

#include <cstdint>

#include "trace/mesh.h"
#include "trace/trace_options.h"
#include "trace/vec3.h"

namespace lrp::trace {

struct Camera {
    V3 position, forward, right, up;
    double half_w = 0, half_h = 0;  // tan of the half angles, or half sizes (orthographic)
    bool ortho = false;
    V3 light;  // towards the key light
};

// The mesh's bounding sphere: about the box's centre, through the farthest vertex (a sphere
// frames as a sphere, not as its box's corners).
struct Bounds {
    V3 centre;
    double radius = 1;
};
Bounds bounds_of(const Mesh& mesh);

// The camera of frame o.frame of o.frames: at o.distance from the bounds' centre (0: the sphere
// fits the narrower side of the view with a 5% margin), at o.elevation and o.azimuth plus the
// turn 360 (frame - 1) / frames; the key light turns with it when o.orbit_object.
Camera make_camera(const Mesh& mesh, const TraceOptions& o);

// The ray through image position (px, py) (pixels, y down), and its offsets for `differential`
// pixels right and down (ray differentials): origin o, direction d (not normalised: the
// differentials are the directions' differences).
struct Ray {
    V3 o, d, ox, dx, oy, dy;
};
Ray camera_ray(const Camera& c, const TraceOptions& o, double px, double py, double differential);

// The scale of the differentials (pbrt-v4's): a sample of spp filters 1 / sqrt(spp) of a pixel,
// at least 1/8.
double ray_differential_scale(int spp);

// A uniform number in [0, 1) on 24 bits for (frame, pixel, sample, dimension); sample -1 is the
// pixel's own (its rotation of the sample pattern).
double uniform(uint32_t frame, int x, int y, int sample, uint32_t dim);

// Sample k of spp in pixel (px, py), in [0, 1)^2 within it: the centre at 1 spp, else the R2
// sequence rotated per pixel (by the pixel's own uniform numbers).
void pixel_sample(uint32_t frame, int px, int py, int k, int spp, double& sx, double& sy);

}  // namespace lrp::trace
