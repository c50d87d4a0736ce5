// SPDX-License-Identifier: BSD-3-Clause
// Loading example images for the tests and report tools.
#pragma once

#include <string>

#include <lrp/image.h>

namespace lrp::test {

// Reads an example through OpenImageIO (scene-linear); on failure prints "PATH: reason" on
// stderr and returns false.
bool load_example(const std::string& path, Image& image);

// A texture bundled in data/ (brick.png, grass.png, gravel.png); an empty image if unreadable.
Image bundled_example(const char* file);

}  // namespace lrp::test
