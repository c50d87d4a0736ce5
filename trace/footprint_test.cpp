// SPDX-License-Identifier: BSD-3-Clause
// Where a hit reads the texture and over what: the mappings' reads and the footprints from the
// ray differentials.
#include "trace/footprint.h"

#include <gtest/gtest.h>

#include <cmath>

#include "trace/shapes.h"

namespace lrp::trace {
namespace {

Surface surface_at(V3 p, V3 n) {
    Surface s{};
    store(p, s.p);
    s.n[0] = float(n.x), s.n[1] = float(n.y), s.n[2] = float(n.z);
    s.ng[0] = s.n[0], s.ng[1] = s.n[1], s.ng[2] = s.n[2];
    return s;
}

TEST(TextureReads, UvIsUprightAndScaled) {
    Surface s = surface_at({0, 0, 0}, {0, 0, 1});
    s.uv[0] = 0.25, s.uv[1] = 0.75;
    s.grad_u[0] = 2.0, s.grad_v[1] = 2.0;
    TraceOptions o;
    o.mapping = Mapping::Uv;
    TextureRead r[3];
    ASSERT_EQ(texture_reads(s, o, 8.0, r), 1);
    EXPECT_EQ(r[0].x, 2.0);
    EXPECT_EQ(r[0].y, 2.0);  // 8 (1 - v): y runs down the image as v rises
    EXPECT_EQ(r[0].gx.x, 16.0);
    EXPECT_EQ(r[0].gy.y, -16.0);
}

TEST(TextureReads, TriplanarWeightsSumToOneAndDropTheSmall) {
    TraceOptions o;
    o.mapping = Mapping::Triplanar;
    TextureRead r[3];
    // Facing +Y: the top plane only.
    ASSERT_EQ(texture_reads(surface_at({1, 2, 3}, {0, 1, 0}), o, 1.0, r), 1);
    EXPECT_EQ(r[0].weight, 1.0);
    EXPECT_EQ(r[0].x, 1.0 + 4096.0);  // the top plane's own region of the texture
    // The diagonal: three equal reads; their gradients lie in the tangent plane.
    const V3 n = normalize({1, 1, 1});
    ASSERT_EQ(texture_reads(surface_at({0, 0, 0}, n), o, 1.0, r), 3);
    double total = 0;
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(r[k].weight, 1.0 / 3, 1e-6);
        EXPECT_NEAR(dot(r[k].gx, n), 0.0, 1e-6);
        EXPECT_NEAR(dot(r[k].gy, n), 0.0, 1e-6);
        total += r[k].weight;
    }
    EXPECT_NEAR(total, 1.0, 1e-12);
    // A normal 80 degrees from +Z in the X-Z plane: |n_z|^4 is under 2% of the sum, dropped.
    const double a = 80 * kPi / 180;
    ASSERT_EQ(texture_reads(surface_at({0, 0, 0}, {std::sin(a), 0, std::cos(a)}), o, 1.0, r), 1);
}

TEST(Footprints, APixelOnAFacingPlaneIsThePixelInTextureUnits) {
    // An orthographic camera straight at a plane z = 0: a pixel is 4 / 32 world units, which
    // object mapping at 32 texture units per world unit makes 4 texture units.
    TraceOptions o;
    o.projection = Projection::Orthographic;
    o.width = o.height = 32, o.ortho_height = 4, o.elevation = 0, o.azimuth = 0;
    o.mapping = Mapping::Object;
    const Mesh plane = make_shape(Shape::Plane);
    Camera c = make_camera(plane, o);
    c.position = {0, 0, 10}, c.forward = {0, 0, -1}, c.right = {1, 0, 0}, c.up = {0, 1, 0};
    const Ray ray = camera_ray(c, o, 16, 16, 1.0);
    const V3 p = {ray.o.x, ray.o.y, 0};
    V3 dpdx, dpdy;
    surface_differentials(ray, p, {0, 0, 1}, dpdx, dpdy);
    EXPECT_NEAR(dpdx.x, 4.0 / 32, 1e-12);
    EXPECT_NEAR(dpdy.y, -4.0 / 32, 1e-12);
    TextureRead r[3];
    ASSERT_EQ(texture_reads(surface_at(p, {0, 0, 1}), o, 32.0, r), 1);
    const Footprint f = read_footprint(r[0], dpdx, dpdy);
    const Footprint want = pixel_footprint(4.0, 4.0);
    EXPECT_GT(want.x, 3.0f);
    EXPECT_NEAR(f.x, want.x, 1e-12);
    EXPECT_NEAR(f.y, want.y, 1e-12);
    // A grazing view stretches the footprint along the slope: at 60 degrees, twice as long.
    Ray tilted = ray;
    const double t = 60 * kPi / 180;
    tilted.d = tilted.dx = tilted.dy = {0, -std::sin(t), -std::cos(t)};
    tilted.oy = tilted.o - (4.0 / 32) * V3{0, std::cos(t), -std::sin(t)};  // a pixel across the ray
    const V3 tilted_hit = tilted.o + (tilted.o.z / std::cos(t)) * tilted.d;
    EXPECT_NEAR(tilted_hit.z, 0.0, 1e-12);
    surface_differentials(tilted, tilted_hit, {0, 0, 1}, dpdx, dpdy);
    EXPECT_NEAR(std::sqrt(dot(dpdy, dpdy)), 4.0 / 32 / std::cos(t), 1e-9);
    EXPECT_NEAR(std::sqrt(dot(dpdx, dpdx)), 4.0 / 32, 1e-9);  // across the slope: unchanged
    // A ray along the plane gives no differentials (no footprint), not infinities.
    Ray along = ray;
    along.dx = along.dy = {1, 0, 0};
    surface_differentials(along, p, {0, 0, 1}, dpdx, dpdy);
    EXPECT_EQ(dot(dpdx, dpdx) + dot(dpdy, dpdy), 0.0);
}

}  // namespace
}  // namespace lrp::trace
