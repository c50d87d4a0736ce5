// SPDX-License-Identifier: BSD-3-Clause
#include "image_input.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <filesystem>

namespace lrp {

std::string one_line(const std::string& message) {
    std::string s = message.substr(0, message.find('\n'));
    while (!s.empty() && (s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s.empty() ? "unknown error" : s;
}

namespace {

bool is_linear_name(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s == "linear" || s == "scene_linear" || s == "lin_srgb" || s == "lin_rec709" ||
           s == "srgb_linear" || s == "linear rec.709 (srgb)";
}

}  // namespace

bool read_example(const std::string& path, Image& image, std::string& colorspace,
                  std::string& error) {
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

    colorspace = spec.get_string_attribute("oiio:ColorSpace");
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
    OIIO::ImageBuf linear;
    if (is_linear_name(colorspace)) {
        linear = std::move(colour_buf);
    } else {
        linear = OIIO::ImageBufAlgo::colorconvert(colour_buf, colorspace, "linear");
        if (linear.has_error() || !linear.initialized())
            return error = path + ": cannot convert from colourspace \"" + colorspace +
                           "\" to linear: " + one_line(linear.geterror()),
                   false;
    }
    const OIIO::ImageSpec& ls = linear.spec();
    Image out(ls.width, ls.height, colour);
    if (!linear.get_pixels(OIIO::ROI(ls.x, ls.x + ls.width, ls.y, ls.y + ls.height, 0, 1, 0,
                                     colour),
                           OIIO::TypeDesc::FLOAT, out.pixels.data()))
        return error = path + ": " + one_line(linear.geterror()), false;
    image = std::move(out);
    return true;
}

}  // namespace lrp
