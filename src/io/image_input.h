// SPDX-License-Identifier: BSD-3-Clause
// Reading an example image through OpenImageIO, into scene-linear floats.
#pragma once

#include <string>

#include <lrp/image.h>

namespace lrp {

class ColourSpaces;

struct ReadOptions {
    const ColourSpaces* spaces = nullptr;  // null: load $OCIO or the shipped config
    std::string in_colorspace;             // empty: from the file (see read_example)
};

// Reads subimage 0, MIP level 0 of any file OIIO reads. Colour channels only (alpha and extra
// channels dropped: 1 channel for grey, 3 for colour). Values are converted to the config's
// scene_linear through OCIO, from `in_colorspace` if given, else the file's "oiio:ColorSpace"
// when it names one, else sRGB for integer pixel types and linear for float ones. `colorspace`
// receives the source colourspace used.
// Errors ("PATH: reason", one line): missing or unreadable file, not an image, an unknown
// colourspace, a broken OCIO config.
bool read_example(const std::string& path, Image& image, std::string& colorspace,
                  std::string& error, const ReadOptions& options = {});

// First line of a possibly multi-line library message, trimmed.
std::string one_line(const std::string& message);

}  // namespace lrp
