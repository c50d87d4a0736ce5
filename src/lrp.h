// SPDX-License-Identifier: BSD-3-Clause
// lrpnoise: Local Random-Phase noise (Gilet et al. 2014) by example. The public API.
//
//   analyze()         example Image  -> Model           (analysis.h)
//   write_model()     Model          -> .lrp file       (model_io.h)
//   read_model()      .lrp file      -> Model, strictly validated
//   evaluate()        Model, seed, x -> texture value   (evaluate.h; the reference evaluator)
//   render_reference() a pixel grid of a View, parallel (render.h)
//   render_fast()     the same, SIMD + TBB (fast_engine.h); render_fast_block() in the caller's thread
//   prefiltered_params() params of a box-filtered (MIP level) view (prefilter.h)
//
// Conventions: texture space has 1 unit = 1 pixel of the example, y pointing down the image
// rows; values are scene-linear. The texture is a pure function of (model, seed, position).
// Errors are returned (false + one-sentence message), never thrown; no global state.
#pragma once

#include "analysis.h"
#include "evaluate.h"
#include "fast_engine.h"
#include "image.h"
#include "model.h"
#include "model_io.h"
#include "prefilter.h"
#include "render.h"
