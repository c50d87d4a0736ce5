// SPDX-License-Identifier: BSD-3-Clause
// Shading of `lrpnoise trace`: the BRDFs' energy and reciprocity, the lights' directions, the
// environment and the bump.
#include "trace/shading.h"

#include <gtest/gtest.h>

#include <cmath>

#include "trace/camera.h"

namespace lrp::trace {
namespace {

// The directional albedo at wo: the integral of f cos over the hemisphere, by cosine-weighted
// samples (pdf cos / pi).
double directional_albedo(const TraceOptions& o, V3 n, V3 wo) {
    double sum = 0;
    const int count = 40000;
    for (int i = 0; i < count; ++i) {
        const V3 wi = cosine_sample(n, uniform(9, i, 0, 0, 0), uniform(9, i, 0, 0, 1));
        sum += kPi * brdf(o, {1, 1, 1}, n, wo, wi).r;
    }
    return sum / count;
}

TEST(Shading, LambertGivesItsAlbedoBackAndGgxNoMoreThanItGets) {
    TraceOptions o;
    const V3 n = {0, 0, 1}, wo = normalize({0.3, 0.2, 1});
    EXPECT_NEAR(directional_albedo(o, n, wo), 1.0, 1e-12);
    EXPECT_NEAR(brdf(o, {0.5, 0.25, 1}, n, wo, n).g, 0.25 / kPi, 1e-15);
    o.material = Material::Ggx;
    for (double roughness : {0.2, 0.4, 0.8}) {
        o.roughness = roughness;
        const double a = directional_albedo(o, n, wo);
        EXPECT_GT(a, 0.8) << roughness;
        EXPECT_LT(a, 1.0) << roughness;  // the coat reflects what the diffuse does not get
    }
}

TEST(Shading, GgxIsReciprocal) {
    TraceOptions o;
    o.material = Material::Ggx;
    const V3 n = normalize({0.1, -0.2, 1});
    for (int i = 0; i < 50; ++i) {
        const V3 a = cosine_sample(n, uniform(1, i, 0, 0, 0), uniform(1, i, 0, 0, 1));
        const V3 b = cosine_sample(n, uniform(1, i, 1, 0, 0), uniform(1, i, 1, 0, 1));
        if (dot(n, a) <= 1e-3 || dot(n, b) <= 1e-3) continue;
        const Rgb ab = brdf(o, {0.6, 0.3, 0.1}, n, a, b), ba = brdf(o, {0.6, 0.3, 0.1}, n, b, a);
        EXPECT_NEAR(ab.r, ba.r, 1e-12 * std::max(1.0, ab.r));
        EXPECT_NEAR(ab.b, ba.b, 1e-12 * std::max(1.0, ab.b));
    }
}

TEST(Shading, LightSamplesStayInTheConeAndCosineSamplesAboveTheSurface) {
    TraceOptions o;
    o.light_angle = 10;
    const KeyLight light = key_light(direction(45, -40), o);
    EXPECT_NEAR(light.cos_max, std::cos(5 * kPi / 180), 1e-15);
    double widest = 1;
    for (int i = 0; i < 2000; ++i) {
        const V3 w = light_sample(light, uniform(2, i, 0, 0, 0), uniform(2, i, 0, 0, 1));
        EXPECT_NEAR(dot(w, w), 1.0, 1e-12);
        widest = std::min(widest, dot(w, light.direction));
    }
    EXPECT_GE(widest, light.cos_max - 1e-12);
    EXPECT_LT(widest, 1.0 - 0.9 * (1.0 - light.cos_max));  // and fill it to its edge
    // Cosine-weighted: E[cos] = 2/3.
    const V3 n = normalize({-1, 2, 0.5});
    double mean = 0;
    const int count = 40000;
    for (int i = 0; i < count; ++i) {
        const double c = dot(cosine_sample(n, uniform(4, i, 0, 0, 0), uniform(4, i, 0, 0, 1)), n);
        EXPECT_GE(c, 0.0);
        mean += c / count;
    }
    EXPECT_NEAR(mean, 2.0 / 3, 0.005);
}

TEST(Shading, TheSkyIsBlueAboveAndTheConstantEnvironmentFlat) {
    TraceOptions o;
    const Rgb zenith = environment(o, {0, 1, 0}), horizon = environment(o, {1, 0, 0}),
              ground = environment(o, {0, -1, 0});
    EXPECT_GT(zenith.b, zenith.r);
    EXPECT_GT(horizon.r, horizon.b);
    EXPECT_LT(ground.r + ground.g + ground.b, horizon.r + horizon.g + horizon.b);
    o.environment = Environment::Constant;
    o.environment_intensity = 0.5;
    const Rgb c = environment(o, normalize({0.3, -0.7, 0.2}));
    EXPECT_EQ(c.r, 0.5);
    EXPECT_EQ(c.g, 0.5);
    EXPECT_EQ(c.b, 0.5);
}

TEST(Shading, TheBumpGradientIsTheHeightsThroughTheMapping) {
    // A mapping of S texture units per world unit along x and y: a height slope of 1 per texture
    // unit along x is S per world unit along x, scaled by the world length of a texture unit
    // (1 / S): a unit world slope.
    const double S = 8;
    TextureRead r;
    r.gx = {S, 0, 0}, r.gy = {0, S, 0}, r.weight = 0.5;
    HeightSample h{};
    h.dx = 1.0f, h.dy = 0.0f;
    V3 term;
    ASSERT_TRUE(bump_gradient(r, h, term));
    EXPECT_NEAR(term.x, 0.5, 1e-12);
    EXPECT_EQ(term.y, 0.0);
    // A degenerate mapping (both coordinates along one direction) gives none.
    r.gy = {2 * S, 0, 0};
    EXPECT_FALSE(bump_gradient(r, h, term));
}

}  // namespace
}  // namespace lrp::trace
