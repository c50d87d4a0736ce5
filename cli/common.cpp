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

CLI::Validator decimal_integer() {
    return CLI::Validator(
        [](std::string& text) {
            long long v;
            return parse_int(text, v) ? std::string() : "\"" + printable(text) + "\" is not a decimal integer";
        },
        "INT");
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& text) {
            double v;
            return parse_double(text, v) ? std::string() : "\"" + printable(text) + "\" is not a finite number";
        },
        "NUMBER");
}

CLI::Validator positive_at_most(double limit) {
    return CLI::Validator(
        [limit](std::string& text) {
            double v;
            if (!parse_double(text, v) || !(v > 0.0) || v > limit) {
                char bound[32];
                std::snprintf(bound, sizeof bound, "%g", limit);
                return "\"" + printable(text) + "\" is not a number above 0 and at most " + bound;
            }
            return std::string();
        },
        "NUMBER");
}

std::vector<std::string> engine_names() {
#ifdef LRP_HAVE_GPU
    return {"fast", "reference", "gpu"};
#else
    return {"fast", "reference"};
#endif
}

}  // namespace lrp::cli
