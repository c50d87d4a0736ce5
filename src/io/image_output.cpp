// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/image_output.h"

#include <algorithm>

#include "src/core/text.h"

namespace lrp {

BandedImageWriter::~BandedImageWriter() { abandon(); }

bool BandedImageWriter::open(const std::string& path, const OIIO::ImageSpec& given, const char* format,
                             std::string& error) {
    // OpenImageIO stamps a file with the wall clock ("DateTime") unless the spec holds one; an
    // empty one writes none. The file's bytes are then a function of its inputs alone: the same
    // render gives the same file, as a farm's checks and caches compare them.
    OIIO::ImageSpec spec = given;
    if (!spec.extra_attribs.contains("DateTime")) spec.attribute("DateTime", "");
    pending_ = std::make_unique<PendingFile>(path);
    out_ = format ? OIIO::ImageOutput::create(format) : OIIO::ImageOutput::create(path);
    if (!out_) return error = path + ": OpenImageIO cannot write this format", false;
    width_ = spec.width;
    tiled_ = spec.tile_width > 0;
    if (!out_->open(pending_->temp_path(), spec)) {
        error = path + ": cannot create file: " + one_line(out_->geterror());
        out_.reset();
        pending_->discard();
        return false;
    }
    return true;
}

bool BandedImageWriter::open_tiled_exr(const std::string& path, int width, int height,
                                       const std::vector<std::string>& channel_names, int tile,
                                       const OIIO::ParamValueList& attributes, std::string& error) {
    OIIO::ImageSpec spec(width, height, int(channel_names.size()), OIIO::TypeDesc::FLOAT);
    spec.channelnames = channel_names;
    spec.tile_width = tile;
    spec.tile_height = tile;
    spec.attribute("compression", "zip");
    for (const OIIO::ParamValue& p : attributes) spec.attribute(p.name(), p.type(), p.data());
    return open(path, spec, "openexr", error);
}

bool BandedImageWriter::open_preview(const std::string& path, int width, int height, int channels, std::string& error) {
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    return open(path, spec, nullptr, error);
}

bool BandedImageWriter::write_band(int y0, int rows, const float* pixels, std::string& error) {
    const bool ok = tiled_ ? out_->write_tiles(0, width_, y0, y0 + rows, 0, 1, OIIO::TypeDesc::FLOAT, pixels)
                           : out_->write_scanlines(y0, y0 + rows, 0, OIIO::TypeDesc::FLOAT, pixels);
    if (!ok) error = pending_->final_path() + ": write failed: " + one_line(out_->geterror());
    return ok;
}

bool BandedImageWriter::write_block(int x0, int y0, int cols, int rows, const float* pixels, std::string& error) {
    const bool ok = out_->write_tiles(x0, x0 + cols, y0, y0 + rows, 0, 1, OIIO::TypeDesc::FLOAT, pixels);
    if (!ok) error = pending_->final_path() + ": write failed: " + one_line(out_->geterror());
    return ok;
}

bool BandedImageWriter::finish(std::string& error) {
    bool ok = out_->close();
    if (!ok) error = pending_->final_path() + ": close failed: " + one_line(out_->geterror());
    out_.reset();
    if (!ok) {
        pending_->discard();
        return false;
    }
    return pending_->commit(error);
}

void BandedImageWriter::abandon() {
    if (out_) {
        out_->close();
        out_.reset();
    }
    if (pending_) pending_->discard();
}

bool finished_output(const std::string& path, int width, int height, int channels, const char* id_name, int id,
                     const char* print_name, const std::string& print, bool whole) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        (void)OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    bool same = spec.width == width && spec.height == height && spec.nchannels == channels &&
                spec.get_int_attribute(id_name, -1) == id && spec.get_string_attribute(print_name) == print;
    // Every pixel, a band of rows at a time (a row of tiles for a tiled file): memory of one
    // band whatever the image's size. A file cut short fails on its first missing tile.
    const int band = std::max(1, spec.tile_height > 0 ? spec.tile_height : 64);
    std::vector<float> pixels;
    for (int y = spec.y; same && whole && y < spec.y + spec.height; y += band) {
        const int y1 = std::min(y + band, spec.y + spec.height);
        pixels.resize(size_t(spec.width) * size_t(y1 - y) * size_t(spec.nchannels));
        // (OpenImageIO 2.4's read_scanlines divides by zero on a tiled file: tiles for those.)
        same = spec.tile_width > 0
                   ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, y, y1, spec.z, spec.z + 1, 0, spec.nchannels,
                                    OIIO::TypeFloat, pixels.data())
                   : in->read_scanlines(0, 0, y, y1, 0, 0, spec.nchannels, OIIO::TypeFloat, pixels.data());
    }
    in->close();
    (void)in->geterror();
    return same;
}

}  // namespace lrp
