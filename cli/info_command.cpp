// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise info MODEL.lrp: what a model holds.
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "cli/gpu_run.h"
#include "src/core/model_info.h"
#include <lrp/lrp.h>

namespace lrp::cli {

int run_info(const InfoArgs& a) {
    std::string error;
    if (a.gpu) {
        std::string text;
        if (!gpu_device_lines(text, error)) return report_error(error);
        std::printf("EGL devices:\n%s", text.c_str());
        if (a.model.empty()) return 0;
    }
    if (a.model.empty()) {
        std::fprintf(stderr, "lrpnoise: error: info: a model file is required (or --gpu)\n");
        return 2;
    }
    Model m;
    if (!read_model(a.model, m, error)) return report_error(error);
    std::error_code ec;
    const auto bytes = std::filesystem::file_size(a.model, ec);
    std::fputs(model_info_text(m, a.model, uint64_t(bytes)).c_str(), stdout);
    return 0;
}

}  // namespace lrp::cli
