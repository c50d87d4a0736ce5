// SPDX-License-Identifier: BSD-3-Clause
#include "io/image_input.h"

#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "core/text.h"
#include "io/colour_spaces.h"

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

bool read_example(const std::string& path, Image& image, std::string& colorspace,
                  std::string& error, const ReadOptions& options) {
    const std::string& shown = path;
    ColourSpaces own;
    const ColourSpaces* spaces = options.spaces;
    if (!spaces) {
        if (!own.load(error)) return false;
        spaces = &own;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    if (!fs::exists(path, ec)) return error = shown + ": file does not exist", false;
    if (!fs::is_regular_file(path, ec)) return error = shown + ": not a regular file", false;

    StderrCapture capture;
    auto in = OIIO::ImageInput::open(path);
    if (!in) return error = shown + ": cannot read image: " + library_error(OIIO::geterror(), capture.text()), false;
    const OIIO::ImageSpec& spec = in->spec();
    ExampleLayout layout;
    layout.width = spec.width, layout.height = spec.height, layout.depth = spec.depth;
    layout.nchannels = spec.nchannels, layout.alpha_channel = spec.alpha_channel;
    const OIIO::TypeDesc fmt = spec.format;
    layout.is_float = fmt.basetype == OIIO::TypeDesc::FLOAT || fmt.basetype == OIIO::TypeDesc::HALF ||
                      fmt.basetype == OIIO::TypeDesc::DOUBLE;
    // The size is decided from the header, before any pixel is allocated.
    int kept = 0;
    if (!example_channels(layout, options.max_pixels, kept, error)) return error = shown + ": " + error, false;

    colorspace = options.in_colorspace;
    const bool from_file = colorspace.empty();
    if (from_file) colorspace = spec.get_string_attribute("oiio:ColorSpace");
    if (colorspace.empty()) colorspace = layout.is_float ? "linear" : "sRGB";
    if (!spaces->has(colorspace))
        return error = shown + ": colourspace \"" + colorspace + "\"" +
                       (from_file ? " (from the file's metadata)" : "") + " is not in the OCIO config " +
                       spaces->config_path() + (from_file ? "; name one with --in-colorspace" : ""),
               false;

    // Only the kept channels are read: one buffer of the image's size, no copy of the file's.
    Image out;
    try {
        out = Image(layout.width, layout.height, kept);
    } catch (const std::bad_alloc&) {
        return error = shown + ": not enough memory for its " + std::to_string(layout.width) + "x" +
                       std::to_string(layout.height) + " pixels",
               false;
    }
    const bool read = in->read_image(0, 0, 0, kept, OIIO::TypeDesc::FLOAT, out.pixels.data());
    const std::string why = read ? std::string() : library_error(in->geterror(), capture.text());
    in->close();
    capture.text();  // descriptor 2 restored before anything is reported
    if (!read) return error = shown + ": cannot read image: " + why, false;
    std::string conversion;
    if (!spaces->convert(out.pixels.data(), size_t(out.width) * out.height, kept, kept, colorspace,
                         spaces->scene_linear(), conversion))
        return error = shown + ": " + conversion, false;
    image = std::move(out);
    return true;
}

}  // namespace lrp
