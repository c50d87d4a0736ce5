// SPDX-License-Identifier: BSD-3-Clause
// UDIM texture sets (docs/udim.md): tile 1001 + c + 10 r covers u in [c, c + 1), v in [r, r + 1)
// (c 0..9, r 0..99). A set at N texels per UV unit lays the texture over UV with v up, as
// Mari, Maya and Blender paint and read it: texel (i, j) of a tile's N x N image (row j from the
// top) is UV (c + (i + 1/2) / N, r + 1 - (j + 1/2) / N), at texture position
// (c N s + (i + 1/2) s, -(r + 1) N s + (j + 1/2) s), s texture units per texel. A tile is the view
// of origin (c N s, -(r + 1) N s), so its bits depend on its number, N and s alone, and a render
// spanning several tiles with the same positions gives the same bits across their borders.
#pragma once

#include <string>
#include <vector>

namespace lrp {

constexpr int kFirstUdim = 1001, kLastUdim = 1999;

struct UdimTile {
    int number = kFirstUdim;
    int column = 0, row = 0;  // u in [column, column + 1), v in [row, row + 1)
};

// "1001-1010", "1001,1002,1011" or both ("1001-1003,1011"): each number in 1001..1999, a range
// not descending; the tiles sorted, each once. False with a one-line message naming the item.
bool parse_udims(const std::string& text, std::vector<UdimTile>& tiles, std::string& error);

// The tile's view origin (texture units) at `texels` per UV unit and `scale` texture units per
// texel.
void udim_origin(const UdimTile& tile, long long texels, double scale, double& x, double& y);

// `pattern` with its one "<UDIM>" replaced by the tile's number; false with a message if it holds
// none or several.
bool udim_path(const std::string& pattern, const UdimTile& tile, std::string& path, std::string& error);

}  // namespace lrp
