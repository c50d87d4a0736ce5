// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise: Local Random-Phase noise (Gilet et al. 2014) by example. The public C++ API, one
// header per layer of the library (link lrp::lrp for all of them):
//
//   lrp/image.h     Image: a float image, what the analysis takes
//   lrp/model.h     Model; validate_model(); read_model() / write_model(): the .lrp file  (core)
//   lrp/analysis.h  analyze(): example Image -> Model                                    (analysis)
//   lrp/evaluate.h  EvalParams -> prepare_eval() -> EvalPlan; evaluate(): the reference
//                   evaluator, value and gradient; View and render_reference()           (eval)
//   lrp/engine.h    render_fast(), render_fast_block(): SIMD + TBB; the ISA dispatcher    (engine)
//
// Conventions: texture space has 1 unit = 1 pixel of the example, y pointing down the image
// rows; values are scene-linear. The texture is a pure function of (model, seed, position, and
// the prefilter's footprint). Errors are returned (false + one-sentence message), never thrown;
// no global state but the instruction-set choice.
#pragma once

#include <lrp/analysis.h>
#include <lrp/engine.h>
#include <lrp/evaluate.h>
#include <lrp/image.h>
#include <lrp/model.h>
