// SPDX-License-Identifier: BSD-3-Clause
// The fast engine (docs/engine.md): the same texture as the reference evaluator, computed per
// tile. Everything that does not depend on the pixel is done once per tile and cell: the cosine
// of an affine function over a pixel grid factors into a column phasor times a row phasor,
// cos(2 pi (fx dx + fy dy + phi)) = Re(e^{2 pi i (fx dx + phi)} e^{2 pi i fy dy}), and the window
// is separable, so each term costs 2 FMAs per pixel (tile_kernels.h). Turbulence makes the
// structure's read position non-separable: the structure then goes per pixel.
#pragma once

#include <atomic>
#include <cstdint>

#include "model.h"
#include "render.h"

namespace lrp {

// Same contract as render_reference (render.h): pixels [x0, x0 + w) x [y0, y0 + h) of `view`,
// interleaved output channels. Every pixel's value depends only on its position (the work is
// ordered per pixel the same way whatever the tiling), so regions equal crops and thread counts
// do not matter. Matches the reference within 1e-4 of the noise's standard deviation.
// Tiles of 256 px are the default: a cell or block cut by a tile border is prepared once per tile
// it touches, so larger tiles waste less (docs/engine.md). The values do not depend on the tile
// size.
constexpr int kFastTile = 256;
void render_fast(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h,
                 float* out, int tile = kFastTile, const std::atomic<bool>* cancel = nullptr);

// One block of pixels [x0, x0 + w) x [y0, y0 + h) of `view` in the calling thread, no TBB:
// for hosts that bring their own threads (the OIIO plugin's tiles). Row stride `out_stride`
// floats. The same values as render_fast for every pixel, whatever the block.
void render_fast_block(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h,
                       float* out, size_t out_stride);

// Cosine terms per pixel the fast engine evaluates for `view` (for the benchmark's terms/s).
double terms_per_pixel(const Model& model, const View& view);

}  // namespace lrp
