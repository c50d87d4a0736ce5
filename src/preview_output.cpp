// SPDX-License-Identifier: BSD-3-Clause
#include "preview_output.h"

#include "image_input.h"

namespace lrp {

PreviewWriter::~PreviewWriter() { abandon(); }

bool PreviewWriter::open(const std::string& path, int width, int height, int channels,
                         std::string& error) {
    pending_ = std::make_unique<PendingFile>(path);
    out_ = OIIO::ImageOutput::create(path);
    if (!out_) return error = path + ": OpenImageIO cannot write this format", false;
    width_ = width;
    channels_ = channels;
    OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (!out_->open(pending_->temp_path(), spec)) {
        error = path + ": cannot create preview: " + one_line(out_->geterror());
        out_.reset();
        pending_->discard();
        return false;
    }
    return true;
}

bool PreviewWriter::write_band(int y0, int rows, const float* pixels, std::string& error) {
    if (!out_->write_scanlines(y0, y0 + rows, 0, OIIO::TypeDesc::FLOAT, pixels)) {
        error = pending_->final_path() + ": write failed: " + one_line(out_->geterror());
        return false;
    }
    return true;
}

bool PreviewWriter::finish(std::string& error) {
    bool ok = out_->close();
    if (!ok) error = pending_->final_path() + ": close failed: " + one_line(out_->geterror());
    out_.reset();
    if (!ok) {
        pending_->discard();
        return false;
    }
    return pending_->commit(error);
}

void PreviewWriter::abandon() {
    if (out_) {
        out_->close();
        out_.reset();
    }
    if (pending_) pending_->discard();
}

}  // namespace lrp
