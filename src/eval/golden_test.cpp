// SPDX-License-Identifier: BSD-3-Clause
// The reference evaluator against its golden vectors (tests/ref/): a change of the texture for a
// given seed fails here, so it is always deliberate (rewrite them with `lrp_golden write
// tests/ref` and say so). The stored values are this evaluator's own: on the platform that wrote
// them they are reproduced bit for bit; the tolerance (1e-6 of sigma, 1e-5 of the gradient's RMS)
// only absorbs another libm's last bit.
#include <gtest/gtest.h>

#include <lrp/evaluate.h>

#include "tests/support/golden_check.h"

namespace lrp {
namespace {

class Golden : public ::testing::TestWithParam<std::string> {};

TEST_P(Golden, ReferenceReproducesTheStoredValues) {
    Model m;
    test::GoldenFile f;
    test::load_golden(LRP_GOLDEN_DIR, GetParam(), m, f);
    std::vector<test::GoldenPoint> now = f.points;
    test::evaluate_golden(m, f.seed, now);
    test::expect_golden("reference", GetParam(), m, f, now, 1e-6, 1e-5, 0.0);
}

INSTANTIATE_TEST_SUITE_P(Models, Golden, ::testing::ValuesIn(test::golden_models()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace lrp
