// SPDX-License-Identifier: BSD-3-Clause
// What a model holds, as `lrpnoise info` prints it and the Python binding's Model.info() returns
// it: one set of figures (a JSON object), and the text made from that object only, so the text
// cannot show a figure the object lacks.
#pragma once

#include <cstdint>
#include <string>

#include <lrp/model.h>

namespace lrp {

// The figures of `model` (which must validate) as a JSON object's text: "file" (`file`, null
// when empty: a model in memory), "kb" (`bytes` / 1024), the analysis (source, input size, J, L,
// Welch block, table, delta scale, default seed), the palette (null for a grey model), each
// channel with its value table, structure and strata, the turbulence (null without). Strings
// hold the model's bytes, invalid UTF-8 replaced.
std::string model_info_json(const Model& model, const std::string& file, uint64_t bytes);

// The text of `lrpnoise info` for the same figures: lines ending in '\n', names escaped
// (printable()).
std::string model_info_text(const Model& model, const std::string& file, uint64_t bytes);

}  // namespace lrp
