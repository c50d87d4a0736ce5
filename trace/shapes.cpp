// SPDX-License-Identifier: BSD-3-Clause
#include "trace/shapes.h"

#include <algorithm>
#include <cmath>

namespace lrp::trace {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Vertices and triangles, counter-clockwise seen from outside. Every shape is parametrised so
// that cross(dp/du, dp/dv) points outward: a quad counter-clockwise in (u, v) is then
// counter-clockwise seen from outside too, and the texture is not mirrored.
struct Builder {
    Mesh mesh;
    uint32_t vertex(double x, double y, double z, double nx, double ny, double nz, float u, float v) {
        mesh.positions.insert(mesh.positions.end(), {float(x), float(y), float(z)});
        mesh.normals.insert(mesh.normals.end(), {float(nx), float(ny), float(nz)});
        mesh.uvs.insert(mesh.uvs.end(), {u, v});
        return uint32_t(mesh.positions.size() / 3 - 1);
    }
    void triangle(uint32_t a, uint32_t b, uint32_t c) { mesh.indices.insert(mesh.indices.end(), {a, b, c}); }
    // Grid vertices first + i + j * row, i along u and j along v.
    void quads(uint32_t first, uint32_t row, uint32_t nu, uint32_t nv) {
        for (uint32_t j = 0; j < nv; ++j)
            for (uint32_t i = 0; i < nu; ++i) {
                const uint32_t a = first + i + j * row, b = a + 1, c = b + row, d = a + row;
                triangle(a, b, c);
                triangle(a, c, d);
            }
    }
};

// Longitude u around +Y: seam at -Z, then -X, +Z, +X, so that seen from outside with +Y up u
// runs to the right. Step i of n; the seam's second copy (i == n) gets exactly the first's
// position, so there is no crack.
void around(uint32_t i, uint32_t n, double& x, double& z) {
    const double a = 2 * kPi * (i % n) / n;
    x = -std::sin(a);
    z = -std::cos(a);
}

// Rings of nu + 1 vertices (the seam twice, at u = 0 and 1) between the poles. Each pole has one
// vertex per segment, at the segment's middle u: the cap triangles keep unsheared UVs and none
// is degenerate.
void sphere(Builder& b, uint32_t nu, uint32_t nv) {
    const uint32_t south = 0, rings = nu, north = rings + (nv - 1) * (nu + 1);
    for (uint32_t i = 0; i < nu; ++i) b.vertex(0, -1, 0, 0, -1, 0, float((i + 0.5) / nu), 0.0f);
    for (uint32_t j = 1; j < nv; ++j) {
        const double theta = kPi * j / nv, y = -std::cos(theta), r = std::sin(theta);
        for (uint32_t i = 0; i <= nu; ++i) {
            double x, z;
            around(i, nu, x, z);
            b.vertex(r * x, y, r * z, r * x, y, r * z, float(double(i) / nu), float(double(j) / nv));
        }
    }
    for (uint32_t i = 0; i < nu; ++i) b.vertex(0, 1, 0, 0, 1, 0, float((i + 0.5) / nu), 1.0f);
    for (uint32_t i = 0; i < nu; ++i) {
        b.triangle(south + i, rings + i + 1, rings + i);
        const uint32_t top = rings + (nv - 2) * (nu + 1) + i;
        b.triangle(top, top + 1, north + i);
    }
    b.quads(rings, nu + 1, nu, nv - 2);
}

// Tube angle beta = pi + 2 pi v: v = 0 on the inner equator, where the seam is least seen,
// increasing upward on the outside.
void torus(Builder& b, uint32_t nu, uint32_t nv) {
    constexpr double R = 1.0, r = 0.35;
    for (uint32_t j = 0; j <= nv; ++j) {
        const double beta = kPi + 2 * kPi * (j % nv) / nv, c = std::cos(beta), s = std::sin(beta);
        for (uint32_t i = 0; i <= nu; ++i) {
            double x, z;
            around(i, nu, x, z);
            b.vertex((R + r * c) * x, r * s, (R + r * c) * z, c * x, s, c * z, float(double(i) / nu),
                     float(double(j) / nv));
        }
    }
    b.quads(0, nu + 1, nu, nv);
}

// Six faces of four vertices, u x v = n on each: upright on the sides (v along +Y); the top as
// the plane (v along -Z), the bottom with v along +Z.
void box(Builder& b) {
    struct Face {
        int n[3], u[3], v[3];
    };
    static const Face faces[6] = {
        {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},
        {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}}, {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
    };
    for (const Face& f : faces) {
        const uint32_t first = uint32_t(b.mesh.positions.size() / 3);
        for (int t = 0; t < 2; ++t)
            for (int s = 0; s < 2; ++s) {
                double p[3];
                for (int c = 0; c < 3; ++c) p[c] = f.n[c] + (2 * s - 1) * f.u[c] + (2 * t - 1) * f.v[c];
                b.vertex(p[0], p[1], p[2], f.n[0], f.n[1], f.n[2], float(s), float(t));
            }
        b.quads(first, 2, 1, 1);
    }
}

// A k x k grid. The UVs are computed in float from the float coordinates, so that
// uv = ((x + 1) / 2, (1 - z) / 2) holds exactly at every vertex; the corners are exactly +-1.
void plane(Builder& b, uint32_t k) {
    for (uint32_t j = 0; j <= k; ++j)
        for (uint32_t i = 0; i <= k; ++i) {
            const float x = float(-1.0 + 2.0 * i / k), z = float(1.0 - 2.0 * j / k);
            b.vertex(x, 0, z, 0, 1, 0, (x + 1.0f) / 2.0f, (1.0f - z) / 2.0f);
        }
    b.quads(0, k + 1, k, k);
}

}  // namespace

bool parse_shape(const std::string& name, Shape& shape) {
    static const std::pair<const char*, Shape> names[] = {
        {"sphere", Shape::Sphere}, {"torus", Shape::Torus}, {"box", Shape::Box}, {"plane", Shape::Plane}};
    for (const auto& [text, value] : names)
        if (name == text) return shape = value, true;
    return false;
}

Mesh make_shape(Shape shape, int detail) {
    // Clamped to 1..8: at 8 the sphere has 2M vertices (about 110 MB), enough for any close-up.
    const uint32_t d = uint32_t(std::clamp(detail, 1, 8));
    Builder b;
    switch (shape) {
        case Shape::Sphere: sphere(b, 256 * d, 128 * d); break;
        case Shape::Torus: torus(b, 256 * d, 128 * d); break;
        case Shape::Box: box(b); break;
        case Shape::Plane: plane(b, 2 * d); break;
    }
    std::string error;
    finish_mesh(b.mesh, error);  // cannot fail: no shape has a bad triangle
    return std::move(b.mesh);
}

}  // namespace lrp::trace
