// SPDX-License-Identifier: BSD-3-Clause
// The OIIO plugin's file name, `model.lrp?RES=WxH&TILE=N&SEED=N&SCALE=S&ORIGIN=X,Y&LAYER=L&
// TURBULENCE=T&FILTER=F` (docs/plugin.md): the same view, limits and spellings as `lrpnoise
// render` (view_spec.h, view_text.h), and the tile side; `UDIM=1002&TEXELS=N` (with SCALE) is
// the view of a UDIM tile as `render --udim` renders it (io/udim.h), instead of RES and ORIGIN. Keys are case-insensitive; each may be
// given once.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "src/io/udim.h"
#include "src/io/view_spec.h"

namespace lrp {

struct PluginView {
    ViewRequest view;
    long long tile = 64;
    bool has_udim = false;  // UDIM=N&TEXELS=T: the view of tile N of a set (io/udim.h)
    UdimTile udim;
    long long texels = 0;
    PluginView() { view.width = view.height = 4096; }
};

// Host programs count tiles in 32-bit integers (OIIO's ImageCache asserts on more): the tiles of
// all MIP levels of a view must stay below this.
constexpr long long kMaxViewTiles = (1LL << 31) - 1;

// Tiles of the MIP chain of a width x height image in tile x tile tiles (OIIO's chain: each axis
// halved, rounded down, at least 1, down to 1 x 1).
long long mip_chain_tiles(long long width, long long height, long long tile);

// `name` into the model's path and the view. False with `error` (one line, the argument escaped)
// naming the argument at fault: malformed text after '?', an unknown key, a key given twice, a
// value out of range, a view whose tiles would overflow a host's counters (naming RES and TILE),
// texture coordinates beyond reach.
bool parse_plugin_name(const std::string& name, std::string& path, PluginView& view, std::string& error);

}  // namespace lrp
