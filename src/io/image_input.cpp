// SPDX-License-Identifier: BSD-3-Clause
#include "io/image_input.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <filesystem>

#include "io/colour_spaces.h"

namespace lrp {

std::string one_line(const std::string& message) {
    std::string s = message.substr(0, message.find('\n'));
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s.empty() ? "unknown error" : s;
}

namespace {

}  // namespace

bool read_example(const std::string& path, Image& image, std::string& colorspace,
                  std::string& error, const ReadOptions& options) {
    ColourSpaces own;
    const ColourSpaces* spaces = options.spaces;
    if (!spaces) {
        if (!own.load(error)) return false;
        spaces = &own;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) return error = path + ": file does not exist", false;
    if (!fs::is_regular_file(path, ec)) return error = path + ": not a regular file", false;

    OIIO::ImageBuf src(path);
    if (!src.read(0, 0, true, OIIO::TypeDesc::FLOAT)) {
        error = path + ": cannot read image: " + one_line(src.geterror());
        return false;
    }
    const OIIO::ImageSpec& spec = src.spec();
    if (spec.depth > 1) return error = path + ": volume images are not supported", false;
    int colour = spec.nchannels;
    if (spec.alpha_channel >= 0 && spec.alpha_channel < colour) colour = spec.alpha_channel;
    colour = colour >= 3 ? 3 : 1;
    if (spec.nchannels < 1) return error = path + ": image has no channels", false;

    colorspace = options.in_colorspace;
    const bool from_file = colorspace.empty();
    if (from_file) colorspace = spec.get_string_attribute("oiio:ColorSpace");
    if (colorspace.empty()) {
        const OIIO::TypeDesc fmt = spec.format;
        bool is_float = fmt.basetype == OIIO::TypeDesc::FLOAT ||
                        fmt.basetype == OIIO::TypeDesc::HALF ||
                        fmt.basetype == OIIO::TypeDesc::DOUBLE;
        colorspace = is_float ? "linear" : "sRGB";
    }
    OIIO::ImageBuf colour_buf =
        OIIO::ImageBufAlgo::channels(src, colour, {}, {}, {}, /*shuffle_channel_names=*/false);
    if (colour_buf.has_error())
        return error = path + ": " + one_line(colour_buf.geterror()), false;
    if (!spaces->has(colorspace))
        return error = path + ": colourspace \"" + colorspace + "\"" +
                       (from_file ? " (from the file's metadata)" : "") + " is not in the OCIO config " +
                       spaces->config_path() + (from_file ? "; name one with --in-colorspace" : ""),
               false;
    const OIIO::ImageSpec& ls = colour_buf.spec();
    Image out(ls.width, ls.height, colour);
    if (!colour_buf.get_pixels(OIIO::ROI(ls.x, ls.x + ls.width, ls.y, ls.y + ls.height, 0, 1, 0,
                                         colour),
                               OIIO::TypeDesc::FLOAT, out.pixels.data()))
        return error = path + ": " + one_line(colour_buf.geterror()), false;
    std::string why;
    if (!spaces->convert(out.pixels.data(), size_t(out.width) * out.height, colour, colour, colorspace,
                         spaces->scene_linear(), why))
        return error = path + ": " + why, false;
    image = std::move(out);
    return true;
}

}  // namespace lrp
