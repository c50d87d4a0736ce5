// SPDX-License-Identifier: BSD-3-Clause
// An 8-bit display-referred preview (any format OIIO writes by extension, PNG in practice),
// written band by band as scanlines, to a temporary file renamed when complete.
#pragma once

#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>

#include "atomic_file.h"

namespace lrp {

class PreviewWriter {
  public:
    ~PreviewWriter();  // an unfinished file is removed
    bool open(const std::string& path, int width, int height, int channels, std::string& error);
    // Rows [y0, y0 + rows), full width, display-referred floats in [0, 1] (clamped, rounded).
    bool write_band(int y0, int rows, const float* pixels, std::string& error);
    bool finish(std::string& error);
    void abandon();

  private:
    std::unique_ptr<OIIO::ImageOutput> out_;
    std::unique_ptr<PendingFile> pending_;
    int width_ = 0, channels_ = 0;
};

}  // namespace lrp
