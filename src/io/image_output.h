// SPDX-License-Identifier: BSD-3-Clause
// An image written through OpenImageIO band by band (one row of tiles or a run of scanlines at a
// time, so a huge image never sits in memory), to a temporary file renamed onto the final path
// only when complete. No wall-clock time is written (OpenImageIO's DateTime): the same inputs
// give the same bytes.
#pragma once

#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>
#include <vector>

#include "src/core/atomic_file.h"

namespace lrp {

class BandedImageWriter {
  public:
    ~BandedImageWriter();  // an unfinished file is removed

    // The render: a tiled float OpenEXR (tile x tile, zip), `attributes` in its header as given.
    bool open_tiled_exr(const std::string& path, int width, int height, const std::vector<std::string>& channel_names,
                        int tile, const OIIO::ParamValueList& attributes, std::string& error);
    // A preview: 8-bit scanlines in the format of the path's extension, tagged sRGB.
    bool open_preview(const std::string& path, int width, int height, int channels, std::string& error);
    // Rows [y0, y0 + rows), full width, interleaved float channels (a tiled file takes whole rows
    // of tiles: y0 a multiple of the tile size, rows = the tile size except at the bottom).
    bool write_band(int y0, int rows, const float* pixels, std::string& error);
    // A tiled file's block [x0, x0 + cols) x [y0, y0 + rows) of whole tiles (x0 and y0 multiples
    // of the tile size; cols and rows too, except at the image's right and bottom edges),
    // interleaved float channels. Blocks go in rows of tiles, left to right.
    bool write_block(int x0, int y0, int cols, int rows, const float* pixels, std::string& error);
    // Closes and renames into place.
    bool finish(std::string& error);
    // Closes and removes the temporary file.
    void abandon();

  private:
    bool open(const std::string& path, const OIIO::ImageSpec& spec, const char* format, std::string& error);
    std::unique_ptr<OIIO::ImageOutput> out_;
    std::unique_ptr<PendingFile> pending_;
    int width_ = 0;
    bool tiled_ = false;
};

// Whether `path` is a finished output of this very render, for --resume: an image of width x
// height with `channels` channels whose int attribute `id_name` is `id` (a frame's or tile's
// number) and string attribute `print_name` is `print` (what its pixels depend on); with
// `whole`, every pixel must also read back (a file cut short is not finished; read a band of
// rows at a time).
bool finished_output(const std::string& path, int width, int height, int channels, const char* id_name, int id,
                     const char* print_name, const std::string& print, bool whole);

}  // namespace lrp
