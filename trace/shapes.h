// SPDX-License-Identifier: BSD-3-Clause
// The built-in shapes of `lrpnoise trace --shape`: triangle meshes with analytic normals and UVs
// in [0, 1]^2, centred on the origin, +Y up, so a texture can be looked at with no mesh file.
#pragma once

#include <string>

#include "trace/mesh.h"

namespace lrp::trace {

enum class Shape { Sphere, Torus, Box, Plane };

// "sphere", "torus", "box", "plane"; false for anything else.
bool parse_shape(const std::string& name, Shape& shape);

// sphere: radius 1, u = longitude around +Y (seam at -Z), v = 0 at the south pole, 1 at the north.
// torus: about +Y, major radius 1, minor 0.35; u around +Y, v around the tube.
// box: [-1, 1]^3, each face's UVs [0, 1]^2, upright as seen from outside (v up +Y on the sides).
// plane: [-1, 1]^2 in XZ at y = 0, normal +Y, u = (x + 1) / 2, v = (1 - z) / 2 (seen from above
//   with -Z at the top, u runs right and v up).
// `detail` scales the tessellation (1: the default, fine enough that the facets do not show at
// 4K on the sphere with smooth normals; clamped to 1..8).
Mesh make_shape(Shape shape, int detail = 1);

}  // namespace lrp::trace
