// SPDX-License-Identifier: BSD-3-Clause
#include <iostream>

#include "commands.h"

namespace lrp::cli {

int report_error(const std::string& message) {
    std::string line = message.substr(0, message.find('\n'));
    std::cerr << "lrpnoise: error: " << line << "\n";
    return 1;
}

}  // namespace lrp::cli
