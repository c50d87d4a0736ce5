// SPDX-License-Identifier: BSD-3-Clause
// Fitting the principal-variation colour space (supplement section 2; Vanhoey et al. 2013) to an
// example: dominant colours, their principal variations, and the per-pixel (index, coordinate)
// decomposition (docs/method.md, section 13). Evaluating a palette is src/eval/palette_eval.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <lrp/image.h>
#include <lrp/model.h>

#include "src/analysis/histogram_fit.h"

namespace lrp {

// CIE L*a*b* (D65) of a scene-linear sRGB/Rec.709 colour; dE76 is the Euclidean distance.
void linear_rgb_to_lab(const float rgb[3], float lab[3]);

// The example decomposed on its palette.
struct PaletteSplit {
    Palette palette;
    std::vector<float> index;      // I(i(p)) per pixel, in [-1, 1] (eq. M14)
    std::vector<float> variation;  // v(p) per pixel, unit variance inside each cluster
    std::vector<uint8_t> colour;   // k(p): the pixel's colour, its rank in the palette
    uint32_t asked = 0;            // K asked for; palette.size() may be smaller (see note)
    std::string note;              // why K was reduced, if it was
};

// Clusters the colours of `image` (3 channels, scene-linear) into at most `colours` dominant
// colours: k-means in L*a*b* (deterministic seeding), then per cluster the mean D_k and the first
// principal axis V_k in linear RGB. Fewer colours than asked when the image has fewer distinct
// colours (or a cluster empties), and `note` says so.
PaletteSplit split_palette(const Image& image, uint32_t colours);

// Gaussianises the coordinate inside each colour (eq. M22): v(p) becomes Phi^-1 of its rank
// among the pixels of its colour, and the palette gets one coordinate table per colour that
// takes it back, its values kept where D_k + v V_k stays inside `image`'s range on every channel.
void gaussianise_coordinate(PaletteSplit& split, const Image& image);

}  // namespace lrp
