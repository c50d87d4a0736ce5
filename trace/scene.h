// SPDX-License-Identifier: BSD-3-Clause
// The Embree scene of `lrpnoise trace`: one device, one scene, one triangle geometry whose
// vertex attributes carry the normals (slot 0) and UVs (slot 1), read back with rtcInterpolate.
// Hits are refined in double precision (surface()): barycentrics and UVs in double, so texture
// coordinates are exact to far below a texel whatever float error the traversal had (a UV of
// 1 at 1024 texture units per UV in float is 6e-5 units off); normals through rtcInterpolate.
#pragma once

#include <embree3/rtcore.h>

#include <string>
#include <vector>

#include "trace/mesh.h"

namespace lrp::trace {

// What the shading needs of a hit, in world space.
struct Surface {
    double p[3];   // position
    float ng[3];   // geometric normal (unit, facing the ray's origin)
    float n[3];    // shading normal (unit, interpolated, on ng's side)
    double uv[2];  // interpolated UVs (0 without)
    // Surface gradients of u and v (world units^-1; in the triangle's plane, then projected
    // onto the shading tangent plane): d u = grad_u . dp for dp in the surface.
    double grad_u[3], grad_v[3];
};

class Scene {
  public:
    Scene() = default;
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    // Builds the BVH of `mesh`, which must outlive the scene. False with a one-line `error`
    // from Embree.
    bool build(const Mesh& mesh, std::string& error);

    RTCScene handle() const { return scene_; }
    const Mesh& mesh() const { return *mesh_; }

    // The surface at a hit of primitive `prim` by the ray o + t d (double precision: the
    // triangle's plane intersected again, barycentrics solved exactly).
    Surface surface(unsigned prim, const double o[3], const double d[3]) const;

  private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    RTCGeometry geometry_ = nullptr;
    const Mesh* mesh_ = nullptr;
    std::vector<float> uv_padded_;
};

// Flush-to-zero and denormals-are-zero on the calling thread for its lifetime (Embree's
// requirement in every thread that traces), restoring the caller's MXCSR after.
class DenormalsOff {
  public:
    DenormalsOff();
    ~DenormalsOff();

  private:
    unsigned saved_;
};

}  // namespace lrp::trace
