// SPDX-License-Identifier: BSD-3-Clause
// A plain in-memory float image: what the analysis takes (scene-linear values).
#pragma once

#include <cstddef>
#include <vector>

namespace lrp {

struct Image {
    int width = 0, height = 0, channels = 0;
    std::vector<float> pixels;  // interleaved, row-major: pixels[(y * width + x) * channels + c]

    Image() = default;
    Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.f) {}
    float& at(int x, int y, int c = 0) { return pixels[(size_t(y) * width + x) * channels + c]; }
    float at(int x, int y, int c = 0) const { return pixels[(size_t(y) * width + x) * channels + c]; }
};

}  // namespace lrp
