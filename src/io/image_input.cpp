// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/image_input.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "src/core/text.h"
#include "src/io/colour_spaces.h"

namespace lrp {

namespace {

// Descriptor 2 sent to a temporary file while alive; what was written there is taken with text().
class StderrCapture {
  public:
    StderrCapture() {
        std::fflush(stderr);
        file_ = std::tmpfile();
        saved_ = file_ ? dup(2) : -1;
        if (saved_ >= 0 && dup2(fileno(file_), 2) < 0) {
            close(saved_);
            saved_ = -1;
        }
    }
    ~StderrCapture() {
        restore();
        if (file_) std::fclose(file_);
    }
    // Restores descriptor 2 and returns what was captured.
    std::string text() {
        restore();
        std::string s;
        if (!file_) return s;
        std::rewind(file_);
        char buf[512];
        size_t n;
        while (s.size() < 4096 && (n = std::fread(buf, 1, sizeof buf, file_)) > 0) s.append(buf, n);
        return s;
    }

  private:
    void restore() {
        if (saved_ < 0) return;
        std::fflush(stderr);
        dup2(saved_, 2);
        close(saved_);
        saved_ = -1;
    }
    std::FILE* file_ = nullptr;
    int saved_ = -1;
};

// The library's error, else what it printed, as one line.
std::string library_error(const std::string& error, const std::string& printed) {
    std::string why = error.empty() ? printed : error;
    // libpng's own lines start "libpng error: "; the reason is what follows.
    const std::string tag = "libpng error: ";
    if (why.compare(0, tag.size(), tag) == 0) why = why.substr(tag.size());
    return one_line(why);
}

}  // namespace

bool load_input_spaces(ColourSpaces& spaces, const std::string& in_colorspace, std::string& error, ReadFault* fault) {
    ReadFault unused;
    ReadFault& at = fault ? *fault : unused;
    at = ReadFault::File;
    if (!spaces.load(error)) return false;
    at = ReadFault::Contents;
    if (!in_colorspace.empty() && !spaces.has(in_colorspace))
        return error = "--in-colorspace \"" + in_colorspace + "\" is not in the OCIO config " + spaces.config_path(),
               false;
    at = ReadFault::None;
    return true;
}

bool example_channels(const ExampleLayout& l, uint64_t max_pixels, int& channels, std::string& error) {
    if (l.nchannels < 1) return error = "image has no channels", false;
    if (l.depth > 1) return error = "volume images are not supported", false;
    if (l.width < 1 || l.height < 1) return error = "image has a side of 0 pixels", false;
    const uint64_t pixels = uint64_t(l.width) * uint64_t(l.height);
    if (pixels > max_pixels)
        return error = std::to_string(l.width) + "x" + std::to_string(l.height) + " is more than " +
                       std::to_string(max_pixels) + " pixels (--max-pixels raises the cap)",
               false;
    int colour = l.nchannels;
    if (l.alpha_channel >= 0 && l.alpha_channel < colour) colour = l.alpha_channel;
    channels = colour >= 3 ? 3 : 1;
    return true;
}

namespace {

// The colourspace of an example's pixels: `in_colorspace`, else `implied` (the file's metadata,
// else by pixel type), checked against the config; `implied_note` says where an implied one
// came from. Errors have no prefix.
bool example_colorspace(const ColourSpaces& spaces, const std::string& in_colorspace, const std::string& implied,
                        const char* implied_note, std::string& colorspace, std::string& error) {
    const bool given = !in_colorspace.empty();
    colorspace = given ? in_colorspace : implied;
    if (!spaces.has(colorspace))
        return error = "colourspace \"" + colorspace + "\"" + (given ? "" : implied_note) +
                       " is not in the OCIO config " + spaces.config_path() +
                       (given ? "" : "; name one with --in-colorspace"),
               false;
    return true;
}

const char* default_colorspace(bool is_float) { return is_float ? "linear" : "sRGB"; }

// An image of the kept channels, allocated before any pixel is read or converted.
bool allocate_example(const ExampleLayout& layout, int kept, Image& image, std::string& error) {
    try {
        image = Image(layout.width, layout.height, kept);
    } catch (const std::bad_alloc&) {
        return error = "not enough memory for its " + std::to_string(layout.width) + "x" +
                       std::to_string(layout.height) + " pixels",
               false;
    }
    return true;
}

bool to_scene_linear(const ColourSpaces& spaces, Image& image, const std::string& colorspace, std::string& error) {
    return spaces.convert(image.pixels.data(), size_t(image.width) * image.height, image.channels, image.channels,
                          colorspace, spaces.scene_linear(), error);
}

}  // namespace

bool read_example(const std::string& path, Image& image, std::string& colorspace, std::string& error,
                  const ReadOptions& options, ReadFault* fault) {
    const std::string& shown = path;
    ReadFault unused;
    ReadFault& at = fault ? *fault : unused;
    at = ReadFault::Contents;
    ColourSpaces own;
    const ColourSpaces* spaces = options.spaces;
    if (!spaces) {
        at = ReadFault::File;  // the OCIO config's file
        if (!own.load(error)) return false;
        spaces = &own;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    at = ReadFault::File;
    if (!fs::exists(path, ec)) return error = shown + ": file does not exist", false;
    if (!fs::is_regular_file(path, ec)) return error = shown + ": not a regular file", false;

    StderrCapture capture;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return error = shown + ": cannot read image: " + library_error(OIIO::geterror(), capture.text()), false;
    at = ReadFault::Contents;
    const OIIO::ImageSpec& spec = in->spec();
    ExampleLayout layout;
    layout.width = spec.width, layout.height = spec.height, layout.depth = spec.depth;
    layout.nchannels = spec.nchannels, layout.alpha_channel = spec.alpha_channel;
    const OIIO::TypeDesc fmt = spec.format;
    layout.is_float = fmt.basetype == OIIO::TypeDesc::FLOAT || fmt.basetype == OIIO::TypeDesc::HALF ||
                      fmt.basetype == OIIO::TypeDesc::DOUBLE;
    // The size is decided from the header, before any pixel is allocated.
    int kept = 0;
    const std::string metadata = spec.get_string_attribute("oiio:ColorSpace");
    if (!example_channels(layout, options.max_pixels, kept, error) ||
        !example_colorspace(*spaces, options.in_colorspace,
                            metadata.empty() ? default_colorspace(layout.is_float) : metadata,
                            " (from the file's metadata)", colorspace, error) ||
        (options.admit && !options.admit(layout.width, layout.height, kept, error)))
        return error = shown + ": " + error, false;

    // Only the kept channels are read: one buffer of the image's size, no copy of the file's.
    Image out;
    if (!allocate_example(layout, kept, out, error)) return error = shown + ": " + error, false;
    const bool read = in->read_image(0, 0, 0, kept, OIIO::TypeDesc::FLOAT, out.pixels.data());
    const std::string why = read ? std::string() : library_error(in->geterror(), capture.text());
    in->close();
    capture.text();  // descriptor 2 restored before anything is reported
    if (!read) return at = ReadFault::File, error = shown + ": cannot read image: " + why, false;
    std::string conversion;
    if (!to_scene_linear(*spaces, out, colorspace, conversion)) return error = shown + ": " + conversion, false;
    image = std::move(out);
    at = ReadFault::None;
    return true;
}

bool example_from_pixels(const PixelBuffer& px, Image& image, std::string& colorspace, std::string& error,
                         const ReadOptions& options) {
    ColourSpaces own;
    const ColourSpaces* spaces = options.spaces;
    if (!spaces) {
        if (!own.load(error)) return false;
        spaces = &own;
    }
    static const OIIO::TypeDesc types[] = {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16, OIIO::TypeDesc::HALF,
                                           OIIO::TypeDesc::FLOAT, OIIO::TypeDesc::DOUBLE};
    const OIIO::TypeDesc type = types[int(px.type)];
    ExampleLayout layout;
    layout.width = px.width, layout.height = px.height, layout.nchannels = px.nchannels;
    layout.is_float = type.is_floating_point();
    int kept = 0;
    Image out;
    if (!example_channels(layout, options.max_pixels, kept, error) ||
        !example_colorspace(*spaces, options.in_colorspace, default_colorspace(layout.is_float),
                            " (the default for its pixel type)", colorspace, error) ||
        (options.admit && !options.admit(layout.width, layout.height, kept, error)) ||
        !allocate_example(layout, kept, out, error))
        return false;
    // OpenImageIO's own conversion, the one a file's integer pixels go through in read_image.
    if (!OIIO::convert_image(kept, px.width, px.height, 1, px.data, type, OIIO::stride_t(px.xstride),
                             OIIO::stride_t(px.ystride), OIIO::AutoStride, out.pixels.data(), OIIO::TypeDesc::FLOAT,
                             OIIO::AutoStride, OIIO::AutoStride, OIIO::AutoStride))
        return error = "cannot convert the pixels: " + one_line(OIIO::geterror()), false;
    if (!to_scene_linear(*spaces, out, colorspace, error)) return false;
    image = std::move(out);
    return true;
}

}  // namespace lrp
