// SPDX-License-Identifier: BSD-3-Clause
// The GLSL sources of this folder as the engine compiles them; the build writes their
// definitions from the files themselves (glsl/CMakeLists.txt), so there is one copy of each.
#pragma once

namespace lrp {

const char* glsl_library_source();  // glsl/lrp.glsl
const char* glsl_compute_source();  // glsl/lrp_render.comp with lrp.glsl pasted where it is included

}  // namespace lrp
