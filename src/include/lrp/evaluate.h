// SPDX-License-Identifier: BSD-3-Clause
// The evaluator's contract: what a user asks for (EvalParams), what is prepared from it once per
// view (EvalPlan, built by prepare_evals() only), and the reference evaluator, the ground truth
// that the fast engine, the GLSL and OSL mirrors and the renderer are tested against (the golden
// vectors in tests/ref/). Implemented in src/eval/; it links without the fast engine.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include <lrp/model.h>

namespace lrp {

// Which part of the texture to evaluate (the columns of the supplement's fig. 1).
enum class Layer {
    Noise,           // mean + random-phase noise only
    Structure,       // mean + n_R, periodic with the example's size
    StructureShift,  // mean + n_R with random shifting (periodicity broken)
    All,             // mean + n_R with random shifting + random-phase noise: the texture n
};

// The prefilter of a coarse pixel: a Gaussian whose variance per axis is that of a box of x by y
// texture units (eq. M17). 0 on both axes: point samples.
struct Footprint {
    float x = 0, y = 0;
    bool active() const { return x > 0.0f || y > 0.0f; }
};

// The footprint a pixel of scale_x by scale_y texture units needs beyond the example's own
// pixel (eq. M20, docs/method.md): sqrt(max(0, s^2 - 1)) per axis. A texture unit is one pixel of
// the example, whose values already average it, so a pixel of scale s averages s^2 such samples
// per axis, a variance of (s^2 - 1) / 12 more: no filter at s <= 1, and exactly the variance of a
// box-downsampled finer level at every MIP level.
Footprint pixel_footprint(double scale_x, double scale_y);

// What a user asks for: a pure function of these, the model and the position is the texture.
struct EvalParams {
    uint32_t seed = 0;
    Layer layer = Layer::All;
    float turbulence = 0;  // sigma, texture units: n_R is read at x + sigma n_T(x) (eq. M13)
    Footprint footprint;   // prefilter (MIP levels, filtered renders); none by default
};

// n_R filtered under a footprint (eq. M19), defined in src/eval/structure_table.h.
struct StructureTable;

// What prepare_evals() derives from EvalParams for one model: per-view tables every engine and
// mirror reads instead of recomputing them per point. Immutable once built, so threads share it.
// A default-constructed plan is the prepared form of default EvalParams (no footprint).
struct EvalPlan {
    EvalParams params;
    // The shape (plan_fits) of the model prepare_evals() made it for; 0: a default plan, which
    // fits every model.
    uint64_t model_shape = 0;
    // Per channel, the variance the footprint removes; a colour model integrates its palette over
    // it (eq. M18). 0 without a footprint.
    float residual_variance[kMaxChannels] = {};
    // Per channel, n_R filtered under the footprint where its blocks are too small to attenuate
    // one by one (eq. M19); null elsewhere.
    std::shared_ptr<const StructureTable> structure_table[kMaxChannels];
    // Per channel, K (eq. M17) of each table entry of each random-phase cosine under the
    // footprint, [k * table_size + e]; null without a footprint.
    std::shared_ptr<const std::vector<float>> entry_attenuation[kMaxChannels];
    // Per channel, bit s set: stratum s is left out under the footprint (eqs. M17, M19).
    uint64_t skipped_strata[kMaxChannels] = {};
    // Per channel, true: the structure is left out under the footprint (eq. M19).
    bool structure_left_out[kMaxChannels] = {};
    // Per channel with a value table (eq. M22), under a footprint: the table's expectation over
    // the residual variance (eq. M23), plus value_offset[c], which keeps the mean of the
    // point-sampled texture where the structure's detail is not Gaussian; null elsewhere, where the
    // model's table is read.
    std::shared_ptr<const ValueTable> value_table[kMaxChannels];
    float value_offset[kMaxChannels] = {};
    // The same for a palette's coordinate tables, one per colour (null: the model's).
    std::shared_ptr<const std::vector<ValueTable>> coordinate_tables;
};

// The one function that prepares views: `base` with each footprint of `footprints` in turn (a
// MIP chain shares one FFT of the structure's period). `model` must validate; the plans are
// valid for that model only. `value_tables` false leaves out the smoothed value tables (eq.
// M23; EvalPlan::value_table, coordinate_tables), the costliest part for a colour model: for a
// caller that reads the plans' variances and flags only (the OSL exporter), not for evaluation.
std::vector<EvalPlan> prepare_evals(const Model& model, const EvalParams& base,
                                    const std::vector<Footprint>& footprints, bool value_tables = true);
// prepare_evals() of one view, with params.footprint.
EvalPlan prepare_eval(const Model& model, const EvalParams& params);

// Whether `plan` was prepared for a model of `model`'s shape (its channels, their strata,
// structure rasters and value tables, its palette, its cosines and table size), which its tables
// are indexed by; a default plan fits every model. The evaluators assert it (LRP_ASSERT,
// src/core/assert.h) where assertions are on.
bool plan_fits(const Model& model, const EvalPlan& plan);

// The height a bump map follows and its analytic gradient (texture units): the value of a grey
// model, the palette index channel I of a colour model (continuous, sorted by luminance).
struct HeightSample {
    float height = 0, dx = 0, dy = 0;
};

// Largest |texture coordinate| the evaluator serves: cell indices stay in int32 for the smallest
// Delta (0.5), with room to spare.
constexpr double kMaxTextureCoordinate = 1.0e9;

// The reference evaluator. The rendered value at texture position (x, y) (1 unit = 1 example
// pixel, y down the rows) into out[0 .. model.output_channels()): the channels of a grey model,
// the palette colour (R, G, B) of a colour model; and, if `height` is not null, the height and
// its gradient. A pure function of (model, plan.params, x, y). `model` must validate and `plan`
// come from prepare_evals() for it.
void evaluate(const Model& model, const EvalPlan& plan, double x, double y, float* out, HeightSample* height = nullptr);

// One channel at (x, y), mean included; `gradient`, if not null, receives d/dx and d/dy.
float evaluate_channel(const Model& model, const EvalPlan& plan, uint32_t channel, double x, double y,
                       float* gradient = nullptr);

// ---- Pixel grids

// Extra planes a render writes after the model's output channels, in this order.
struct Aovs {
    bool height = false;    // "height": HeightSample::height
    bool gradient = false;  // "gradient.X", "gradient.Y": its gradient, per texture unit
};

// Pixel (i, j) of a view shows the texture at origin + ((i + 0.5) scale_x, (j + 0.5) scale_y).
struct View {
    double origin_x = 0, origin_y = 0;
    double scale_x = 1, scale_y = 1;  // texture units per pixel, per axis
    EvalPlan plan;                    // seed, layer, turbulence, footprint, prepared
    Aovs aovs;
};

// Interleaved floats per pixel of a render of `view`: the model's output channels, then the AOVs.
uint32_t view_channels(const Model& model, const View& view);

// Texture coordinate of pixel index i (one axis).
inline double pixel_to_texture(double origin, double scale, int64_t i) { return origin + (double(i) + 0.5) * scale; }

// Renders pixels [x0, x0 + w) x [y0, y0 + h) of `view` with the reference evaluator into `out`
// (view_channels() interleaved floats per pixel, row stride w of them), in parallel over tiles of
// `tile` px on the calling TBB arena. Every pixel is computed independently: the result does not
// depend on the tiling, the region or the thread count. If `cancel` becomes true, remaining tiles
// are skipped (their pixels are left as they were).
void render_reference(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out,
                      int tile = 64, const std::atomic<bool>* cancel = nullptr);

}  // namespace lrp
