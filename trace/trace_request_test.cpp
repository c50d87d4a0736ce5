// SPDX-License-Identifier: BSD-3-Clause
// The trace options' table: every field of the request has a row, every row a frame depends on
// is in the --resume fingerprint, and each range is checked with a message naming its option.
#include "trace/trace_request.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

namespace lrp::trace {
namespace {

// The request's size is the sum of its rows' members: a field added without a row (which the
// command could not set and the fingerprint would miss) fails here.
TEST(TraceRequest, EveryFieldHasOneRow) {
    std::set<const void*> members;
    size_t bytes = 0;
    const TraceRequest r;
    for (const TraceOptionRow& row : trace_option_table()) {
        const int kinds = (row.text != nullptr) + (row.integer != nullptr) + (row.number != nullptr);
        ASSERT_EQ(kinds, 1) << row.name;
        const void* at = row.text      ? static_cast<const void*>(&(r.*row.text))
                         : row.integer ? static_cast<const void*>(&(r.*row.integer))
                                       : static_cast<const void*>(&(r.*row.number));
        EXPECT_TRUE(members.insert(at).second) << row.name << " shares its field with another row";
        bytes += row.text ? sizeof(std::string) : row.integer ? sizeof(long long) : sizeof(double);
    }
    EXPECT_EQ(bytes, sizeof(TraceRequest));
}

TEST(TraceRequest, TheDefaultsAreValid) {
    TraceOptions o;
    Shape shape;
    std::string error;
    ASSERT_TRUE(trace_options(TraceRequest(), false, o, shape, error)) << error;
    EXPECT_EQ(o.width, 960);
    EXPECT_EQ(o.height, 540);
    EXPECT_EQ(o.spp, 16);
    EXPECT_EQ(o.frames, 1);
    EXPECT_EQ(shape, Shape::Sphere);
}

// Each row a frame depends on changes the fingerprint when its value changes; threads does not.
TEST(TraceRequest, TheFingerprintHasEveryRowAFrameDependsOn) {
    const TraceRequest base;
    const std::string print = trace_fingerprint(base, "0123abcd", "shape:sphere", 12, 99);
    EXPECT_EQ(print, trace_fingerprint(base, "0123abcd", "shape:sphere", 12, 99));
    EXPECT_NE(print, trace_fingerprint(base, "0123abce", "shape:sphere", 12, 99));
    EXPECT_NE(print, trace_fingerprint(base, "0123abcd", "m.obj", 12, 99));
    EXPECT_NE(print, trace_fingerprint(base, "0123abcd", "shape:sphere", 13, 99));
    EXPECT_NE(print, trace_fingerprint(base, "0123abcd", "shape:sphere", 12, 98));
    for (const TraceOptionRow& row : trace_option_table()) {
        TraceRequest changed = base;
        if (row.text) changed.*row.text += "x";
        if (row.integer) changed.*row.integer += 1;
        // A change in the 17th digit still shows: numbers are written to round-trip.
        if (row.number) changed.*row.number = std::nextafter(base.*row.number, 1e30);
        const std::string other = trace_fingerprint(changed, "0123abcd", "shape:sphere", 12, 99);
        EXPECT_EQ(print != other, row.in_fingerprint) << row.name;
    }
}

// A value past either end of each range is refused with a message naming the option; the
// ends themselves, and the automatic value where there is one, are taken.
TEST(TraceRequest, RangesAreCheckedWithTheOptionsName) {
    for (const TraceOptionRow& row : trace_option_table()) {
        if (row.text) continue;
        const auto check = [&](double v) {
            TraceRequest r;
            if (row.integer)
                r.*row.integer = (long long)v;
            else
                r.*row.number = v;
            TraceOptions o;
            Shape shape;
            std::string error;
            const bool ok = trace_options(r, false, o, shape, error);
            if (!ok) {
                EXPECT_NE(error.find(std::string("--") + row.name + " must be"), std::string::npos) << error;
            }
            return ok;
        };
        const double step = row.integer ? 1 : std::max(1e-6, 1e-9 * std::fabs(row.high));
        EXPECT_TRUE(check(row.high)) << row.name;
        EXPECT_FALSE(check(row.high + step)) << row.name;
        EXPECT_EQ(check(row.low), !row.low_open || (row.has_automatic && row.automatic == row.low)) << row.name;
        // Just below the range, or below the automatic value where that is the next one down.
        const double below = row.has_automatic && row.low - step == row.automatic ? row.low - 2 * step : row.low - step;
        EXPECT_FALSE(check(below)) << row.name;
        if (row.has_automatic) {
            EXPECT_TRUE(check(row.automatic)) << row.name;
        }
        if (row.number) {
            EXPECT_FALSE(check(NAN)) << row.name;
            EXPECT_FALSE(check(INFINITY)) << row.name;
        }
    }
}

TEST(TraceRequest, ChoicesAreCheckedWithTheOptionsName) {
    const std::pair<std::string TraceRequest::*, const char*> choices[] = {
        {&TraceRequest::mapping, "--mapping"},
        {&TraceRequest::filter, "--filter"},
        {&TraceRequest::projection, "--projection"},
        {&TraceRequest::orbit, "--orbit"},
        {&TraceRequest::material, "--material"},
        {&TraceRequest::environment, "--environment"},
        {&TraceRequest::shape, "--shape"},
        {&TraceRequest::size, "--size"},
        {&TraceRequest::aov, "--aov"},
    };
    for (const auto& [member, name] : choices) {
        TraceRequest r;
        r.*member = "cylinder";
        TraceOptions o;
        Shape shape;
        std::string error;
        EXPECT_FALSE(trace_options(r, false, o, shape, error)) << name;
        EXPECT_EQ(error.rfind(std::string(name) + " \"cylinder\"", 0), 0u) << error;
    }
    // With a mesh file the shape is not read.
    TraceRequest r;
    r.shape = "cone";
    TraceOptions o;
    Shape shape;
    std::string error;
    EXPECT_TRUE(trace_options(r, true, o, shape, error)) << error;
}

TEST(TraceRequest, ValuesReachTheFrameOptions) {
    TraceRequest r;
    r.size = "64x32", r.spp = 3, r.mapping = "object", r.filter = "none", r.projection = "orthographic";
    r.orbit = "camera", r.material = "ggx", r.environment = "constant", r.aov = "albedo,,depth,height";
    r.turntable = 12, r.fov = 45, r.light_angle = 10, r.shape = "torus";
    TraceOptions o;
    Shape shape;
    std::string error;
    ASSERT_TRUE(trace_options(r, false, o, shape, error)) << error;
    EXPECT_EQ(o.width, 64);
    EXPECT_EQ(o.height, 32);
    EXPECT_EQ(o.spp, 3);
    EXPECT_EQ(o.mapping, Mapping::Object);
    EXPECT_FALSE(o.filter);
    EXPECT_EQ(o.projection, Projection::Orthographic);
    EXPECT_FALSE(o.orbit_object);
    EXPECT_EQ(o.material, Material::Ggx);
    EXPECT_EQ(o.environment, Environment::Constant);
    EXPECT_TRUE(o.aov_albedo && o.aov_depth && o.aov_height && !o.aov_normal && !o.aov_uv);
    EXPECT_EQ(o.frames, 12);
    EXPECT_EQ(o.fov, 45);
    EXPECT_EQ(o.light_angle, 10);
    EXPECT_EQ(shape, Shape::Torus);
}

}  // namespace
}  // namespace lrp::trace
