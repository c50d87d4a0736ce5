// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/hash.h"

#include <gtest/gtest.h>

#include <bitset>
#include <cmath>
#include <vector>

namespace lrp {
namespace {

// The hash as OSL must write it: signed 32-bit ints, arithmetic >> (so logical shifts are masked),
// constants above 2^31 as negative literals, multiplication wrapping.
int32_t osl_style_hash(int32_t x) {
    auto lsr = [](int32_t v, int s) { return (v >> s) & ((1 << (32 - s)) - 1); };
    auto mul = [](int32_t a, int32_t b) {  // wrapping signed multiply, as LLVM's mul does
        return int32_t(uint32_t(a) * uint32_t(b));
    };
    x ^= lsr(x, 16);
    x = mul(x, 0x7feb352d);
    x ^= lsr(x, 15);
    x = mul(x, int32_t(-2073254261));  // 0x846ca68b
    x ^= lsr(x, 16);
    return x;
}

TEST(Hash, SignedArithmeticMirrorMatches) {
    for (uint32_t i = 0; i < 1000000; ++i) {
        uint32_t x = i * 2654435761U;
        ASSERT_EQ(hash_u32(x), uint32_t(osl_style_hash(int32_t(x)))) << "x = " << x;
    }
}

TEST(Hash, AvalancheIsNearHalfTheBits) {
    // Flipping any single input bit flips about 16 of 32 output bits on average.
    for (int bit = 0; bit < 32; ++bit) {
        double flips = 0;
        const int n = 20000;
        for (int i = 0; i < n; ++i) {
            uint32_t x = hash_u32(uint32_t(i) + 12345U);
            flips += std::bitset<32>(hash_u32(x) ^ hash_u32(x ^ (1U << bit))).count();
        }
        EXPECT_NEAR(flips / n, 16.0, 0.35) << "bit " << bit;
    }
}

TEST(Hash, UnitIsUniformInHalfOpenInterval) {
    std::vector<int> bins(64, 0);
    const int n = 640000;
    for (int i = 0; i < n; ++i) {
        float u = hash_unit(hash_u32(uint32_t(i)));
        ASSERT_GE(u, 0.0f);
        ASSERT_LT(u, 1.0f);
        bins[int(u * 64)]++;
    }
    double chi2 = 0, e = n / 64.0;
    for (int b : bins) chi2 += (b - e) * (b - e) / e;
    EXPECT_LT(chi2, 110.0);  // 63 dof: p ~ 1e-4 at 110
    EXPECT_EQ(hash_unit(0xffffffffU), 16777215.0f / 16777216.0f);
}

TEST(Hash, CellKeysDifferAcrossCellsStreamsAndSeeds) {
    const uint32_t base = cell_key(7, 3, -5, 11);
    EXPECT_NE(base, cell_key(8, 3, -5, 11));
    EXPECT_NE(base, cell_key(7, 4, -5, 11));
    EXPECT_NE(base, cell_key(7, 3, -4, 11));
    EXPECT_NE(base, cell_key(7, 3, -5, 12));
    EXPECT_NE(cell_key(0, 0, 1, 2), cell_key(0, 0, 2, 1));  // not symmetric in x and y
    EXPECT_EQ(base, cell_key(7, 3, -5, 11));
}

TEST(Hash, CosineDrawsAreUncorrelatedAcrossCosines) {
    // Phases of cosines j and j + 1 of the same cell: correlation near zero.
    double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
    const int n = 100000;
    for (int i = 0; i < n; ++i) {
        uint32_t key = cell_key(1, 0, i, -i);
        double a = cosine_draw(key, 3).phase, b = cosine_draw(key, 4).phase;
        sx += a, sy += b, sxy += a * b, sxx += a * a, syy += b * b;
    }
    double cov = sxy / n - sx / n * sy / n;
    double r = cov / std::sqrt((sxx / n - sx / n * sx / n) * (syy / n - sy / n * sy / n));
    EXPECT_LT(std::fabs(r), 0.015);
}

}  // namespace
}  // namespace lrp
