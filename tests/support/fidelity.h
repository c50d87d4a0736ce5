// SPDX-License-Identifier: BSD-3-Clause
// The fidelity measurement of the test suite: analyse, render, compare PSDs (LSD) and variance,
// beside the ideal random-phase texture measured the same way.
#pragma once

#include <vector>

#include <lrp/analysis.h>
#include <lrp/evaluate.h>
#include <lrp/image.h>

namespace lrp::test {

struct Fidelity {
    double lsd_db = 0;          // ours against the reference PSD
    double ideal_lsd_db = 0;    // spot noise of the input against the same reference
    double variance_ratio = 0;  // variance of ours / variance of the input
    double model_kb = 0;        // size of the encoded model
    double render_seconds = 0;  // fast engine, all threads
};

// Channel 0 of the render of pixels [0, w) x [0, h) at scale 1 from the origin, by the fast
// engine (the default one; src/engine/fast_engine_test.cpp pins it to the reference evaluator).
std::vector<float> render_channel0(const Model& model, const EvalParams& params, int w, int h);

// Channel 0 of an image as a plain vector.
std::vector<float> channel0(const Image& image);

// `input` is analysed (1 channel); the reference PSD is that of `truth` (a large realisation of
// the same process) or, if null, of `input`. Renders render_size^2 at the origin with seed 1.
Fidelity measure_fidelity(const Image& input, const Image* truth, const AnalysisOptions& options, int render_size);

}  // namespace lrp::test
