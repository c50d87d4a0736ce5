// SPDX-License-Identifier: BSD-3-Clause
// The OIIO plugin's file name, `model.lrp?KEY=VALUE&...`: accepted views are within every limit
// (src/io/view_spec.h, rest_arguments.h); refused ones have a one-line reason.
#include <cstdint>
#include <string>

#include "src/io/rest_arguments.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string name(reinterpret_cast<const char*>(data), size);
    std::string path, error;
    lrp::PluginView view;
    if (!lrp::parse_plugin_name(name, path, view, error)) {
        if (error.empty()) __builtin_trap();
        return 0;
    }
    const lrp::ViewRequest& v = view.view;
    if (!lrp::valid_side(v.width) || !lrp::valid_side(v.height) || view.tile < 1 || view.tile > lrp::kMaxTile ||
        !(v.seed == -1 || lrp::valid_seed(v.seed)) || !lrp::valid_scale(v.scale) ||
        !lrp::valid_turbulence(v.turbulence) || !lrp::within_reach(v) ||
        lrp::mip_chain_tiles(v.width, v.height, view.tile) > lrp::kMaxViewTiles || path.find('?') != std::string::npos)
        __builtin_trap();
    return 0;
}
