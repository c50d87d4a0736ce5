// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/udim.h"

#include <gtest/gtest.h>

namespace lrp {
namespace {

std::vector<int> numbers(const std::string& text) {
    std::vector<UdimTile> tiles;
    std::string error;
    EXPECT_TRUE(parse_udims(text, tiles, error)) << text << ": " << error;
    std::vector<int> out;
    for (const UdimTile& t : tiles) out.push_back(t.number);
    return out;
}

TEST(Udim, RangesAndListsSortedOnce) {
    EXPECT_EQ(numbers("1001-1003"), (std::vector<int>{1001, 1002, 1003}));
    EXPECT_EQ(numbers("1011,1002,1001"), (std::vector<int>{1001, 1002, 1011}));
    EXPECT_EQ(numbers("1001-1002,1002,1999"), (std::vector<int>{1001, 1002, 1999}));
    std::vector<UdimTile> tiles;
    std::string error;
    ASSERT_TRUE(parse_udims("1010,1011,1999", tiles, error));
    // 1010 is the last column of the first row, 1011 the first of the second, 1999 the corner.
    EXPECT_EQ(tiles[0].column, 9);
    EXPECT_EQ(tiles[0].row, 0);
    EXPECT_EQ(tiles[1].column, 0);
    EXPECT_EQ(tiles[1].row, 1);
    EXPECT_EQ(tiles[2].column, 8);
    EXPECT_EQ(tiles[2].row, 99);
}

TEST(Udim, BadItemsAreNamed) {
    for (const char* bad : {"", "1000", "2000", "1001-", "-1001", "1003-1001", "10a1", "1001,,1002", " 1001", "1e3"}) {
        std::vector<UdimTile> tiles;
        std::string error;
        EXPECT_FALSE(parse_udims(bad, tiles, error)) << bad;
        EXPECT_NE(error.find("--udim"), std::string::npos) << error;
    }
}

TEST(Udim, OriginsAndPaths) {
    double x = 0, y = 0;
    udim_origin({1002, 1, 0}, 64, 1.0, x, y);
    EXPECT_EQ(x, 64.0);
    EXPECT_EQ(y, 0.0);
    udim_origin({1011, 0, 1}, 64, 0.5, x, y);
    EXPECT_EQ(x, 0.0);
    EXPECT_EQ(y, -32.0);
    std::string path, error;
    ASSERT_TRUE(udim_path("out/brick.<UDIM>.exr", {1012, 1, 1}, path, error));
    EXPECT_EQ(path, "out/brick.1012.exr");
    EXPECT_FALSE(udim_path("brick.exr", {1001, 0, 0}, path, error));
    EXPECT_FALSE(udim_path("<UDIM>.<UDIM>.exr", {1001, 0, 0}, path, error));
    EXPECT_NE(error.find("<UDIM>"), std::string::npos);
}

}  // namespace
}  // namespace lrp
