// SPDX-License-Identifier: BSD-3-Clause
// The plugin under OIIO's TextureSystem from C++: exact texels, several threads, and lookups
// that read only the tiles and levels their filter width needs.
#include <OpenImageIO/texture.h>
#include <OpenImageIO/ustring.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <random>
#include <thread>
#include <vector>

#include <lrp/analysis.h>
#include <lrp/engine.h>
#include <lrp/model.h>
#include "tests/support/synthetic.h"

namespace lrp {
namespace {

std::string g_model_path;

// A colour model on disk, once per run, removed at exit.
const std::string& model_path() {
    static const std::string path = [] {
        AnalysisOptions opt;
        opt.structure = 0.3;
        Model m;
        std::string err;
        if (!analyze(test::palette_texture(128, 5), opt, m, err)) ADD_FAILURE() << err;
        const std::string p =
            (std::filesystem::temp_directory_path() / ("lrp_ts_test_" + std::to_string(::getpid()) + ".lrp")).string();
        if (!write_model(p, m, err)) ADD_FAILURE() << err;
        g_model_path = p;
        std::atexit([] { std::filesystem::remove(g_model_path); });
        return p;
    }();
    return path;
}

struct Ts {
    OIIO::TextureSystem* ts = OIIO::TextureSystem::create(false);
    Ts() { ts->attribute("plugin_searchpath", LRP_PLUGIN_DIR); }
    ~Ts() { OIIO::TextureSystem::destroy(ts); }
    int tiles() {
        int n = 0;
        ts->getattribute("stat:tiles_created", OIIO::TypeInt, &n);
        return n;
    }
};

// Closest-texel lookups at level 0 return the fast engine's pixels exactly.
TEST(TextureSystem, ClosestTexelsAreTheRenderedPixels) {
    Model m;
    std::string err;
    ASSERT_TRUE(read_model(model_path(), m, err)) << err;
    const int res = 512;
    std::vector<float> ref(size_t(res) * res * 3);
    View v;
    v.plan = prepare_eval(m, EvalParams{m.seed});
    render_fast(m, v, 0, 0, res, res, ref.data());
    Ts t;
    OIIO::TextureOpt opt;
    opt.interpmode = OIIO::TextureOpt::InterpClosest;
    opt.mipmode = OIIO::TextureOpt::MipModeNoMIP;
    const OIIO::ustring name(model_path() + "?RES=512x512");
    for (int j = 0; j < res; j += 7)
        for (int i = 0; i < res; i += 5) {
            float rgb[3];
            ASSERT_TRUE(t.ts->texture(name, opt, (i + 0.5f) / res, (j + 0.5f) / res, 0, 0, 0, 0, 3, rgb))
                << t.ts->geterror();
            for (int c = 0; c < 3; ++c) ASSERT_EQ(rgb[c], ref[(size_t(j) * res + i) * 3 + c]) << i << "," << j;
        }
}

// Eight threads share one TextureSystem: every lookup gives what one thread gets (also run under
// ThreadSanitizer: tools/sanitize.sh tsan).
TEST(TextureSystem, ThreadsSeeTheSameTexture) {
    const OIIO::ustring name(model_path() + "?RES=8192x8192");
    // Under ThreadSanitizer (one CPU, every access instrumented: 38 s at 300) fewer lookups: it
    // orders accesses by their synchronisation, so the first lookups, where the eight threads
    // make the same tiles and levels at once, are what it checks.
#if defined(__SANITIZE_THREAD__)
    const int n = 96;
#else
    const int n = 300;
#endif
    std::vector<std::array<float, 4>> queries(n);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (auto& q : queries) q = {u(rng), u(rng), std::exp2(-13.0f + 12.0f * u(rng)), 0};
    auto lookups = [&](OIIO::TextureSystem* ts, int begin, int step, std::vector<float>& out) {
        OIIO::TextureOpt opt;
        for (int i = begin; i < n; i += step) {
            const auto& q = queries[size_t(i)];
            if (!ts->texture(name, opt, q[0], q[1], q[2], 0, 0, q[2], 3, &out[size_t(i) * 3])) out[size_t(i) * 3] = NAN;
        }
    };
    std::vector<float> single(size_t(n) * 3), shared(size_t(n) * 3);
    {
        Ts t;
        lookups(t.ts, 0, 1, single);
    }
    Ts t;
    std::vector<std::thread> threads;
    for (int k = 0; k < 8; ++k) threads.emplace_back([&, k] { lookups(t.ts, k, 8, shared); });
    for (auto& th : threads) th.join();
    for (size_t i = 0; i < single.size(); ++i) {
        ASSERT_TRUE(std::isfinite(single[i])) << i;
        ASSERT_EQ(single[i], shared[i]) << i;
    }
}

// Lookups read only the tiles and MIP levels their width needs: a sharp width stays on the
// finest levels, a blurry one reads a coarse tile or two.
TEST(TextureSystem, LookupsReadOnlyTheTilesTheyNeed) {
    const OIIO::ustring name(model_path() + "?RES=4096x4096");
    auto run = [&](float width, int& tiles) {
        Ts t;
        OIIO::TextureOpt opt;
        std::mt19937 rng(2);
        std::uniform_real_distribution<float> u(0.6f, 0.65f);
        for (int i = 0; i < 1000; ++i) {
            float rgb[3];
            EXPECT_TRUE(t.ts->texture(name, opt, u(rng), u(rng), width, 0, 0, width, 3, rgb));
        }
        tiles = t.tiles();
    };
    int sharp = 0, blurry = 0;
    run(1.0f / 4096, sharp);
    run(1.0f / 32, blurry);
    std::printf(
        "[texture] 1000 lookups in a 0.05^2 window of 4096^2: %d tiles at width 1/4096, "
        "%d at width 1/32\n",
        sharp, blurry);
    // 0.05 x 4096 = 205 px: 4 x 4 to 5 x 5 tiles of 64 at level 0, a few more at level 1.
    EXPECT_GE(sharp, 16);
    EXPECT_LE(sharp, 50);
    EXPECT_LE(blurry, 4);
}

}  // namespace
}  // namespace lrp
