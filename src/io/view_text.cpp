// SPDX-License-Identifier: BSD-3-Clause
#include "src/io/view_text.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace lrp {

bool parse_int(const std::string& s, long long& v) {
    if (s.empty() || s.size() > 18) return false;
    for (char c : s)
        if (c < '0' || c > '9') return false;
    v = std::atoll(s.c_str());
    return true;
}

bool parse_double(const std::string& s, double& v) {
    // from_chars, not strtod: the same in every locale (a host program may have set a decimal
    // comma), no leading blanks, no hex.
    const char* begin = s.data();
    const char* end = s.data() + s.size();
    if (begin != end && *begin == '+') ++begin;
    double d = 0;
    const auto [ptr, ec] = std::from_chars(begin, end, d);
    if (ec != std::errc() || ptr != end || begin == end || !std::isfinite(d)) return false;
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

bool parse_filter(const std::string& text, Filter& filter) {
    for (Filter f : {Filter::None, Filter::Box})
        if (text == filter_name(f)) return filter = f, true;
    return false;
}

const char* filter_name(Filter filter) { return filter == Filter::None ? "none" : "box"; }

}  // namespace lrp
