// SPDX-License-Identifier: BSD-3-Clause
// `analyze --report FILE.png`: one contact sheet for the artist (issue #13), to tune r, J and K
// by looking. Rows, left to right:
//   1. the example; a render of the same size; a render twice as large (each axis)
//   2. the layers of the supplement's fig. 1: structure, structure + shift, noise, all
//   3. the log-PSD of the example and of the render (DC at the centre, 6 decades); the
//      histograms of the example (red) and of the render (blue; both: magenta)
// Panels are at most 256 px (larger examples are shown box-filtered, the renders prefiltered,
// eq. M20) and swatches under 128 px are magnified (nearest), display-referred through the OCIO config's default view; labels where a font is
// found (fonts-dejavu-core), none otherwise.
#pragma once

#include <string>

#include <lrp/image.h>
#include <lrp/model.h>

#include "src/io/colour_spaces.h"

namespace lrp::cli {

// Writes the sheet to `path` (8-bit, the extension's format; write then rename). `example` is
// the analysed image, scene-linear. False with `error` naming what failed.
bool write_report(const std::string& path, const Image& example, const Model& model, const ColourSpaces& spaces,
                  std::string& error);

}  // namespace lrp::cli
