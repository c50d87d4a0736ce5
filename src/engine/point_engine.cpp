// SPDX-License-Identifier: BSD-3-Clause
// The point evaluator (lrp/engine.h, docs/engine.md "Points"): batches of points in any order,
// grouped by footprint level, 16 points to a vector. The random-phase noise (eq. 1) goes through
// stratum_points(): each lane draws its own 2 x 2 cells' cosines, in the reference's order. The
// structure's raster (M11, M19), its shifted copies (M12) and turbulence (M13), the palette (M16,
// M18) and the value tables (M22, M23) are the reference's own functions per point.
#include <lrp/engine.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "engine/tile.h"
#include "eval/grid.h"
#include "eval/palette_eval.h"
#include "eval/prefilter.h"
#include "eval/structure_table.h"
#include "eval/structure_value.h"
#include "eval/turbulence.h"
#include "eval/value_table.h"

namespace lrp {

// ---- Footprint levels

int point_footprint_level(Footprint fp) {
    const double w = std::sqrt(0.5 * (double(fp.x) * fp.x + double(fp.y) * fp.y));
    if (!(w > 0.0)) return 0;  // 0, or NaN: no filter
    const double k = 1.0 + std::nearbyint(kPointLevelSteps * std::log2(w / kPointLevelBase));
    return k < 1.0 ? 0 : k > kPointLevels - 1 ? kPointLevels - 1 : int(k);
}

Footprint point_level_footprint(int level) {
    if (level <= 0) return {};
    const float w = float(kPointLevelBase * std::exp2(double(level - 1) / kPointLevelSteps));
    return {w, w};
}

namespace {

// What the point path prepares from a plan: per channel and stratum, the stratum_points() setup.
struct PointPlan {
    const EvalPlan* plan = nullptr;
    std::vector<StratumRow> rows[kMaxChannels];
    std::vector<std::vector<float>> split[kMaxChannels];  // StratumRow::split, where it fits
    ShiftFrame shift;                                      // shift_frame() of the model and footprint
};

void prepare_points(const Model& model, const EvalPlan& plan, PointPlan& out) {
    out.plan = &plan;
    out.shift = shift_frame(model, plan.params.footprint);
    for (uint32_t c = 0; c < model.channels.size(); ++c) {
        const Channel& ch = model.channels[c];
        const float* kt = plan.entry_attenuation[c] ? plan.entry_attenuation[c]->data() : nullptr;
        out.rows[c].resize(ch.strata.size());
        out.split[c].resize(ch.strata.size());
        for (uint32_t si = 0; si < ch.strata.size(); ++si) {
            if ((plan.skipped_strata[c] >> si) & 1U) continue;
            out.rows[c][si] = stratum_row_setup(model, c, si, plan.params.seed, kt, out.split[c][si]);
        }
    }
}

}  // namespace

// One level: its plan, prepared at its first use.
struct PointEvaluator::Level {
    std::once_flag once;
    EvalPlan plan;
    PointPlan points;
};

PointEvaluator::PointEvaluator(const Model& model, const EvalParams& params)
    : model_(model), params_(params), levels_(new Level[kPointLevels]) {
    params_.footprint = {};
    level(0);
}

PointEvaluator::~PointEvaluator() = default;

const PointEvaluator::Level& PointEvaluator::level(int index) const {
    Level& l = levels_[index];
    std::call_once(l.once, [&] {
        EvalParams p = params_;
        p.footprint = point_level_footprint(index);
        l.plan = prepare_eval(model_, p);
        prepare_points(model_, l.plan, l.points);
    });
    return l;
}

const EvalPlan& PointEvaluator::plan(int index) const {
    return level(std::clamp(index, 0, kPointLevels - 1)).plan;
}

// ---- One vector of points of one level

namespace {

constexpr int kLanes = kAccumulateLanes;

// Per-lane grid data of one stratum (eqs. M1, M2, M21), for stratum_points().
struct LaneGrid {
    alignas(64) int32_t kx[kLanes], ky[kLanes];
    alignas(64) float tx[kLanes], ty[kLanes], wxn[kLanes], wxf[kLanes], wyn[kLanes], wyf[kLanes];
    alignas(64) float dxn[kLanes], dxf[kLanes], dyn[kLanes], dyf[kLanes];
};

// n_R of channel c as the layers read it (structure_layer(): turbulence, M13; shifting, M12;
// the raster or the view's table, M11, M19) at the lanes' points, without the mean: the
// reference's arithmetic in its order.
void structure_lanes(const Model& model, const PointPlan& l, uint32_t c, int n, const double* px, const double* py,
                     bool gradient, float* value, float* gx, float* gy) {
    const EvalPlan& plan = *l.plan;
    const EvalParams& p = plan.params;
    const RasterRef raster = structure_raster(model.channels[c].structure, model.input_width, model.input_height,
                                              plan.structure_table[c].get());
    const bool shifted = p.layer != Layer::Structure;
    for (int k = 0; k < n; ++k) {
        double tx, ty;
        float jac[4], g[2] = {0.0f, 0.0f};
        turbulence_offset(model, p.seed, p.turbulence, px[k], py[k], tx, ty, gradient ? jac : nullptr);
        const double qx = px[k] + tx, qy = py[k] + ty;
        float v = 0.0f;
        if (!shifted) {
            v = structure_table_value(raster, qx, qy, gradient ? g : nullptr);
        } else {
            // Eq. M12 as shifted_structure_value(): the cells about the point.
            const ShiftCells sc = shift_cells(l.shift, p.seed, qx, qy, gradient);
            for (int b = 0; b < 2; ++b) {
                if (sc.wy[b] == 0.0f) continue;  // a plateau
                const int32_t row = neighbour(sc.row, b);
                for (int a = 0; a < 2; ++a) {
                    if (sc.wx[b][a] == 0.0f) continue;
                    double dx, dy;
                    shift_displacement(l.shift, p.seed, neighbour(sc.col[b], a), row, sc.stagger[b], dx, dy);
                    float r[2];
                    const float s = structure_table_value(raster, qx + dx, qy + dy, gradient ? r : nullptr);
                    const float weight = sc.wx[b][a] * sc.wy[b];
                    v += weight * s;
                    if (gradient) {
                        g[0] += sc.dwx[b][a] * sc.wy[b] * s + weight * r[0];
                        g[1] += sc.wx[b][a] * sc.dwy[b] * s + weight * r[1];
                    }
                }
            }
        }
        value[k] = v;
        if (gradient) {
            // grad n_R(q(x)) = J_q^T (grad n_R)(q), q(x) = x + sigma n_T(x).
            gx[k] = g[0] * (1.0f + jac[0]) + g[1] * jac[2];
            gy[k] = g[0] * jac[1] + g[1] * (1.0f + jac[3]);
        }
    }
}

// Channel `c` at the lanes' points, mean included (evaluate_channel()'s sums in its order).
void channel_lanes(const Model& model, const PointPlan& l, uint32_t c, int n, const double* px,
                   const double* py, bool gradient, float* value, float* gx, float* gy) {
    const EvalPlan& plan = *l.plan;
    const EvalParams& p = plan.params;
    const Channel& ch = model.channels[c];
    alignas(64) float noise[kLanes] = {}, nx[kLanes] = {}, ny[kLanes] = {};
    if (p.layer == Layer::Noise || p.layer == Layer::All) {
        LaneGrid g;
        for (uint32_t si = 0; si < ch.strata.size(); ++si) {
            if ((plan.skipped_strata[c] >> si) & 1U) continue;  // negligible (M17) or unresolved (M19)
            const double delta = ch.strata[si].delta;
            for (int k = 0; k < kLanes; ++k) {
                // Padding lanes repeat the last point; nobody reads them. The window weights are
                // libm's, as the reference's: a polynomial one ulp off in cos(pi t / 2) moves
                // theta by 2e-7 near pi/2 (the window is ill-conditioned there), which a value
                // table's slope carries past 1e-5 of sigma.
                const int at = k < n ? k : n - 1;
                const Neighbourhood nb = neighbourhood(px[at], py[at], delta, delta, gradient);
                g.kx[k] = nb.gx.k, g.tx[k] = nb.gx.t, g.ky[k] = nb.gy.k, g.ty[k] = nb.gy.t;
                g.wxn[k] = nb.wx[0], g.wxf[k] = nb.wx[1], g.wyn[k] = nb.wy[0], g.wyf[k] = nb.wy[1];
                g.dxn[k] = nb.dwx[0], g.dxf[k] = nb.dwx[1], g.dyn[k] = nb.dwy[0], g.dyf[k] = nb.dwy[1];
            }
            const RowColumns x{g.kx, g.tx, g.wxn, g.wxf, g.dxn, g.dxf};
            const RowColumns y{g.ky, g.ty, g.wyn, g.wyf, g.dyn, g.dyf};
            // stratum_value() sums from 0 and random_phase_value() adds each stratum in turn:
            // the kernel adds the stratum's sum to `noise`, the same operations.
            alignas(64) float s[kLanes] = {}, sx[kLanes] = {}, sy[kLanes] = {};
            if (gradient)
                stratum_points_gradient(l.rows[c][si], kLanes, x, y, s, sx, sy);
            else
                stratum_points(l.rows[c][si], kLanes, x, y, s);
            for (int k = 0; k < kLanes; ++k) {
                noise[k] += s[k];
                if (gradient) nx[k] += sx[k], ny[k] += sy[k];
            }
        }
    }
    const bool structure = p.layer != Layer::Noise && ch.structure.present() && !plan.structure_left_out[c];
    float st[kLanes], sx[kLanes], sy[kLanes];
    if (structure) structure_lanes(model, l, c, n, px, py, gradient, st, sx, sy);
    for (int k = 0; k < n; ++k) {
        float v = ch.mean + noise[k], g0 = nx[k], g1 = ny[k];
        if (structure) {
            v += st[k];
            if (gradient) g0 += sx[k], g1 += sy[k];
        }
        value[k] = v;
        if (gradient) gx[k] = g0, gy[k] = g1;
    }
}

// Up to kLanes points of one level: evaluate()'s outputs.
void evaluate_lanes(const Model& model, const PointPlan& l, int n, const double* px, const double* py,
                    float* const* out, HeightSample* const* height) {
    const EvalPlan& plan = *l.plan;
    const bool gradient = height[0] != nullptr;
    float v0[kLanes], g0[kLanes], g1[kLanes];
    channel_lanes(model, l, 0, n, px, py, gradient, v0, g0, g1);
    if (model.palette.present()) {
        // Eq. M16 (M18 under a footprint), as evaluate(): the index is the height.
        float v1[kLanes];
        channel_lanes(model, l, 1, n, px, py, false, v1, nullptr, nullptr);
        const CoordinateLookups tables = coordinate_lookups(model, plan);
        for (int k = 0; k < n; ++k) {
            expected_palette_colour(model.palette, tables, v0[k], v1[k], plan.residual_variance[0],
                                    plan.residual_variance[1], out[k]);
            if (gradient) *height[k] = {v0[k], g0[k], g1[k]};
        }
        return;
    }
    float vc[kLanes];
    for (uint32_t c = 0; c < model.channels.size(); ++c) {
        if (c > 0) channel_lanes(model, l, c, n, px, py, false, vc, nullptr, nullptr);
        const float* v = c == 0 ? v0 : vc;
        const ValueTable* table = output_table(model, plan, c);
        const ValueLookup lookup = table ? value_lookup(*table) : ValueLookup{};
        for (int k = 0; k < n; ++k) {
            float slope = 1.0f;
            // Eq. M22 (M23 under a footprint).
            out[k][c] = table ? table_value(lookup, v[k], &slope) : v[k];
            if (gradient && c == 0) *height[k] = {out[k][0], slope * g0[k], slope * g1[k]};
        }
    }
}

// Points order[begin .. end) (order null: the indices themselves) of one plan, kLanes at a time.
void evaluate_run(const Model& model, const PointPlan& l, const uint32_t* order, size_t begin, size_t end,
                  const double* xy, float* out, HeightSample* height) {
    const uint32_t channels = model.output_channels();
    for (size_t b = begin; b < end; b += kLanes) {
        const int m = int(std::min<size_t>(kLanes, end - b));
        double px[kLanes], py[kLanes];
        float* o[kLanes];
        HeightSample* h[kLanes];
        for (int k = 0; k < m; ++k) {
            const size_t i = order ? order[b + k] : b + k;
            px[k] = xy[2 * i], py[k] = xy[2 * i + 1];
            o[k] = out + i * channels;
            h[k] = height ? height + i : nullptr;
        }
        evaluate_lanes(model, l, m, px, py, o, h);
    }
}

}  // namespace

// ---- Batches

void PointEvaluator::evaluate(size_t n, const double* xy, const Footprint* footprints, float* out,
                              HeightSample* height) const {
    // Points grouped by level (a counting sort of their indices, stable, so every group is in
    // the caller's order); a level's points then go kLanes at a time.
    std::vector<uint32_t> order(n);
    std::vector<uint8_t> levels(n, 0);
    uint32_t count[kPointLevels + 1] = {};
    for (size_t i = 0; i < n; ++i) {
        levels[i] = uint8_t(footprints ? point_footprint_level(footprints[i]) : 0);
        ++count[levels[i] + 1];
    }
    for (int k = 0; k < kPointLevels; ++k) count[k + 1] += count[k];
    uint32_t start[kPointLevels];
    std::copy(count, count + kPointLevels, start);
    for (size_t i = 0; i < n; ++i) order[start[levels[i]]++] = uint32_t(i);
    for (int lv = 0; lv < kPointLevels; ++lv)
        if (count[lv] < count[lv + 1])
            evaluate_run(model_, level(lv).points, order.data(), count[lv], count[lv + 1], xy, out, height);
}

void evaluate_points(const Model& model, const EvalPlan& plan, size_t n, const double* xy, float* out,
                     HeightSample* height) {
    PointPlan points;
    prepare_points(model, plan, points);
    evaluate_run(model, points, nullptr, 0, n, xy, out, height);
}

}  // namespace lrp
