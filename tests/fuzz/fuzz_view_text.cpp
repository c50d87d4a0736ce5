// SPDX-License-Identifier: BSD-3-Clause
// The text forms of a view (src/io/view_text.h), shared by the CLI's options and the plugin:
// each parser takes the whole text or nothing, leaves its output untouched on failure, and what
// it accepts is in range and prints back to a text it accepts again with the same value.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "src/io/view_text.h"

namespace {

void check(bool ok) {
    if (!ok) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    long long i = -7, w = -7, h = -7;
    if (lrp::parse_int(text, i)) {
        check(i >= 0);
        long long back = -1;
        check(lrp::parse_int(std::to_string(i), back) && back == i);
    } else {
        check(i == -7);
    }
    double d = -7.5;
    if (lrp::parse_double(text, d)) {
        check(std::isfinite(d));
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.17g", d);
        double back = 0;
        check(lrp::parse_double(buf, back) && back == d);
    } else {
        check(d == -7.5);
    }
    if (lrp::parse_size(text, w, h))
        check(w >= 0 && h >= 0);
    else
        check(w == -7 && h == -7);
    double x = -7.5, y = -7.5;
    if (lrp::parse_pair(text, x, y))
        check(std::isfinite(x) && std::isfinite(y));
    else
        check(x == -7.5 && y == -7.5);
    lrp::Layer layer = lrp::Layer::All;
    if (lrp::parse_layer(text, layer)) check(text == lrp::layer_name(layer));
    lrp::Filter filter = lrp::Filter::Box;
    if (lrp::parse_filter(text, filter)) check(text == lrp::filter_name(filter));
    return 0;
}
