// SPDX-License-Identifier: BSD-3-Clause
// Tiles per second through OIIO's ImageCache: the procedural model against a baked texture.
//   lrp_plugin_bench PROCEDURAL_NAME BAKED_FILE [--tiles N] [--threads T] [--level L]
// Reads N distinct tiles of level L (each a cache miss) from each source, T threads sharing one
// cache, and prints one JSON line per source and one with their ratio. The level's first tile is
// read alone and timed apart (first_tile_ms: for the procedural source it holds the level's
// set-up, its plan and filtered tables); tiles_per_s is over the other N - 1.
#include <OpenImageIO/imagecache.h>
#include <OpenImageIO/ustring.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

struct Result {
    double tiles_per_s = 0, first_tile_ms = 0;
    int tiles = 0;  // timed for tiles_per_s, the first one left out
    bool ok = true;
};

Result read_tiles(const std::string& name, int count, int threads, int level) {
    OIIO::ImageCache* ic = OIIO::ImageCache::create(false);
    ic->attribute("plugin_searchpath", LRP_PLUGIN_DIR);
    ic->attribute("max_memory_MB", 4096.0f);
    const OIIO::ustring file(name);
    OIIO::ImageSpec spec;
    Result r;
    if (!ic->get_imagespec(file, spec, 0, level)) {
        std::fprintf(stderr, "lrp_plugin_bench: %s: %s\n", name.c_str(), ic->geterror().c_str());
        OIIO::ImageCache::destroy(ic);
        r.ok = false;
        return r;
    }
    const int tw = spec.tile_width, th = spec.tile_height;
    const int across = spec.width / tw, down = spec.height / th;
    count = std::min(count, across * down);
    std::atomic<bool> ok{true};
    // Tile i of a scattered walk over the level, so neighbouring requests do not share files'
    // blocks more than a renderer's would.
    auto read = [&](int i, std::vector<float>& buf) {
        const int t = int((int64_t(i) * 7919) % (int64_t(across) * down));
        const int x = (t % across) * tw, y = (t / across) * th;
        if (!ic->get_pixels(file, 0, level, x, x + tw, y, y + th, 0, 1, OIIO::TypeFloat, buf.data())) ok = false;
    };
    using Clock = std::chrono::steady_clock;
    std::vector<float> first(size_t(tw) * th * spec.nchannels);
    const auto t_first = Clock::now();
    read(0, first);
    r.first_tile_ms = 1e3 * std::chrono::duration<double>(Clock::now() - t_first).count();
    std::atomic<int> next{1};
    const auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int k = 0; k < threads; ++k)
        pool.emplace_back([&] {
            std::vector<float> buf(size_t(tw) * th * spec.nchannels);
            for (int i; (i = next.fetch_add(1)) < count;) read(i, buf);
        });
    for (auto& t : pool) t.join();
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    r.tiles = count - 1;
    r.tiles_per_s = r.tiles > 0 ? r.tiles / s : 0.0;
    r.ok = ok;
    OIIO::ImageCache::destroy(ic);
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s PROCEDURAL_NAME BAKED_FILE [--tiles N] [--threads T] [--level L]\n", argv[0]);
        return 2;
    }
    int tiles = 2000, threads = 1, level = 0;
    for (int i = 3; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--tiles"))
            tiles = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--threads"))
            threads = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--level"))
            level = std::atoi(argv[i + 1]);
        else {
            std::fprintf(stderr, "lrp_plugin_bench: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (tiles < 1 || threads < 1 || level < 0) {
        std::fprintf(stderr, "lrp_plugin_bench: --tiles and --threads must be >= 1, --level >= 0\n");
        return 2;
    }
    const Result p = read_tiles(argv[1], tiles, threads, level);
    const Result b = read_tiles(argv[2], tiles, threads, level);
    if (!p.ok || !b.ok) return 1;
    for (const auto& [source, res] : {std::pair{"procedural", p}, std::pair{"baked", b}})
        std::printf(
            "{\"source\":\"%s\",\"tiles\":%d,\"threads\":%d,\"level\":%d,\"first_tile_ms\":%.2f,"
            "\"tiles_per_s\":%.1f}\n",
            source, res.tiles, threads, level, res.first_tile_ms, res.tiles_per_s);
    if (p.tiles > 0 && b.tiles_per_s > 0)
        std::printf("{\"procedural_over_baked\":%.3f}\n", p.tiles_per_s / b.tiles_per_s);
    return 0;
}
