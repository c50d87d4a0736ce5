// SPDX-License-Identifier: BSD-3-Clause
// A frame's channels and how a pixel's samples make them: the beauty (R, G, B and coverage A)
// summed over every sample and divided by the samples per pixel, the AOVs averaged over the
// samples that hit.
#pragma once

#include <string>
#include <vector>

#include "trace/trace_options.h"
#include "trace/vec3.h"

namespace lrp::trace {

// The channels of a frame: R, G, B, A (premultiplied by coverage), then the AOVs asked, in the
// order albedo (albedo.R/G/B), normal (N.X/Y/Z, world space, bump included), depth (Z, along
// the view axis), uv (uv.U, uv.V), height. AOVs are the mean over a pixel's samples that hit;
// 0 where none did.
std::vector<std::string> trace_channel_names(const TraceOptions& options);

// What a sample that hit gives its pixel.
struct SampleResult {
    Rgb radiance, albedo;
    V3 normal;  // bumped
    double depth = 0, height = 0;
    double uv[2] = {0, 0};
};

// Adds a hit to its pixel's sums `sums` (trace_channel_names(o).size() of them): its radiance
// and a coverage of 1, and the AOVs asked.
void accumulate(const TraceOptions& o, const SampleResult& s, double* sums);

// The pixel's channels from its sums, its `hits` and the samples per pixel.
void resolve(const double* sums, int hits, int spp, int channels, float* out);

}  // namespace lrp::trace
