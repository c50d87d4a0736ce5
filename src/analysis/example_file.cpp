// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/example_file.h"

#include <filesystem>

namespace lrp {

bool analyze_example_file(const Image& image, const std::string& path, AnalysisOptions options, Model& model,
                          std::string& error, std::string* note, std::string* budget) {
    options.source = path.empty() ? std::string() : std::filesystem::path(path).filename().string();
    if (analyze(image, options, model, error, note, budget)) return true;
    if (!path.empty()) error = path + ": " + error;
    return false;
}

}  // namespace lrp
