// SPDX-License-Identifier: BSD-3-Clause
#include "tests/support/examples.h"

#include <cstdio>

#include "src/io/image_input.h"

namespace lrp::test {

bool load_example(const std::string& path, Image& image) {
    std::string colorspace, error;
    if (read_example(path, image, colorspace, error)) return true;
    std::fprintf(stderr, "%s\n", error.c_str());
    return false;
}

Image bundled_example(const char* file) {
    Image image;
    if (!load_example(std::string(LRP_DATA_DIR) + "/" + file, image)) return Image{};
    return image;
}

}  // namespace lrp::test
