// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/rest_arguments.h"

#include <gtest/gtest.h>

#include "src/io/image_input.h"

namespace lrp {
namespace {

std::string parse_error(const std::string& name) {
    std::string path, error;
    PluginView v;
    EXPECT_FALSE(parse_plugin_name(name, path, v, error)) << name;
    return error;
}

TEST(RestArguments, TheViewAndItsDefaults) {
    std::string path, error;
    PluginView v;
    ASSERT_TRUE(parse_plugin_name("dir/m.lrp", path, v, error)) << error;
    EXPECT_EQ(path, "dir/m.lrp");
    EXPECT_EQ(v.view.width, 4096);
    EXPECT_EQ(v.tile, 64);
    ASSERT_TRUE(parse_plugin_name(
        "m.lrp?RES=64x32&tile=16&Seed=7&SCALE=0.5&ORIGIN=1,-2&LAYER=noise&TURBULENCE=3&FILTER=none", path, v, error))
        << error;
    EXPECT_EQ(path, "m.lrp");
    EXPECT_EQ(v.view.width, 64);
    EXPECT_EQ(v.view.height, 32);
    EXPECT_EQ(v.tile, 16);
    EXPECT_EQ(v.view.seed, 7);
    EXPECT_EQ(v.view.scale, 0.5);
    EXPECT_EQ(v.view.origin_y, -2);
    EXPECT_EQ(v.view.layer, Layer::Noise);
    EXPECT_EQ(v.view.turbulence, 3);
    EXPECT_EQ(v.view.filter, Filter::None);
}

TEST(RestArguments, EachKeyOnceWhateverItsCase) {
    EXPECT_EQ(parse_error("m.lrp?RES=64x64&RES=32x32"), "m.lrp: argument RES is given twice");
    EXPECT_EQ(parse_error("m.lrp?RES=64x64&res=32x32"), "m.lrp: argument RES is given twice");
    EXPECT_NE(parse_error("m.lrp?RES=64x64&").find("malformed"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?=3").find("malformed"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?RES").find("malformed"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?COLOUR=red").find("unknown argument \"COLOUR\""), std::string::npos);
    EXPECT_EQ(parse_error("m.lrp?SEED=0x10"), "m.lrp: SEED=0x10 is not a seed in 0..4294967295");
    EXPECT_EQ(parse_error("m.lrp?SEED= 5"), "m.lrp: SEED= 5 is not a seed in 0..4294967295");
}

// OIIO's ImageCache counts a level's tiles in an int and asserts when it overflows.
TEST(RestArguments, ViewsWhoseTilesOverflowAHostsCountersAreRefused) {
    EXPECT_EQ(mip_chain_tiles(64, 64, 64), 1 + 6);  // 64, 32, ..., 1: one tile each
    EXPECT_EQ(mip_chain_tiles(128, 64, 64), 2 + 7);
    const std::string e = parse_error("b.lrp?RES=1048576x1048576&TILE=16");
    EXPECT_NE(e.find("RES=1048576x1048576"), std::string::npos) << e;
    EXPECT_NE(e.find("TILE=16"), std::string::npos) << e;
    // The largest square view in tiles of 32 (2^30 tiles at level 0, 4/3 of it in all) is served.
    std::string path, error;
    PluginView v;
    EXPECT_TRUE(parse_plugin_name("b.lrp?RES=1048576x1048576&TILE=32", path, v, error)) << error;
    EXPECT_LE(mip_chain_tiles(1048576, 1048576, 32), kMaxViewTiles);
    EXPECT_GT(mip_chain_tiles(1048576, 1048576, 16), kMaxViewTiles);
}

TEST(ExampleChannels, SizeIsDecidedFromTheHeader) {
    ExampleLayout l;
    l.width = 30000, l.height = 30000, l.nchannels = 1;
    int kept = 0;
    std::string error;
    EXPECT_FALSE(example_channels(l, kDefaultMaxExamplePixels, kept, error));
    EXPECT_EQ(error, "30000x30000 is more than 268435456 pixels (--max-pixels raises the cap)");
    EXPECT_TRUE(example_channels(l, uint64_t(30000) * 30000, kept, error)) << error;
    EXPECT_EQ(kept, 1);
    l.width = 16384, l.height = 16384, l.nchannels = 4, l.alpha_channel = 3;
    EXPECT_TRUE(example_channels(l, kDefaultMaxExamplePixels, kept, error)) << error;
    EXPECT_EQ(kept, 3);
    l.nchannels = 2, l.alpha_channel = 1;  // grey + alpha
    EXPECT_TRUE(example_channels(l, kDefaultMaxExamplePixels, kept, error));
    EXPECT_EQ(kept, 1);
    l.depth = 4;
    EXPECT_FALSE(example_channels(l, kDefaultMaxExamplePixels, kept, error));
    l.depth = 1, l.nchannels = 0;
    EXPECT_FALSE(example_channels(l, kDefaultMaxExamplePixels, kept, error));
}

// UDIM=N&TEXELS=T is the view `render --udim` renders for tile N: T x T at the tile's origin.
TEST(RestArguments, AUdimTileIsItsView) {
    std::string path, error;
    PluginView v;
    ASSERT_TRUE(parse_plugin_name("m.lrp?UDIM=1012&TEXELS=64&SCALE=0.5", path, v, error)) << error;
    EXPECT_EQ(v.view.width, 64);
    EXPECT_EQ(v.view.height, 64);
    double x = 0, y = 0;
    udim_origin({1012, 1, 1}, 64, 0.5, x, y);
    EXPECT_EQ(v.view.origin_x, x);
    EXPECT_EQ(v.view.origin_y, y);
    EXPECT_EQ(x, 32.0);
    EXPECT_EQ(y, -32.0);
    EXPECT_NE(parse_error("m.lrp?UDIM=1002").find("UDIM and TEXELS go together"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?TEXELS=8").find("UDIM and TEXELS go together"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?UDIM=1002&TEXELS=8&RES=8x8").find("give neither"), std::string::npos);
    EXPECT_NE(parse_error("m.lrp?UDIM=1002&TEXELS=8&ORIGIN=0,0").find("give neither"), std::string::npos);
    for (const char* bad : {"m.lrp?UDIM=1000&TEXELS=8", "m.lrp?UDIM=1001-1002&TEXELS=8", "m.lrp?UDIM=01002&TEXELS=8"})
        EXPECT_NE(parse_error(bad).find("is not one UDIM tile"), std::string::npos) << bad;
    EXPECT_NE(parse_error("m.lrp?UDIM=1001&TEXELS=0").find("TEXELS=0 is not"), std::string::npos);
}

}  // namespace
}  // namespace lrp
