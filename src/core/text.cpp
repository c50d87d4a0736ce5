// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/text.h"

#include <cstdio>

namespace lrp {

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (unsigned char c : text) {
        switch (c) {
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            case '\\': out += "\\\\"; break;
            default:
                if (c >= 0x20 && c < 0x7f) {
                    out += char(c);
                } else {
                    char hex[5];
                    std::snprintf(hex, sizeof hex, "\\x%02x", c);
                    out += hex;
                }
        }
    }
    return out;
}

std::string one_line(std::string_view message) {
    // Skip leading blank lines: some libraries start their message with one.
    size_t begin = 0;
    while (begin < message.size() && (message[begin] == '\n' || message[begin] == '\r' || message[begin] == ' '))
        ++begin;
    std::string_view line = message.substr(begin);
    line = line.substr(0, line.find('\n'));
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r')) line.remove_suffix(1);
    return line.empty() ? std::string("unknown error") : std::string(line);
}

}  // namespace lrp
