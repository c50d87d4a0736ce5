// SPDX-License-Identifier: BSD-3-Clause
// Colourspaces through OpenColorIO (via OpenImageIO's ColorConfig): $OCIO when it is set, else
// the config shipped with lrpnoise (data/ocio/config.ocio; OCIO 2.1 has no built-in configs).
#pragma once

#include <OpenImageIO/color.h>

#include <memory>
#include <string>

namespace lrp {

// Path of the shipped OCIO config: installed beside the executable (../share/lrpnoise/ocio), or
// in the folder of the module holding this code (ocio/: the installed Python package), or, in a
// build tree, in the source tree's data/ocio.
std::string shipped_ocio_config();

class ColourSpaces {
  public:
    // Loads the config. False with a one-line `error` naming the config when it is broken.
    bool load(std::string& error);
    const std::string& config_path() const { return path_; }
    bool from_environment() const { return from_env_; }

    // True if `name` is a colourspace (or alias, or role) of the config.
    bool has(const std::string& name) const;
    // The name of the scene_linear role (the analysis and render space).
    std::string scene_linear() const;

    // Converts the first `colours` (1 or 3) of each pixel's `stride` interleaved floats, for
    // `count` pixels, in place; the other channels (AOVs: data, not colour) stay as they are. A
    // grey pixel goes through the transform as (v, v, v). False with `error` if no processor
    // exists.
    bool convert(float* pixels, size_t count, int stride, int colours, const std::string& from, const std::string& to,
                 std::string& error) const;
    // Scene-linear to the config's default display and view (display-referred), in place.
    bool to_display(float* pixels, size_t count, int stride, int colours, std::string& error) const;

    OIIO::ColorConfig* config() const { return config_.get(); }

  private:
    bool apply(const OIIO::ColorProcessorHandle& p, float* pixels, size_t count, int stride, int colours) const;
    std::unique_ptr<OIIO::ColorConfig> config_;
    std::string path_;
    bool from_env_ = false;
};

}  // namespace lrp
