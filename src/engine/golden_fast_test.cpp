// SPDX-License-Identifier: BSD-3-Clause
// The fast engine at the golden points (tests/ref/): each point the centre of a one-pixel block
// of a view whose pixel has that footprint (eq. M20), so the engine takes the path a render at
// that scale takes. Within 1e-4 of sigma (values, heights) and of the gradient's RMS.
#include <gtest/gtest.h>

#include <cmath>

#include <lrp/engine.h>

#include "tests/support/golden_check.h"

namespace lrp {
namespace {

class GoldenFast : public ::testing::TestWithParam<std::string> {};

TEST_P(GoldenFast, FastEngineMatchesTheStoredValues) {
    Model m;
    test::GoldenFile f;
    test::load_golden(LRP_GOLDEN_DIR, GetParam(), m, f);
    test::PlanCache plans(m);
    std::vector<test::GoldenPoint> got = f.points;
    for (test::GoldenPoint& p : got) {
        View v;
        // A pixel whose footprint is p.footprint: scale s with s^2 - 1 = footprint^2 (M20), or 1.
        const double s = p.footprint > 0 ? std::sqrt(double(p.footprint) * p.footprint + 1.0) : 1.0;
        v.scale_x = v.scale_y = s;
        v.origin_x = p.x - 0.5 * s, v.origin_y = p.y - 0.5 * s;
        v.plan = plans.get(f.seed, p);
        v.aovs.height = v.aovs.gradient = true;
        const uint32_t nc = view_channels(m, v), colours = m.output_channels();
        float out[8];
        render_fast_block(m, v, 0, 0, 1, 1, out, nc);
        p.out.assign(out, out + colours);
        p.height = {out[colours], out[colours + 1], out[colours + 2]};
    }
    test::expect_golden("fast", GetParam(), m, f, got, 1e-4, 1e-4, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Models, GoldenFast, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace lrp
