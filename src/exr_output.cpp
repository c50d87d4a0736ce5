// SPDX-License-Identifier: BSD-3-Clause
#include "exr_output.h"

#include "image_input.h"

namespace lrp {

TiledExrWriter::TiledExrWriter() = default;

TiledExrWriter::~TiledExrWriter() { abandon(); }

bool TiledExrWriter::open(const std::string& path, int width, int height,
                          const std::vector<std::string>& channel_names, int tile,
                          const OIIO::ParamValueList& attributes, std::string& error) {
    pending_ = std::make_unique<PendingFile>(path);
    out_ = OIIO::ImageOutput::create("openexr");
    if (!out_) return error = path + ": OpenImageIO has no OpenEXR writer", false;
    width_ = width;
    height_ = height;
    channels_ = int(channel_names.size());
    tile_ = tile;
    OIIO::ImageSpec spec(width, height, channels_, OIIO::TypeDesc::FLOAT);
    spec.channelnames = channel_names;
    spec.tile_width = tile;
    spec.tile_height = tile;
    spec.attribute("compression", "zip");
    for (const OIIO::ParamValue& p : attributes) spec.attribute(p.name(), p.type(), p.data());
    if (!out_->open(pending_->temp_path(), spec)) {
        error = path + ": cannot create EXR: " + one_line(out_->geterror());
        out_.reset();
        pending_->discard();
        return false;
    }
    return true;
}

bool TiledExrWriter::write_band(int y0, int rows, const float* pixels, std::string& error) {
    if (!out_->write_tiles(0, width_, y0, y0 + rows, 0, 1, OIIO::TypeDesc::FLOAT, pixels)) {
        error = pending_->final_path() + ": write failed: " + one_line(out_->geterror());
        return false;
    }
    return true;
}

bool TiledExrWriter::finish(std::string& error) {
    bool ok = out_->close();
    if (!ok) error = pending_->final_path() + ": close failed: " + one_line(out_->geterror());
    out_.reset();
    if (!ok) {
        pending_->discard();
        return false;
    }
    return pending_->commit(error);
}

void TiledExrWriter::abandon() {
    if (out_) {
        out_->close();
        out_.reset();
    }
    if (pending_) pending_->discard();
}

}  // namespace lrp
