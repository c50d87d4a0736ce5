// SPDX-License-Identifier: BSD-3-Clause
// The OSL sources of this folder as the exporter pastes them into a shader; the build writes
// their definitions from the files themselves (osl/CMakeLists.txt), so there is one copy of each.
#pragma once

namespace lrp {

const char* osl_eval_source();      // osl/lrp_eval.h
const char* osl_shader_template();  // osl/lrpnoise.osl.in

}  // namespace lrp
