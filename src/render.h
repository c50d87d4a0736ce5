// SPDX-License-Identifier: BSD-3-Clause
// Rendering a pixel grid of the texture: the mapping from pixels to texture space, shared by the
// CLI, the OIIO plugin and every engine.
#pragma once

#include <atomic>
#include <cstdint>

#include "evaluate.h"
#include "model.h"

namespace lrp {

// Pixel (i, j) of a view shows the texture at origin + ((i + 0.5) scale_x, (j + 0.5) scale_y).
struct View {
    double origin_x = 0, origin_y = 0;
    double scale_x = 1, scale_y = 1;  // texture units per pixel, per axis
    EvalParams params;  // seed, layer, turbulence
};

// Texture coordinate of pixel index i (one axis).
inline double pixel_to_texture(double origin, double scale, int64_t i) {
    return origin + (double(i) + 0.5) * scale;
}

// Largest |texture coordinate| the evaluator serves: cell indices stay in int32 for the smallest
// Delta (0.5), with room to spare.
constexpr double kMaxTextureCoordinate = 1.0e9;

// Renders pixels [x0, x0 + w) x [y0, y0 + h) of `view` with the reference evaluator into `out`
// (interleaved channels, row stride w * channels floats), in parallel over tiles of `tile` px on
// the calling TBB arena. Every pixel is computed independently: the result does not depend on
// the tiling, the region or the thread count. If `cancel` becomes true, remaining tiles are
// skipped (their pixels are left as they were).
void render_reference(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h,
                      float* out, int tile = 64, const std::atomic<bool>* cancel = nullptr);

}  // namespace lrp
