// SPDX-License-Identifier: BSD-3-Clause
// A tiled float EXR written through OpenImageIO band by band (one row of tiles at a time, so a
// huge image never sits in memory), to a temporary file that is renamed onto the final path only
// when complete.
#pragma once

#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>
#include <vector>

#include "atomic_file.h"

namespace lrp {

class TiledExrWriter {
  public:
    TiledExrWriter();
    ~TiledExrWriter();  // an unfinished file is removed

    // `attributes` go into the header as they are (name, type, value).
    bool open(const std::string& path, int width, int height,
              const std::vector<std::string>& channel_names, int tile,
              const OIIO::ParamValueList& attributes, std::string& error);
    int tile() const { return tile_; }
    // Writes rows [y0, y0 + rows) (y0 a multiple of the tile size; rows = tile except at the
    // bottom); `pixels` holds those rows, full width, interleaved channels.
    bool write_band(int y0, int rows, const float* pixels, std::string& error);
    // Closes and renames into place.
    bool finish(std::string& error);
    // Closes and removes the temporary file.
    void abandon();

  private:
    std::unique_ptr<OIIO::ImageOutput> out_;
    std::unique_ptr<PendingFile> pending_;
    int width_ = 0, height_ = 0, channels_ = 0, tile_ = 64;
};

}  // namespace lrp
