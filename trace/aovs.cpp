// SPDX-License-Identifier: BSD-3-Clause
#include "trace/aovs.h"

namespace lrp::trace {

std::vector<std::string> trace_channel_names(const TraceOptions& o) {
    std::vector<std::string> n = {"R", "G", "B", "A"};
    if (o.aov_albedo) n.insert(n.end(), {"albedo.R", "albedo.G", "albedo.B"});
    if (o.aov_normal) n.insert(n.end(), {"N.X", "N.Y", "N.Z"});
    if (o.aov_depth) n.push_back("Z");
    if (o.aov_uv) n.insert(n.end(), {"uv.U", "uv.V"});
    if (o.aov_height) n.push_back("height");
    return n;
}

void accumulate(const TraceOptions& o, const SampleResult& s, double* a) {
    a[0] += s.radiance.r, a[1] += s.radiance.g, a[2] += s.radiance.b, a[3] += 1.0;
    int c = 4;
    if (o.aov_albedo) a[c] += s.albedo.r, a[c + 1] += s.albedo.g, a[c + 2] += s.albedo.b, c += 3;
    if (o.aov_normal) a[c] += s.normal.x, a[c + 1] += s.normal.y, a[c + 2] += s.normal.z, c += 3;
    if (o.aov_depth) a[c++] += s.depth;
    if (o.aov_uv) a[c] += s.uv[0], a[c + 1] += s.uv[1], c += 2;
    if (o.aov_height) a[c++] += s.height;
}

void resolve(const double* a, int hits, int spp, int channels, float* out) {
    for (int c = 0; c < 4; ++c) out[c] = float(a[c] / spp);
    for (int c = 4; c < channels; ++c) out[c] = hits ? float(a[c] / hits) : 0.0f;
}

}  // namespace lrp::trace
