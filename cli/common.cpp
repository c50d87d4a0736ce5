// SPDX-License-Identifier: BSD-3-Clause
#include <cstdio>
#include <iostream>

#include "cli/commands.h"
#include "src/core/text.h"
#include "src/io/view_text.h"

namespace lrp::cli {

int report_error(const std::string& message) {
    // Escaped whole: a file or channel name with a newline stays on the one line.
    std::cerr << "lrpnoise: error: " << printable(message) << "\n";
    return 1;
}

int report_usage(const std::string& message) {
    report_error(message);
    return 2;
}

std::vector<std::string> engine_names() {
#ifdef LRP_HAVE_GPU
    return {"fast", "reference", "gpu"};
#else
    return {"fast", "reference"};
#endif
}

}  // namespace lrp::cli
