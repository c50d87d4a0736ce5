// SPDX-License-Identifier: BSD-3-Clause
// analyze() of an example read from a file, as `lrpnoise analyze` and the Python binding's
// analyze() call it: the model records the file's name, and errors name the file.
#pragma once

#include <string>

#include <lrp/analysis.h>

namespace lrp {

// analyze(image, options, ...) with options.source set to the name (no folder) of `path`, and an
// error prefixed "PATH: ". An empty `path` (pixels from memory) records no source and adds no
// prefix.
bool analyze_example_file(const Image& image, const std::string& path, AnalysisOptions options, Model& model,
                          std::string& error, std::string* note = nullptr, std::string* budget = nullptr);

}  // namespace lrp
