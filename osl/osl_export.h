// SPDX-License-Identifier: BSD-3-Clause
// The OSL shader of a model (docs/osl.md): osl/lrp_eval.h, the evaluator's OSL mirror, and
// osl/lrpnoise.osl.in, the shader's body, with the model's tables pasted in as parameters with
// literal defaults (Cycles makes no socket of an array parameter, and hosts do not reliably let
// arrays be overridden), so that one .osl file is the whole texture.
#pragma once

#include <cstddef>
#include <string>

#include <lrp/engine.h>
#include <lrp/model.h>

namespace lrp {

// The most bytes of tables (float32 and int32 values) a shader may carry: oslc's time grows with
// the literal arrays, and a shader this large is no longer practical.
constexpr size_t kMaxOslTableBytes = size_t(1) << 20;

// The isotropic footprints the exporter tabulates what a view prepares from its footprint (the
// residual variance, the strata and the structure left out; docs/osl.md, "Filtering"):
// w = 2^(kOslLevelLog2Min + l / kOslLevelSteps), l = 0 .. kOslLevels - 1: the point evaluator's
// levels (lrp/engine.h; its level l + 1 is the exporter's l), between which the shader
// interpolates where the point evaluator takes the nearest.
constexpr int kOslLevelSteps = kPointLevelSteps;
constexpr double kOslLevelLog2Min = -2.0;
static_assert(kPointLevelBase == 0.25f, "kOslLevelLog2Min is log2(kPointLevelBase)");
constexpr int kOslLevels = 14 * kOslLevelSteps + 1;  // up to 2^12 texture units

// True if `name` can name a shader: an OSL identifier that is not a keyword or a reserved name.
bool valid_shader_name(const std::string& name);

// A shader name made from a file's stem: invalid characters become '_', and a leading digit or a
// keyword gets a "lrp_" prefix.
std::string shader_name_from(const std::string& stem);

struct OslShader {
    std::string source;      // the .osl text
    size_t table_bytes = 0;  // bytes of the tables it carries
};

// What export_osl() writes: the shader of `lrpnoise export-osl`, or the function that a MaterialX
// nodedef's genosl implementation names (`lrpnoise export-mtlx`, docs/materialx.md): the same body
// with the nodedef's inputs and outputs as arguments and the tables as local arrays.
enum class OslForm { kShader, kMaterialXFunction };

// The shader (or function) of `model` (which must validate) named `name` (valid_shader_name).
// False and a one-sentence `error` for a model the shader cannot carry: other than one grey
// channel or a palette of two, more than 16 strata a channel, or more than kMaxOslTableBytes of
// tables.
bool export_osl(const Model& model, const std::string& name, OslShader& shader, std::string& error,
                OslForm form = OslForm::kShader);

}  // namespace lrp
