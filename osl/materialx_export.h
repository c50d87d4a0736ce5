// SPDX-License-Identifier: BSD-3-Clause
// A model as a MaterialX node (docs/materialx.md): a document with its nodedef (the shader's
// inputs, and the outputs out, height and normal) and a genosl implementation, the function form
// of the exported shader (osl_export.h, OslForm::kMaterialXFunction) in a file beside it.
#pragma once

#include <string>

#include <lrp/model.h>

#include "osl/osl_export.h"

namespace lrp {

struct MaterialXNode {
    std::string node;      // the node's category: lrpnoise_<name>
    std::string document;  // the .mtlx text
    OslShader function;    // the genosl implementation's source
};

// The node of `model` (which must validate) named lrpnoise_<name> (`name`: valid_shader_name),
// whose implementation names the file `osl_file` (a file name, resolved by the host's source-code
// search path, usually the document's folder). False and a one-sentence `error` where
// export_osl() refuses the model.
bool export_materialx(const Model& model, const std::string& name, const std::string& osl_file, MaterialXNode& out,
                      std::string& error);

}  // namespace lrp
