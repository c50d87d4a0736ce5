// SPDX-License-Identifier: BSD-3-Clause
// Analytic band-limiting of a coarse view (a MIP level): a pixel covering a footprint of the
// texture shows the texture filtered over it, which for a sum of cosines is each cosine times the
// filter's spectrum (eq. M17, docs/method.md): no finer samples are evaluated.
#pragma once

#include <cmath>
#include <vector>

#include <lrp/evaluate.h>

#include "src/core/constants.h"
#include "src/eval/structure_value.h"

namespace lrp {

// The pixel filter of a footprint of w_x x w_y texture units: a Gaussian with the variance of
// that box (w^2 / 12 per axis). It matches the box's spectrum in its main lobe, so a level looks
// like a box-downsampled finer one, but it has no side lobes: the frequencies a level cannot hold
// are removed instead of aliased back at up to 22% (the box's), and a cosine above about 2 / w
// is negligible, which is what makes a coarse pixel cheap. Response (eq. M17):
//   H(f) = exp(-2 pi^2 (w_x^2 f_x^2 + w_y^2 f_y^2) / 12).
constexpr float kFilterExponent = 2.0f * kPi * kPi / 12.0f;

// Responses below 1e-3 are 0: such a cosine keeps under 1e-6 of its variance, and both engines
// skip it. In terms of the exponent: H < 1e-3 where kFilterExponent a > ln(1000).
constexpr float kNegligibleExponent = 6.90775528f;  // ln(1000)

// Attenuation of a cosine of frequency (fx, fy) under `fp` (eq. M17); exactly 1 without a
// footprint, exactly 0 where negligible.
inline float footprint_attenuation(Footprint fp, float fx, float fy) {
    if (!fp.active()) return 1.0f;
    const float u = fp.x * fx, v = fp.y * fy;
    const float e = kFilterExponent * (u * u + v * v);
    return e > kNegligibleExponent ? 0.0f : std::exp(-e);
}

// K of every table entry of every random-phase cosine of `ch` under `fp`, [k * table_size + e]:
// a cosine is attenuated by the response at its table entry, the centre of the frequency bin it
// draws, not at the jittered frequency (the jitter moves it by at most half a bin): one value per
// entry, so the engines look it up instead of evaluating an exponential per draw.
std::vector<float> entry_attenuation(const Model& model, const Channel& ch, Footprint fp);

// True if stratum `st` of `ch` is left out under `fp` (prepare_evals() records it in
// EvalPlan::skipped_strata, and the engines skip the stratum without drawing its cosines):
// either every table entry of its cosines is negligible (M17), or its cells are smaller than the
// footprint's larger side and what the footprint leaves of it, sum A^2 / 2 E[K^2], is below
// kUnresolvedShare of the channel's variance (M19: a pixel then averages many independent cells,
// which the 2 x 2 cells at its centre do not represent; the stratum's variance goes to the
// residual instead). Never true without a footprint.
// `kt` is entry_attenuation(model, ch, fp).
constexpr double kUnresolvedShare = 1e-3;
bool stratum_skipped(const Model& model, const Channel& ch, const Stratum& st, Footprint fp,
                     const std::vector<float>& kt);

// Variance of n_R over one period, point-sampled: of the raster's samples, which cover it evenly.
double structure_variance(const Structure& st);

// The seed the statistics of a view are measured under (shifted_variance(), structure_samples() in
// prepare_evals()): one for every view, so that what a view prepares depends on its footprint and
// layer, not on its seed (the OSL exporter tabulates it once for any Seed).
constexpr uint32_t kStatisticsSeed = 0;

// Variance of the shifted structure (eq. M12) of `st` under the shift frame `f`, read from `table`
// (null: the raster): over 8 x 8 cells from the origin at seeds seed .. seed + seeds - 1, about
// `points` texel-centre samples a seed. The copies read the part of the example their cells may
// reach, whose statistics are not the whole period's (docs/method.md, section 12): what the
// shifted layers show.
double shifted_variance(const Structure& st, const ShiftFrame& f, uint32_t seed, const StructureTable* table = nullptr,
                        uint32_t seeds = 1, uint32_t points = 16384);

// The correlation of neighbouring copies where they cross-fade (eq. M12b), across x (cells of a
// row) and across y (rows), of `st` under `f`: over the fade bands of 8 x 8 cells from the origin
// at seeds seed .. seed + seeds - 1, sum v0 v1 / sqrt(sum v0^2 sum v1^2) of the two copies' raster
// values at each of about `points` texel-centre samples a seed, clamped to [0, 1]; 0 where no
// sample falls in a fade.
void fade_correlation(const Structure& st, const ShiftFrame& f, uint32_t seed, uint32_t seeds, double& rho_x,
                      double& rho_y, uint32_t points = 16384);

// The structure as `layer` shows it (shifted, eq. M12, over 8 x 8 cells; unshifted, over one
// period) at about `points` texel-centre sample points under `seed`: from the raster into `point`,
// and, where `table` is not null, from it (under `footprint`'s shift frame) at the same points
// into `filtered`. The mean of a value table's expectation under a footprint (prepare_evals(),
// eq. M23) is measured on them.
void structure_samples(const Model& model, const Structure& st, Layer layer, uint32_t seed, const StructureTable* table,
                       Footprint footprint, std::vector<float>& point, std::vector<float>& filtered,
                       uint32_t points = 16384);

// Variance of a table's samples, which cover one period evenly: the filtered n_R's variance.
double table_variance(const StructureTable& table);

// Eq. M18 for channel c under `plan` (its footprint, entry attenuation, skipped strata, structure
// table and left-out structure already set): the variance of the layers in plan.params.layer that
// the footprint removes. `unfiltered` is the point-sampled variance of the channel's n_R as the
// layer shows it: structure_variance() for Layer::Structure, shifted_variance() for the others.
double residual_variance(const Model& model, uint32_t c, const EvalPlan& plan, double unfiltered);

}  // namespace lrp
