// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise export-mtlx MODEL.lrp -o NAME.mtlx: the model as a MaterialX node, its nodedef in
// NAME.mtlx and its genosl implementation in NAME_genosl.osl beside it (docs/materialx.md).
#include <cstdio>
#include <filesystem>

#include "cli/commands.h"
#include "src/core/atomic_file.h"
#include "src/core/text.h"
#include "osl/materialx_export.h"
#include <lrp/lrp.h>

namespace lrp::cli {

int run_export_mtlx(const ExportMtlxArgs& a) {
    std::string error;
    if (a.named && !valid_shader_name(a.node_name)) {
        std::fprintf(stderr,
                     "lrpnoise: error: --node-name \"%s\" is not an OSL identifier (letters, digits and _, "
                     "not a keyword, not starting with lrp_)\n",
                     printable(a.node_name).c_str());
        return 2;
    }
    const std::filesystem::path output(a.output);
    if (output.extension() != ".mtlx") return report_usage("-o " + a.output + ": a MaterialX document ends in .mtlx");
    const std::string stem = output.stem().string();
    const std::string osl_name = stem + "_genosl.osl";
    const std::string osl_path = (output.parent_path() / osl_name).string();
    if (!check_output_path(a.output, {a.model}, error)) return report_error(error);
    if (!check_output_path(osl_path, {a.model}, error)) return report_error(error);
    Model model;
    if (!read_model(a.model, model, error)) return report_error(error);
    const std::string name = !a.named ? shader_name_from(stem) : a.node_name;
    MaterialXNode node;
    if (!export_materialx(model, name, osl_name, node, error)) return report_error(a.model + ": " + error);
    // The implementation first: a document never names a file that is not there.
    if (!write_file_atomic(osl_path, node.function.source, error)) return report_error(error);
    if (!write_file_atomic(a.output, node.document, error)) return report_error(error);
    std::printf("%s: node %s, implementation %s (%.1f KB of tables, %.1f KB of source)\n", printable(a.output).c_str(),
                node.node.c_str(), printable(osl_path).c_str(), double(node.function.table_bytes) / 1024.0,
                double(node.function.source.size()) / 1024.0);
    return 0;
}

}  // namespace lrp::cli
