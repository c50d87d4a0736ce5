// SPDX-License-Identifier: BSD-3-Clause
// A frame's channels and how a pixel's samples make them.
#include "trace/aovs.h"

#include <gtest/gtest.h>

namespace lrp::trace {
namespace {

TEST(Aovs, ChannelsInTheirOrderAndPixelsFromTheirSamples) {
    TraceOptions o;
    EXPECT_EQ(trace_channel_names(o), (std::vector<std::string>{"R", "G", "B", "A"}));
    o.aov_albedo = o.aov_normal = o.aov_depth = o.aov_uv = o.aov_height = true;
    const std::vector<std::string> names = trace_channel_names(o);
    EXPECT_EQ(names, (std::vector<std::string>{"R", "G", "B", "A", "albedo.R", "albedo.G", "albedo.B", "N.X", "N.Y",
                                               "N.Z", "Z", "uv.U", "uv.V", "height"}));
    // Two of a pixel's four samples hit: the beauty over the four (half covered), the AOVs over
    // the two.
    const int channels = int(names.size());
    std::vector<double> sums(static_cast<size_t>(channels), 0.0);
    SampleResult a, b;
    a.radiance = {1, 2, 3}, a.albedo = {0.2, 0.4, 0.6}, a.normal = {0, 0, 1}, a.depth = 2, a.height = -1;
    a.uv[0] = 0.25, a.uv[1] = 0.5;
    b.radiance = {3, 2, 1}, b.albedo = {0.4, 0.4, 0.4}, b.normal = {0, 1, 0}, b.depth = 4, b.height = 1;
    b.uv[0] = 0.75, b.uv[1] = 0.5;
    accumulate(o, a, sums.data()), accumulate(o, b, sums.data());
    std::vector<float> out(static_cast<size_t>(channels));
    resolve(sums.data(), 2, 4, channels, out.data());
    const std::vector<float> want = {1.0f, 1.0f, 1.0f, 0.5f, 0.3f, 0.4f, 0.5f,
                                     0.0f, 0.5f, 0.5f, 3.0f, 0.5f, 0.5f, 0.0f};
    for (int c = 0; c < channels; ++c) EXPECT_FLOAT_EQ(out[size_t(c)], want[size_t(c)]) << names[size_t(c)];
    // No hit: transparent black, AOVs 0.
    std::fill(sums.begin(), sums.end(), 0.0);
    resolve(sums.data(), 0, 4, channels, out.data());
    for (float v : out) EXPECT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace lrp::trace
