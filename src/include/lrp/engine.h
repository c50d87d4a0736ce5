// SPDX-License-Identifier: BSD-3-Clause
// The fast engine (docs/engine.md): the same texture as the reference evaluator, computed per
// tile with SIMD kernels and TBB. Everything that does not depend on the pixel is done once per
// tile and cell: the cosine of an affine function over a pixel grid factors into a column phasor
// times a row phasor, and the window is separable, so each term costs 2 FMAs per pixel.
// Implemented in src/engine/.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include <lrp/evaluate.h>

namespace lrp {

// Same contract as render_reference (lrp/evaluate.h): pixels [x0, x0 + w) x [y0, y0 + h) of
// `view`, view_channels() interleaved floats per pixel. Every pixel's value depends only on its
// position (the work is ordered per pixel the same way whatever the tiling), so regions equal
// crops and thread counts do not matter, and every instruction-set path gives the same bits.
// Matches the reference within 1e-4 of the noise's standard deviation (values and gradients).
// Tiles of kFastTile px are the default: a cell cut by a tile border is prepared once per tile it
// touches, so larger tiles waste less; the values do not depend on the tile size.
constexpr int kFastTile = 256;
void render_fast(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out,
                 int tile = kFastTile, const std::atomic<bool>* cancel = nullptr);

// One block of pixels [x0, x0 + w) x [y0, y0 + h) of `view` in the calling thread, no TBB: for
// hosts that bring their own threads (the OIIO plugin's tiles). Row stride `out_stride` floats.
// The same values as render_fast for every pixel, whatever the block.
void render_fast_block(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out,
                       size_t out_stride);

// Cosine terms per pixel the fast engine evaluates for `view` (for the benchmark's terms/s).
double terms_per_pixel(const Model& model, const View& view);

// ---- Points in any order (a ray tracer's hits, a Python or OSL-style host): no tile to factor,
// so each SIMD lane is a point that draws its own cells (docs/engine.md, "Points").
//
// Each point brings its footprint (pixel_footprint()'s meaning: the filter beyond the example's
// own pixel). Footprints are served at levels, so that what a view prepares (eqs. M17-M19, M23) is
// prepared once per level, not per point: level 0 is no filter, level k >= 1 the isotropic
// footprint of width kPointLevelBase 2^((k - 1) / kPointLevelSteps), and a footprint goes to the
// level nearest (in log) to the RMS of its two widths. A point's value is then that of
// evaluate() with the level's plan, within the fast engine's tolerance (1e-4 of the standard
// deviation, values and gradients), the same bits whatever the batch, its order, the thread or
// the instruction-set path.
constexpr int kPointLevels = 96;
constexpr int kPointLevelSteps = 4;
constexpr float kPointLevelBase = 0.25f;
int point_footprint_level(Footprint footprint);
Footprint point_level_footprint(int level);

class PointEvaluator {
  public:
    // `model` must validate and outlive the evaluator; `params`' footprint is ignored (each
    // point brings its own). Prepares level 0 only: the others at their first use.
    PointEvaluator(const Model& model, const EvalParams& params);
    ~PointEvaluator();
    PointEvaluator(const PointEvaluator&) = delete;
    PointEvaluator& operator=(const PointEvaluator&) = delete;

    // n points at (xy[2 i], xy[2 i + 1]) (texture units), under footprints[i] (null: none):
    // model.output_channels() floats per point into out, and if `height` is not null the height
    // and its gradient per point (evaluate()'s meaning). Any n, any order; one thread, no TBB:
    // callers bring their own threads, and concurrent calls are safe (they share the levels).
    // Coordinates beyond kMaxTextureCoordinate are the caller's to refuse.
    void evaluate(size_t n, const double* xy, const Footprint* footprints, float* out,
                  HeightSample* height = nullptr) const;

    // The plan of `level` (prepared at its first use, thread-safe), which evaluate() follows.
    // Levels outside [0, kPointLevels) are clamped.
    const EvalPlan& plan(int level) const;
    const Model& model() const { return model_; }

    struct Level;

  private:
    const Level& level(int index) const;
    const Model& model_;
    EvalParams params_;
    std::unique_ptr<Level[]> levels_;
};

// The same evaluation for points that share one view's plan (from prepare_evals() for `model`):
// every point under plan.params.footprint. For hosts with one footprint, and the tests that pin
// the point path to the golden vectors at their exact footprints.
void evaluate_points(const Model& model, const EvalPlan& plan, size_t n, const double* xy, float* out,
                     HeightSample* height = nullptr);

// ---- Instruction sets. The kernels exist for each; one explicit dispatcher picks the best the
// CPU has (by feature: AVX-512 = x86-64-v4, AVX2 = x86-64-v3 with FMA, SSE2 = the x86-64
// baseline), or the one LRP_ISA names. Every path computes the same bits. On other CPUs
// (aarch64, ...) Sse2 is the one path there is, the portable baseline, named "portable".
enum class Isa { Sse2, Avx2, Avx512 };
const char* isa_name(Isa isa);  // "sse2" (elsewhere "portable"), "avx2", "avx512"
Isa best_isa();                 // the best this CPU runs
Isa kernel_isa();               // the path renders use now
// Forces a path (tests, benchmarks). False, and nothing changes, if the CPU cannot run it.
bool set_kernel_isa(Isa isa, std::string& error);
// Applies LRP_ISA (avx512, avx2 or sse2; unset or empty: the best): false with a one-line `error`
// when it names no path or one above the CPU's (the best path stays in use then).
bool apply_isa_environment(std::string& error);

}  // namespace lrp
