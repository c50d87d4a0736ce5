// SPDX-License-Identifier: BSD-3-Clause
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>

#include "commands.h"

namespace lrp::cli {

int report_error(const std::string& message) {
    std::string line = message.substr(0, message.find('\n'));
    std::cerr << "lrpnoise: error: " << line << "\n";
    return 1;
}

namespace {

bool parse_int(const std::string& s, long long& v) {
    if (s.empty() || s.size() > 18) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    v = std::atoll(s.c_str());
    return true;
}

bool parse_double(const std::string& s, double& v) {
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    v = std::strtod(s.c_str(), &end);
    return errno == 0 && end == s.c_str() + s.size() && std::isfinite(v);
}

}  // namespace

bool parse_size(const std::string& text, long long& width, long long& height) {
    size_t x = text.find_first_of("xX");
    if (x == std::string::npos) return false;
    return parse_int(text.substr(0, x), width) && parse_int(text.substr(x + 1), height);
}

bool parse_pair(const std::string& text, double& x, double& y) {
    size_t comma = text.find(',');
    if (comma == std::string::npos) return false;
    return parse_double(text.substr(0, comma), x) && parse_double(text.substr(comma + 1), y);
}

bool parse_layer(const std::string& text, Layer& layer) {
    for (Layer l : {Layer::Noise, Layer::Structure, Layer::StructureShift, Layer::All})
        if (text == layer_name(l)) return layer = l, true;
    return false;
}

const char* layer_name(Layer layer) {
    switch (layer) {
        case Layer::Noise: return "noise";
        case Layer::Structure: return "structure";
        case Layer::StructureShift: return "structure+shift";
        case Layer::All: return "all";
    }
    return "all";
}

}  // namespace lrp::cli
