// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise export-osl MODEL.lrp -o NAME.osl: the model as one self-contained OSL shader
// (docs/osl.md).
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/text.h"
#include "osl/osl_export.h"
#include <lrp/lrp.h>

namespace lrp::cli {

int run_export_osl(const ExportOslArgs& a) {
    std::string error;
    if (a.named && !valid_shader_name(a.shader_name)) {
        std::fprintf(stderr,
                     "lrpnoise: error: --shader-name \"%s\" is not an OSL identifier (letters, digits and _, "
                     "not a keyword, not starting with lrp_)\n",
                     printable(a.shader_name).c_str());
        return 2;
    }
    if (!check_output_path(a.output, {a.model}, error)) return report_error(error);
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    const std::string name =
        !a.named ? shader_name_from(std::filesystem::path(a.output).stem().string()) : a.shader_name;
    OslShader shader;
    if (!export_osl(model, name, shader, error)) return report_error(a.model + ": " + error);
    if (!write_file_atomic(a.output, shader.source, error)) return report_error(error);
    std::printf("%s: shader %s, %.1f KB of tables, %.1f KB of source\n", printable(a.output).c_str(), name.c_str(),
                double(shader.table_bytes) / 1024.0, double(shader.source.size()) / 1024.0);
    return 0;
}

}  // namespace lrp::cli
