// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/colour_spaces.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include "src/core/constants.h"
#include "src/core/text.h"

namespace lrp {

std::string shipped_ocio_config() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path() / ".." / "share" / "lrpnoise" / "ocio" / "config.ocio";
        if (fs::exists(installed, ec)) return fs::weakly_canonical(installed, ec).string();
    }
    // A module loaded into another program (the Python package: lrpnoise/_lrpnoise*.so) carries
    // the config in its own folder, lrpnoise/ocio/; the executable is the host's.
    Dl_info self{};
    if (dladdr(reinterpret_cast<void*>(&shipped_ocio_config), &self) && self.dli_fname) {
        const fs::path beside = fs::path(self.dli_fname).parent_path() / "ocio" / "config.ocio";
        if (fs::path(self.dli_fname) != exe && fs::exists(beside, ec)) return fs::weakly_canonical(beside, ec).string();
    }
    return LRP_SOURCE_OCIO_CONFIG;
}

bool ColourSpaces::load(std::string& error) {
    const char* env = std::getenv("OCIO");
    from_env_ = env && *env;
    path_ = from_env_ ? std::string(env) : shipped_ocio_config();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path_, ec)) {
        error = std::string(from_env_ ? "$OCIO" : "shipped OCIO config") + " " + path_ + ": not a readable file";
        return false;
    }
    config_ = std::make_unique<OIIO::ColorConfig>(path_);
    if (config_->has_error() || config_->getNumColorSpaces() < 1) {
        std::string why = config_->geterror();
        error = std::string(from_env_ ? "$OCIO" : "shipped OCIO config") + " " + path_ +
                ": broken OCIO config: " + one_line(why.empty() ? "no colourspaces" : why);
        return false;
    }
    return true;
}

bool ColourSpaces::has(const std::string& name) const {
    if (name.empty() || !config_) return false;
    for (const std::string& n : config_->getColorSpaceNames()) {
        if (n == name) return true;
        for (const std::string& a : config_->getAliases(n))
            if (a == name) return true;
    }
    return config_->getColorSpaceNameByRole(name) != nullptr;
}

std::string ColourSpaces::scene_linear() const {
    const char* n = config_ ? config_->getColorSpaceNameByRole("scene_linear") : nullptr;
    return n ? n : "linear";
}

bool ColourSpaces::apply(const OIIO::ColorProcessorHandle& p, float* px, size_t count, int stride, int colours) const {
    if (!p) return false;
    if (p->isNoOp() || count == 0) return true;  // OCIO refuses an empty buffer
    // In runs of at most kRun pixels: OIIO counts pixels in an int, and a grey run goes through a
    // small RGB buffer. OCIO reports errors by throwing; none may leave this function.
    constexpr size_t kRun = size_t(1) << 16;
    std::vector<float> rgb(colours == 3 ? 0 : std::min(count, kRun) * 3);
    try {
        for (size_t at = 0; at < count; at += kRun) {
            const size_t n = std::min(kRun, count - at);
            float* run = px + at * size_t(stride);
            if (colours == 3) {
                p->apply(run, int(n), 1, 3, sizeof(float), OIIO::stride_t(stride * sizeof(float)),
                         OIIO::stride_t(n * stride * sizeof(float)));
                continue;
            }
            for (size_t i = 0; i < n; ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = run[i * stride];
            p->apply(rgb.data(), int(n), 1, 3, sizeof(float), 3 * sizeof(float), OIIO::stride_t(n * 3 * sizeof(float)));
            for (size_t i = 0; i < n; ++i) run[i * stride] = luminance(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
        }
    } catch (...) {
        return false;
    }
    return true;
}

bool ColourSpaces::convert(float* px, size_t count, int stride, int colours, const std::string& from,
                           const std::string& to, std::string& error) const {
    if (from == to) return true;
    if (!apply(config_->createColorProcessor(from, to), px, count, stride, colours)) {
        error = "no OCIO transform from \"" + from + "\" to \"" + to + "\" in " + path_;
        return false;
    }
    return true;
}

bool ColourSpaces::to_display(float* px, size_t count, int stride, int colours, std::string& error) const {
    const char* display = config_->getDefaultDisplayName();
    const char* view = display ? config_->getDefaultViewName(display) : nullptr;
    if (!display || !view) return error = path_ + ": the OCIO config has no display", false;
    if (!apply(config_->createDisplayTransform(display, view, scene_linear()), px, count, stride, colours)) {
        error = path_ + ": no OCIO display transform " + display + "/" + view;
        return false;
    }
    return true;
}

}  // namespace lrp
