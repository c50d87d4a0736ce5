// SPDX-License-Identifier: BSD-3-Clause
#include "view_text.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace lrp {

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
    const double d = std::strtod(s.c_str(), &end);
    if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(d)) return false;
    v = d;
    return true;
}

bool parse_size(const std::string& text, long long& width, long long& height) {
    size_t x = text.find_first_of("xX");
    if (x == std::string::npos) return false;
    long long w, h;
    if (!parse_int(text.substr(0, x), w) || !parse_int(text.substr(x + 1), h)) return false;
    width = w, height = h;
    return true;
}

bool parse_pair(const std::string& text, double& x, double& y) {
    size_t comma = text.find(',');
    if (comma == std::string::npos) return false;
    double a, b;
    if (!parse_double(text.substr(0, comma), a) || !parse_double(text.substr(comma + 1), b)) return false;
    x = a, y = b;
    return true;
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

}  // namespace lrp
