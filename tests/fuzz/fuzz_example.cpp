// SPDX-License-Identifier: BSD-3-Clause
// The example reader's conversion (src/io/image_input.h): a header's layout decides the kept
// channels and refuses what cannot be an example before any pixel is allocated; the kept
// channels go through OCIO from any colourspace the config names, whatever the values (NaN,
// infinities, huge numbers) and the stride.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <OpenImageIO/color.h>

#include "src/io/colour_spaces.h"
#include "src/io/image_input.h"

namespace {

struct Input {
    const uint8_t* data;
    size_t size;
    template <class T>
    T take() {
        T v{};
        const size_t n = std::min(sizeof v, size);
        std::memcpy(&v, data, n);
        data += n, size -= n;
        return v;
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static lrp::ColourSpaces spaces;
    static std::vector<std::string> names;
    if (names.empty()) {
        std::string error;
        if (!spaces.load(error)) __builtin_trap();
        for (int i = 0; i < spaces.config()->getNumColorSpaces(); ++i)
            names.push_back(spaces.config()->getColorSpaceNameByIndex(i));
        names.push_back("no such space");
    }
    Input in{data, size};
    lrp::ExampleLayout layout;
    layout.width = in.take<int32_t>();
    layout.height = in.take<int32_t>();
    layout.depth = in.take<int8_t>();
    layout.nchannels = in.take<int8_t>();
    layout.alpha_channel = in.take<int8_t>();
    layout.is_float = in.take<uint8_t>() & 1;
    const uint64_t max_pixels = in.take<uint16_t>();
    int kept = 0;
    std::string error;
    if (!lrp::example_channels(layout, max_pixels, kept, error)) {
        if (error.empty()) __builtin_trap();
        return 0;
    }
    if (kept != 1 && kept != 3) __builtin_trap();
    if (uint64_t(layout.width) * uint64_t(layout.height) > max_pixels) __builtin_trap();
    // The kept channels of as many pixels as the input holds, converted in place.
    const std::string& from = names[in.take<uint8_t>() % names.size()];
    const size_t count = std::min<size_t>(in.size / (sizeof(float) * size_t(kept)), max_pixels);
    std::vector<float> pixels(count * size_t(kept));
    if (!pixels.empty()) std::memcpy(pixels.data(), in.data, pixels.size() * sizeof(float));
    spaces.convert(pixels.data(), count, kept, kept, from, spaces.scene_linear(), error);
    return 0;
}
