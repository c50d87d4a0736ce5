// SPDX-License-Identifier: BSD-3-Clause
#include "osl/materialx_export.h"

#include <cstdint>
#include <cstdio>

#include "src/core/text.h"

namespace lrp {

namespace {

// Text for an XML attribute value (between double quotes).
std::string attribute(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            default: out += c;
        }
    }
    return out;
}

// An XML comment cannot hold "--".
std::string comment(std::string s) {
    for (size_t at = s.find("--"); at != std::string::npos; at = s.find("--", at)) s.replace(at, 2, "- -");
    return s;
}

std::string number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

}  // namespace

bool export_materialx(const Model& model, const std::string& name, const std::string& osl_file, MaterialXNode& out,
                      std::string& error) {
    if (!valid_shader_name(name))
        return error =
                   "\"" + name +
                   "\" cannot name a node (a letter or _, then letters, digits or _; not an OSL keyword, not starting lrp_)",
               false;
    const std::string node = "lrpnoise_" + name;
    const std::string function = "mx_" + node;
    if (!export_osl(model, function, out.function, error, OslForm::kMaterialXFunction)) return false;
    out.node = node;
    const std::string of = model.source.empty() ? std::string("a model") : "a model of " + printable(model.source);
    // The inputs in the order of the function's arguments (osl/lrpnoise.osl.in), then the outputs:
    // MaterialX's OSL generator calls the function with them in the nodedef's order.
    std::string d;
    d += "<?xml version=\"1.0\"?>\n";
    d += "<!-- SPDX-License-Identifier: BSD-3-Clause -->\n";
    d += "<!-- Written by lrpnoise export-mtlx (docs/materialx.md) from " + comment(of) + " (identity " +
         model_identity(model) + "). -->\n";
    d += "<materialx version=\"1.39\">\n";
    d += "  <nodedef name=\"ND_" + node + "\" node=\"" + node + "\" nodegroup=\"texture2d\" doc=\"" +
         attribute("lrpnoise texture (Local Random-Phase noise) of " + of) + "\">\n";
    d += "    <input name=\"texcoord\" type=\"vector2\" defaultgeomprop=\"UV0\" doc=\"Where to read the texture\" />\n";
    d += "    <input name=\"scale\" type=\"float\" value=\"" + number(model.input_width) +
         "\" uimin=\"0.0\" doc=\"Texture units (pixels of the example) per unit of texcoord: the default shows the "
         "example once per UV unit\" />\n";
    d += "    <input name=\"origin\" type=\"vector2\" value=\"0.0, 0.0\" doc=\"The texcoord that maps to texture "
         "position (0, 0)\" />\n";
    d += "    <input name=\"seed\" type=\"integer\" value=\"" + std::to_string(int32_t(model.seed)) +
         "\" doc=\"Which texture of the model: any integer\" />\n";
    d += "    <input name=\"layer\" type=\"integer\" value=\"0\" enum=\"all,noise,structure,structure+shift\" "
         "enumvalues=\"0,1,2,3\" uniform=\"true\" doc=\"All: the texture; or one of its layers\" />\n";
    d += "    <input name=\"turbulence\" type=\"float\" value=\"0.0\" uimin=\"0.0\" doc=\"How far the structure is "
         "displaced by turbulence, texture units\" />\n";
    d += "    <input name=\"filter\" type=\"boolean\" value=\"true\" uniform=\"true\" doc=\"Filter the texture over "
         "the footprint of texcoord's derivatives\" />\n";
    d += "    <input name=\"bumpstrength\" type=\"float\" value=\"1.0\" uimin=\"0.0\" doc=\"Height units per texture "
         "unit of the bump that normal follows\" />\n";
    d += "    <output name=\"out\" type=\"color3\" doc=\"The texture, scene-linear RGB\" />\n";
    d += "    <output name=\"height\" type=\"float\" doc=\"The height a bump follows (a grey model's value, a colour "
         "model's palette index)\" />\n";
    d += "    <output name=\"normal\" type=\"vector3\" doc=\"The shading normal N bumped by the height's analytic "
         "gradient\" />\n";
    d += "  </nodedef>\n";
    d += "  <implementation name=\"IM_" + node + "_genosl\" nodedef=\"ND_" + node + "\" target=\"genosl\" file=\"" +
         attribute(osl_file) + "\" function=\"" + function + "\" />\n";
    d += "</materialx>\n";
    out.document = std::move(d);
    return true;
}

}  // namespace lrp
