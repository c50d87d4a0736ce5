// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/rest_arguments.h"

#include <algorithm>
#include <cctype>

#include "src/io/udim.h"

namespace lrp {

namespace {

std::string upper(std::string s) {
    for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
    return s;
}

// "KEY=VALUE&KEY=VALUE" into pairs, in order, duplicates kept (the caller refuses them).
bool split_arguments(const std::string& text, std::vector<std::pair<std::string, std::string>>& out) {
    size_t at = 0;
    while (at <= text.size()) {
        const size_t end = std::min(text.find('&', at), text.size());
        const std::string item = text.substr(at, end - at);
        const size_t eq = item.find('=');
        if (eq == std::string::npos || eq == 0) return false;
        out.emplace_back(item.substr(0, eq), item.substr(eq + 1));
        at = end + 1;
    }
    return true;
}

bool parse_value(const std::string& key, const std::string& value, PluginView& args, std::string& error) {
    ViewRequest& v = args.view;
    auto bad = [&](const char* expected) {
        error = key + "=" + value + " is not " + expected;
        return false;
    };
    const std::string k = upper(key);
    if (k == "RES") {
        if (!parse_size(value, v.width, v.height) || !valid_side(v.width) || !valid_side(v.height))
            return bad("WxH with 1 <= W, H <= 1048576");
    } else if (k == "TILE") {
        if (!parse_int(value, args.tile) || args.tile < 1 || args.tile > kMaxTile) return bad("a tile size in 1..4096");
    } else if (k == "SEED") {
        if (!parse_int(value, v.seed) || !valid_seed(v.seed)) return bad("a seed in 0..4294967295");
    } else if (k == "SCALE") {
        if (!parse_double(value, v.scale) || !valid_scale(v.scale))
            return bad("a number > 0 (texture units per pixel)");
    } else if (k == "ORIGIN") {
        if (!parse_pair(value, v.origin_x, v.origin_y)) return bad("X,Y");
    } else if (k == "LAYER") {
        if (!parse_layer(value, v.layer)) return bad("one of noise, structure, structure+shift, all");
    } else if (k == "TURBULENCE") {
        if (!parse_double(value, v.turbulence) || !valid_turbulence(v.turbulence))
            return bad("a number in 0..1e6 (texture units)");
    } else if (k == "FILTER") {
        if (!parse_filter(value, v.filter)) return bad("box or none");
    } else if (k == "UDIM") {
        std::vector<UdimTile> tiles;
        std::string ignored;
        if (!parse_udims(value, tiles, ignored) || tiles.size() != 1 || std::to_string(tiles[0].number) != value)
            return bad("one UDIM tile in 1001..1999");
        args.udim = tiles[0];
        args.has_udim = true;
    } else if (k == "TEXELS") {
        if (!parse_int(value, args.texels) || args.texels < 1 || args.texels > kMaxSide)
            return bad("a tile's texels per UV unit in 1..1048576");
    } else {
        error = "unknown argument \"" + key +
                "\" (known: RES, TILE, SEED, SCALE, ORIGIN, LAYER, TURBULENCE, FILTER, UDIM, TEXELS)";
        return false;
    }
    return true;
}

}  // namespace

long long mip_chain_tiles(long long w, long long h, long long tile) {
    long long tiles = 0;
    for (;; w = std::max(1LL, w / 2), h = std::max(1LL, h / 2)) {
        tiles += ((w + tile - 1) / tile) * ((h + tile - 1) / tile);
        if (w == 1 && h == 1) return tiles;
    }
}

bool parse_plugin_name(const std::string& name, std::string& path, PluginView& args, std::string& error) {
    const size_t q = name.find('?');
    path = name.substr(0, q);
    std::vector<std::pair<std::string, std::string>> pairs;
    if (q != std::string::npos && !split_arguments(name.substr(q + 1), pairs)) {
        error = name + ": malformed arguments after '?' (expected KEY=VALUE&KEY=VALUE)";
        return false;
    }
    std::vector<std::string> seen;
    for (const auto& [key, value] : pairs) {
        const std::string k = upper(key);
        if (std::find(seen.begin(), seen.end(), k) != seen.end()) {
            error = path + ": argument " + k + " is given twice";
            return false;
        }
        seen.push_back(k);
        if (!parse_value(key, value, args, error)) {
            error = path + ": " + error;
            return false;
        }
    }
    // A UDIM tile as a view (io/udim.h): TEXELS x TEXELS at its origin, RES and ORIGIN its own.
    const auto has = [&](const char* k) { return std::find(seen.begin(), seen.end(), k) != seen.end(); };
    if (args.has_udim || has("TEXELS")) {
        if (!args.has_udim || !has("TEXELS"))
            return error = path + ": UDIM and TEXELS go together (a tile and its texels per UV unit)", false;
        if (has("RES") || has("ORIGIN"))
            return error = path + ": UDIM sets the view's RES and ORIGIN; give neither with it", false;
        args.view.width = args.view.height = args.texels;
        udim_origin(args.udim, args.texels, args.view.scale, args.view.origin_x, args.view.origin_y);
    }
    const ViewRequest& v = args.view;
    if (mip_chain_tiles(v.width, v.height, args.tile) > kMaxViewTiles) {
        error = path + ": RES=" + std::to_string(v.width) + "x" + std::to_string(v.height) +
                " in TILE=" + std::to_string(args.tile) +
                " tiles makes more than 2^31 tiles, beyond a host's tile counters; "
                "use larger tiles";
        return false;
    }
    if (!within_reach(v)) {
        error = path + ": ORIGIN, SCALE and RES reach texture coordinates beyond 1e9";
        return false;
    }
    return true;
}

}  // namespace lrp
