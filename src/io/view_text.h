// SPDX-License-Identifier: BSD-3-Clause
// The text forms of a view's parameters, shared by the CLI's options and the OIIO plugin's REST
// arguments, so that `render --size 64x64 --layer noise` and `model.lrp?RES=64x64&LAYER=noise`
// accept exactly the same spellings. Each parser is strict: true only if the whole text has the
// form, and the output is untouched otherwise.
#pragma once

#include <string>

#include <lrp/evaluate.h>

namespace lrp {

// Decimal digits only (no sign, at most 18 of them).
bool parse_int(const std::string& text, long long& value);
// A finite decimal number (optional sign, fraction, exponent), the whole text, in any locale.
bool parse_double(const std::string& text, double& value);
// "WxH" (or "WXH"): two parse_int.
bool parse_size(const std::string& text, long long& width, long long& height);
// "X,Y": two parse_double.
bool parse_pair(const std::string& text, double& x, double& y);
// "noise", "structure", "structure+shift" or "all".
bool parse_layer(const std::string& text, Layer& layer);
const char* layer_name(Layer layer);

// How a pixel samples the texture: "box" filters its footprint (eq. M20), "none" point-samples.
enum class Filter { None, Box };
bool parse_filter(const std::string& text, Filter& filter);
const char* filter_name(Filter filter);

}  // namespace lrp
