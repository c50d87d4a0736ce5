// SPDX-License-Identifier: BSD-3-Clause
// The camera and samples of `lrpnoise trace`: framing, the turntable's turn, the rays and their
// differentials, the samples in a pixel and the random numbers.
#include "trace/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "trace/shapes.h"

namespace lrp::trace {
namespace {

double angle_between(V3 a, V3 b) { return std::acos(std::clamp(dot(normalize(a), normalize(b)), -1.0, 1.0)); }

TEST(Camera, FramesTheBoundingSphereAndIsOrthonormal) {
    const Mesh sphere = make_shape(Shape::Sphere);
    const Bounds b = bounds_of(sphere);
    EXPECT_NEAR(b.radius, 1.0, 1e-6);
    TraceOptions o;
    o.width = 200, o.height = 100;  // the narrower side is the height
    const Camera c = make_camera(sphere, o);
    for (V3 v : {c.forward, c.right, c.up}) EXPECT_NEAR(dot(v, v), 1.0, 1e-12);
    EXPECT_NEAR(dot(c.forward, c.right), 0.0, 1e-12);
    EXPECT_NEAR(dot(c.forward, c.up), 0.0, 1e-12);
    EXPECT_GT(c.up.y, 0.0);  // upright
    // The centre ray points at the sphere's centre; the sphere's silhouette is 1/1.05 of the
    // vertical half angle from it.
    const Ray centre = camera_ray(c, o, 100, 50, 1.0);
    EXPECT_NEAR(angle_between(centre.d, b.centre - c.position), 0.0, 1e-9);
    const double distance = std::sqrt(dot(b.centre - c.position, b.centre - c.position));
    const double half_v = std::atan(std::tan(0.5 * o.fov * kPi / 180));
    EXPECT_NEAR(std::asin(b.radius / distance), std::asin(std::sin(half_v) / 1.05), 1e-9);
    // The top edge's ray is the vertical half angle above the axis.
    EXPECT_NEAR(angle_between(camera_ray(c, o, 100, 0, 1.0).d, c.forward), half_v, 1e-9);
}

TEST(Camera, TheTurntableTurnsAboutTheVertical) {
    const Mesh box = make_shape(Shape::Box);
    TraceOptions o;
    o.frames = 4;
    const Camera first = make_camera(box, o);
    o.frame = 2;
    const Camera second = make_camera(box, o);
    const V3 centre = bounds_of(box).centre;
    const V3 a = first.position - centre, b = second.position - centre;
    EXPECT_NEAR(a.y, b.y, 1e-9);  // same height
    EXPECT_NEAR(dot(a, a), dot(b, b), 1e-9);
    // A quarter turn: azimuth + 90 degrees (az 0 is +Z, 90 is +X).
    const double turn = std::atan2(b.x, b.z) - std::atan2(a.x, a.z);
    EXPECT_NEAR(std::remainder(turn, 2 * kPi), kPi / 2, 1e-9);
    // The key light turns with the object unless it stays.
    const double light_turn = std::atan2(second.light.x, second.light.z) - std::atan2(first.light.x, first.light.z);
    EXPECT_NEAR(std::remainder(light_turn, 2 * kPi), kPi / 2, 1e-9);
    EXPECT_NEAR(second.light.y, first.light.y, 1e-12);
    o.orbit_object = false;
    EXPECT_NEAR(angle_between(make_camera(box, o).light, first.light), 0.0, 1e-12);
}

TEST(Camera, OrthographicRaysAreParallelAndTheirDifferentialsAPixelApart) {
    const Mesh plane = make_shape(Shape::Plane);
    TraceOptions o;
    o.projection = Projection::Orthographic;
    o.width = 64, o.height = 32, o.ortho_height = 4;
    const Camera c = make_camera(plane, o);
    const Ray a = camera_ray(c, o, 3.5, 7.5, 0.5), b = camera_ray(c, o, 40.25, 20.5, 0.5);
    EXPECT_NEAR(angle_between(a.d, b.d), 0.0, 1e-12);
    // A pixel is ortho_height / height world units; the offsets are `differential` of one.
    const V3 dx = a.ox - a.o, dy = a.oy - a.o;
    EXPECT_NEAR(std::sqrt(dot(dx, dx)), 0.5 * 4.0 / 32, 1e-12);
    EXPECT_NEAR(std::sqrt(dot(dy, dy)), 0.5 * 4.0 / 32, 1e-12);
    EXPECT_NEAR(dot(dx, c.right), 0.5 * 4.0 / 32, 1e-12);  // right, and down the image
    EXPECT_NEAR(dot(dy, c.up), -0.5 * 4.0 / 32, 1e-12);
}

TEST(Samples, PixelCentreAtOneSampleElseDistinctInThePixel) {
    double sx, sy;
    pixel_sample(1, 5, 6, 0, 1, sx, sy);
    EXPECT_EQ(sx, 0.5);
    EXPECT_EQ(sy, 0.5);
    std::set<std::pair<double, double>> seen;
    int cells[4][4] = {};
    for (int k = 0; k < 64; ++k) {
        pixel_sample(1, 5, 6, k, 64, sx, sy);
        EXPECT_GE(sx, 0.0);
        EXPECT_LT(sx, 1.0);
        EXPECT_GE(sy, 0.0);
        EXPECT_LT(sy, 1.0);
        seen.insert({sx, sy});
        ++cells[int(sy * 4)][int(sx * 4)];
    }
    EXPECT_EQ(seen.size(), 64u);
    // Stratified as a low-discrepancy set is: each quarter by quarter of the pixel holds 4 of
    // the 64 samples, give or take 2 (independent uniform samples leave some with 0 or 9).
    for (const auto& row : cells)
        for (int n : row) {
            EXPECT_GE(n, 2);
            EXPECT_LE(n, 6);
        }
    // The pattern is rotated per pixel, and the same for the same pixel and frame.
    double ax, ay, bx, by;
    pixel_sample(1, 5, 6, 3, 64, ax, ay), pixel_sample(1, 6, 6, 3, 64, bx, by);
    EXPECT_NE(ax, bx);
    pixel_sample(1, 5, 6, 3, 64, bx, by);
    EXPECT_EQ(ax, bx);
    EXPECT_EQ(ray_differential_scale(1), 1.0);
    EXPECT_EQ(ray_differential_scale(16), 0.25);
    EXPECT_EQ(ray_differential_scale(4096), 0.125);
}

TEST(Samples, UniformNumbersAreUniformAndIndependentOfTheirOrder) {
    double mean = 0, low = 1, high = 0;
    int below_tenth = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
        const double u = uniform(3, i % 100, i / 100, i % 7, uint32_t(i % 5));
        mean += u / n, low = std::min(low, u), high = std::max(high, u);
        below_tenth += u < 0.1;
    }
    EXPECT_NEAR(mean, 0.5, 0.01);
    EXPECT_GE(low, 0.0);
    EXPECT_LT(high, 1.0);
    EXPECT_NEAR(below_tenth / double(n), 0.1, 0.01);
    // Each argument changes the number.
    const double u = uniform(1, 2, 3, 4, 5);
    for (double v : {uniform(2, 2, 3, 4, 5), uniform(1, 3, 3, 4, 5), uniform(1, 2, 4, 4, 5), uniform(1, 2, 3, 5, 5),
                     uniform(1, 2, 3, 4, 6)})
        EXPECT_NE(u, v);
}

}  // namespace
}  // namespace lrp::trace
