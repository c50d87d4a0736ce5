// SPDX-License-Identifier: BSD-3-Clause
// Noise by example: from an example image to a Model (docs/method.md, supplement section 3).
// Implemented in src/analysis/.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>

#include <lrp/image.h>
#include <lrp/model.h>

namespace lrp {

struct AnalysisOptions {
    uint32_t cosines = 50;     // J: cosines per local noise, all strata together
    uint32_t strata = 4;       // L
    uint32_t seed = 0;         // stored as the model's default render seed
    uint32_t table_size = 32;  // M: pre-sampled frequencies per sub-stratum (power of two)
    float delta_scale = 1.0f;  // multiplies the Delta rule (eq. M5); 1 is the documented rule
    // r in [0, 1]: share of the energy whose phases are kept; kStructureAuto: chosen for the
    // example by measuring (docs/method.md, section 20), the default.
    double structure = -1.0;
    uint32_t colors = 5;  // K: dominant colours of a colour example (supplement section 2)
    bool grey = false;    // analyse a colour example's luminance only
    // Keep the example's value distribution (eq. M22): analyse the Gaussianised example and
    // store the table that maps the synthesised values back; false: Gaussian output.
    bool histogram = true;
    // How much of the table a grey channel keeps where the random phase carries the example
    // (r = 0; all of it at r = 1): kHistogramAuto, as much as costs the spectrum at most 0.2 dB
    // more than none would (docs/method.md, section 18), the default; 1, all of it; 0..1 forced.
    double histogram_strength = -1.0;
    // Size budget of the model, KB: the structure's raster is coarsened (its finer detail left to
    // the random phase) until the model fits.
    double max_kb = 256.0;
    std::string source;  // example's file name, recorded in the model
    // Set (from another thread): analyze() stops at its next step (a model built, a candidate
    // measured) and fails with "interrupted". Null: runs to the end.
    const std::atomic<bool>* cancel = nullptr;
};

// AnalysisOptions::structure for "choose r for the example".
constexpr double kStructureAuto = -1.0;
// AnalysisOptions::histogram_strength for "as strong as the spectrum allows".
constexpr double kHistogramAuto = -1.0;

// Limits of the options, shared by the CLI's checks and analyze() itself.
constexpr uint32_t kMaxCosines = kMaxModelCosines;
constexpr uint32_t kMaxStrata = 16;
constexpr int kMinInputSide = 16;
constexpr uint32_t kMaxColors = 16;
constexpr double kMaxBudgetKb = 1.0e6;

// The options alone, as analyze() checks them: false with one sentence in `error` naming the
// first out of range. For hosts that check before reading an example (the Python binding).
bool check_analysis_options(const AnalysisOptions& options, std::string& error);

// The peak memory (resident bytes of the whole process) of analysing a w x h example of
// `channels` colour channels (1, or 3 for colour) under `options`, from its size alone: what a
// host checks against its budget before reading the pixels (`analyze --max-memory`). Measured
// (Release, grey and colour, 1024^2 to 4096^2; docs/cli.md, "analyze"): 160 MiB, plus 48 bytes a
// pixel and 8 a pixel and channel, plus for `structure` auto 48 bytes a pixel (the candidates'
// builds) and the texture statistics of at most a 1024 x 1024 window, 360 bytes a pixel of it.
// Over every measurement, by 15-65%.
uint64_t analysis_memory_estimate(int w, int h, int channels, const AnalysisOptions& options);

// Analyses `image` (scene-linear). One channel, or RGB with R = G = B everywhere, or `grey`:
// a luminance (Rec. 709) model with one channel. Otherwise (3 or more channels; beyond RGB
// ignored) a colour model: a palette of at most K colours and two channels, I and v
// (docs/method.md, section 13). Requires both sides >= 16, finite pixels and non-zero variance.
// On success fills `model` (which then validates; model.choice says what `structure` auto chose
// and why) and returns true, and `note` (if given) receives a remark such as a reduced K, and
// `budget` (if given) the model's size against options.max_kb and what the budget gave up (a
// structure raster coarser than the example); otherwise returns false with `error` set to one
// sentence.
bool analyze(const Image& image, const AnalysisOptions& options, Model& model, std::string& error,
             std::string* note = nullptr, std::string* budget = nullptr);

}  // namespace lrp
