// SPDX-License-Identifier: BSD-3-Clause
// Reading an example image through OpenImageIO, into scene-linear floats, with its size checked
// from the header before any pixel is allocated.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <lrp/image.h>
#include <lrp/model.h>

namespace lrp {

class ColourSpaces;

// The default cap on an example's pixels (16384^2, 1 GiB of float RGB; `analyze --max-pixels`
// raises it). A real example is a swatch of 64 to a few thousand pixels a side; a file claiming
// more is refused from its header, before its pixels are read (a decompression bomb is a
// few KB of PNG).
constexpr uint64_t kDefaultMaxExamplePixels = uint64_t(16384) * 16384;

struct ReadOptions {
    const ColourSpaces* spaces = nullptr;  // null: load $OCIO or the shipped config
    std::string in_colorspace;             // empty: from the file (see read_example)
    uint64_t max_pixels = kDefaultMaxExamplePixels;
    // Called with the header's size and the channels kept, before any pixel is allocated: false
    // with a one-line `error` refuses the example (an analysis's memory estimate over its budget).
    std::function<bool(int width, int height, int channels, std::string& error)> admit;
};

// Loads the colourspaces an analysis reads with, and checks that `in_colorspace` (if not empty)
// is one of them: false with the one-line message (naming --in-colorspace for the second), and
// `fault` (if given) File for the config's file, Contents for the name.
bool load_input_spaces(ColourSpaces& spaces, const std::string& in_colorspace, std::string& error,
                       ReadFault* fault = nullptr);

// What the file's header says, as the conversion needs it.
struct ExampleLayout {
    int width = 0, height = 0, depth = 1;
    int nchannels = 0;
    int alpha_channel = -1;
    bool is_float = false;  // float, half or double pixels (else integer: sRGB by default)
};

// The colour channels an example keeps: 1 (grey) or 3 (the first three; alpha and extra
// channels dropped). False with `error` (no "PATH: " prefix) when the layout cannot be an
// example: no channels, a volume, a side of 0, more than `max_pixels` pixels.
bool example_channels(const ExampleLayout& layout, uint64_t max_pixels, int& channels, std::string& error);

// Reads subimage 0, MIP level 0 of any file OIIO reads. Colour channels only (example_channels).
// Values are converted to the config's scene_linear through OCIO, from `in_colorspace` if given,
// else the file's "oiio:ColorSpace" when it names one, else sRGB for integer pixel types and
// linear for float ones. `colorspace` receives the source colourspace used.
// Errors ("PATH: reason", one line): missing or unreadable file, not an image, too many pixels,
// an unknown colourspace, a broken OCIO config. What a format library prints on stderr while
// reading (libpng does) is captured into the error instead: the caller's stderr stays quiet.
// That capture redirects the process's descriptor 2 while the file is read, so read_example is
// for command-line programs (the plugin never calls it).
// `fault` (if given) says on failure whether the file was at fault (missing, unreadable, not an
// image) or what it holds (its size, its colourspace).
bool read_example(const std::string& path, Image& image, std::string& colorspace, std::string& error,
                  const ReadOptions& options = {}, ReadFault* fault = nullptr);

// A host's pixels (the Python binding's numpy arrays): `width` x `height` pixels of `nchannels`
// values of `type`, `xstride` and `ystride` bytes apart, each pixel's values contiguous.
enum class PixelType { UInt8, UInt16, Half, Float, Double };
struct PixelBuffer {
    const void* data = nullptr;
    PixelType type = PixelType::Float;
    int width = 0, height = 0, nchannels = 0;
    long long xstride = 0, ystride = 0;
};

// The example those pixels make, as read_example makes one from a file of that layout: the
// same channels kept, integers converted to floats as OpenImageIO converts a file's, the
// colourspace `options.in_colorspace`, else sRGB for integer types and linear for float ones,
// converted to scene_linear. Errors as read_example's, without the "PATH: " prefix.
bool example_from_pixels(const PixelBuffer& pixels, Image& image, std::string& colorspace, std::string& error,
                         const ReadOptions& options = {});

}  // namespace lrp
