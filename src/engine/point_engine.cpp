// SPDX-License-Identifier: BSD-3-Clause
// The point evaluator (lrp/engine.h, docs/engine.md "Points"): batches of points in any order,
// grouped by footprint level. The random-phase noise (eq. 1) goes cell by cell over batches of
// points: a cell that many of them share is drawn once (cell_direct()), the others one per lane
// (cell_lanes()), each summed in the reference's order. The structure's raster (M11, M19), its
// shifted copies (M12) and turbulence (M13), the palette (M16, M18) and the value tables (M22,
// M23) are the reference's own functions per point, 16 points to a vector; what the channels
// share (turbulence, shift cells, Catmull-Rom taps) is made once per point.
#include <lrp/engine.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "src/core/assert.h"
#include "src/core/hash.h"
#include "src/engine/structure_sites.h"
#include "src/engine/tile.h"
#include "src/eval/grid.h"
#include "src/eval/palette_eval.h"
#include "src/eval/prefilter.h"
#include "src/eval/structure_table.h"
#include "src/eval/structure_value.h"
#include "src/eval/turbulence.h"
#include "src/eval/value_table.h"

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

// What the point path prepares from a plan: per channel its K table (M17; null: none) and per
// stratum the cell_lanes() setup.
struct PointPlan {
    const EvalPlan* plan = nullptr;
    const float* attenuation[kMaxChannels] = {};
    std::vector<StratumRow> rows[kMaxChannels];
    std::vector<std::vector<float>> split[kMaxChannels];  // StratumRow::split, where it fits
    ShiftFrame shift;                                     // shift_frame() of the model and footprint
    bool structure = false;  // whether some channel reads the structure (its sites are wanted)
};

void prepare_points(const Model& model, const EvalPlan& plan, PointPlan& out) {
    out.plan = &plan;
    out.shift = shift_frame(model, plan.params.footprint);
    for (uint32_t c = 0; c < model.channels.size(); ++c)
        out.structure = out.structure || (plan.params.layer != Layer::Noise && model.channels[c].structure.present() &&
                                          !plan.structure_left_out[c]);
    for (uint32_t c = 0; c < model.channels.size(); ++c) {
        const Channel& ch = model.channels[c];
        const float* kt = plan.entry_attenuation[c] ? plan.entry_attenuation[c]->data() : nullptr;
        out.attenuation[c] = kt;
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
    LRP_ASSERT(([&] {
                   std::string e;
                   return validate_model(model, e);
               })(),
               "PointEvaluator: the model must validate");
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

const EvalPlan& PointEvaluator::plan(int index) const { return level(std::clamp(index, 0, kPointLevels - 1)).plan; }

// ---- One vector of points of one level

namespace {

constexpr int kLanes = kAccumulateLanes;

// ---- The random-phase noise of a batch (eq. 1), cell by cell

// A batch's points visit 4 cells each per stratum (M1, M2). Where they crowd (a ray tracer's
// tile: the cells their box spans are at most kCrowdedCells per visit), a cell that at least
// kSharedVisits of the visits share is drawn once for them (cell_terms()) and its cosines summed
// at each visit by cell_direct(), in vectors of 16 visits, without the hashes and table loads
// per visit; the crowded batch's other visits go one cell per lane through cell_lanes(), each
// drawing its cell. A scattered batch, where the sort would cost more than it saves (a shuffled
// bench: 0.30 against 0.42 Mpix/s), goes a point per lane through stratum_points(). Every path
// sums a cell's terms as the reference does, so a point's value does not depend on its batch.
constexpr int kSharedVisits = 8;
constexpr double kCrowdedCells = 0.25;

// The points a batch goes through the noise in at a time (its scratch grows with it).
constexpr size_t kNoiseBatch = 4096;

struct NoiseScratch {
    AxisGrid gx, gy;  // per point: its grid on the stratum and window weights
    // Per visit v = 4 i + 2 b + a (point i, cell (kx + a, ky + b)): its sum and gradient (in
    // planes: local[(2 b + a) n + i], for a vectorised window), and in a crowded batch its cell
    // (its index in the box) and the visits by cell.
    std::vector<float> local, local_x, local_y;
    std::vector<int32_t> cell, cell_first, fill, by_cell;
    // Lanes: cell_lanes()'s inputs and outputs, and cell_direct()'s.
    std::vector<int32_t> lane_visit;
    std::vector<uint32_t> key;
    std::vector<float> dx, dy, out, out_x, out_y;
    CellTerms terms;
};

// Stratum `si` of channel `c` at the n points, its value added to noise[i] (its gradient to
// noise_x, noise_y where not null): random_phase_value()'s sums in their order.
void stratum_noise(const Model& model, const PointPlan& l, uint32_t c, uint32_t si, size_t n,
                   const std::vector<double>& px, const std::vector<double>& py, float* noise, float* noise_x,
                   float* noise_y, NoiseScratch& s) {
    const Channel& ch = model.channels[c];
    const Stratum& st = ch.strata[si];
    const StratumRow& row = l.rows[c][si];
    const bool gradient = noise_x != nullptr;
    const double delta = st.delta;
    // The points' grids on the stratum (M1) and window weights (M2; M21), as neighbourhood(). The
    // positions come padded to whole vectors for stratum_points (repeating the last point).
    const size_t pn = px.size();
    axis_grid(px, delta, s.gx, gradient);
    axis_grid(py, delta, s.gy, gradient);
    // The box of the cells visited (unwrapped: k + 1 may pass 2^31).
    int64_t x0 = INT64_MAX, x1 = INT64_MIN, y0 = INT64_MAX, y1 = INT64_MIN;
    for (size_t i = 0; i < n; ++i) {
        x0 = std::min<int64_t>(x0, s.gx.k[i]), x1 = std::max<int64_t>(x1, int64_t(s.gx.k[i]) + 1);
        y0 = std::min<int64_t>(y0, s.gy.k[i]), y1 = std::max<int64_t>(y1, int64_t(s.gy.k[i]) + 1);
    }
    const size_t visits = 4 * n;
    // In double: a batch spread over the whole int32 grid overflows int64.
    const int64_t width = x1 - x0 + 1;
    if (double(width) * double(y1 - y0 + 1) > kCrowdedCells * double(visits)) {
        // Scattered: each lane a point, drawing its 2 x 2 cells (the kernel sums from 0).
        const RowColumns x{s.gx.k.data(),     s.gx.t.data(),       s.gx.w_near.data(),
                           s.gx.w_far.data(), s.gx.dw_near.data(), s.gx.dw_far.data()};
        const RowColumns y{s.gy.k.data(),     s.gy.t.data(),       s.gy.w_near.data(),
                           s.gy.w_far.data(), s.gy.dw_near.data(), s.gy.dw_far.data()};
        s.out.assign(pn, 0.0f);
        if (gradient) {
            s.out_x.assign(pn, 0.0f), s.out_y.assign(pn, 0.0f);
            stratum_points_gradient(row, int(pn), x, y, s.out.data(), s.out_x.data(), s.out_y.data());
        } else {
            stratum_points(row, int(pn), x, y, s.out.data());
        }
        for (size_t i = 0; i < n; ++i) {
            noise[i] += s.out[i];
            if (gradient) noise_x[i] += s.out_x[i], noise_y[i] += s.out_y[i];
        }
        return;
    }
    s.local.resize(visits), s.local_x.resize(gradient ? visits : 0), s.local_y.resize(gradient ? visits : 0);
    auto plane = [n](size_t v) { return (v & 3) * n + (v >> 2); };
    const float d = row.delta;
    auto offset = [&](size_t v, float& ox, float& oy) {
        const size_t i = v >> 2;
        ox = (s.gx.t[i] - float(v & 1)) * d, oy = (s.gy.t[i] - float((v >> 1) & 1)) * d;
    };
    auto cell_key = [&](size_t v) {
        const size_t i = v >> 2;
        return cell_key_from_base(row.key_base, neighbour(s.gx.k[i], int(v & 1)),
                                  cell_row_term(neighbour(s.gy.k[i], int((v >> 1) & 1))));
    };
    // Visits by cell (a counting sort over the box).
    const size_t box = size_t(width * (y1 - y0 + 1));
    s.cell.resize(visits), s.cell_first.assign(box + 1, 0), s.by_cell.resize(visits);
    for (size_t v = 0; v < visits; ++v) {
        const size_t i = v >> 2;
        const int64_t at =
            (int64_t(s.gy.k[i]) + int64_t((v >> 1) & 1) - y0) * width + int64_t(s.gx.k[i]) + int64_t(v & 1) - x0;
        s.cell[v] = int32_t(at);
        ++s.cell_first[size_t(at) + 1];
    }
    for (size_t k = 0; k < box; ++k) s.cell_first[k + 1] += s.cell_first[k];
    s.fill.assign(s.cell_first.begin(), s.cell_first.end() - 1);
    for (size_t v = 0; v < visits; ++v) s.by_cell[size_t(s.fill[size_t(s.cell[v])]++)] = int32_t(v);
    // Shared cells: drawn once, summed at their visits; the others' visits to the lanes.
    s.lane_visit.clear();
    for (size_t k = 0; k < box; ++k) {
        const int32_t first = s.cell_first[k], m = s.cell_first[k + 1] - first;
        if (m < kSharedVisits) {
            for (int32_t q = 0; q < m; ++q) s.lane_visit.push_back(s.by_cell[size_t(first + q)]);
            continue;
        }
        cell_terms(model, ch, st, cell_key(size_t(s.by_cell[size_t(first)])), l.attenuation[c], s.terms);
        const int pm = padded(m);
        s.dx.assign(size_t(pm), 0.0f), s.dy.assign(size_t(pm), 0.0f);
        s.out.resize(size_t(pm)), s.out_x.resize(size_t(pm)), s.out_y.resize(size_t(pm));
        for (int32_t q = 0; q < m; ++q) offset(size_t(s.by_cell[size_t(first + q)]), s.dx[size_t(q)], s.dy[size_t(q)]);
        const CellTerms& t = s.terms;
        if (gradient)
            cell_direct_gradient(t.count, pm, t.amp.data(), t.fx.data(), t.fy.data(), t.ph.data(), s.dx.data(),
                                 s.dy.data(), s.out.data(), s.out_x.data(), s.out_y.data());
        else
            cell_direct(t.count, pm, t.amp.data(), t.fx.data(), t.fy.data(), t.ph.data(), s.dx.data(), s.dy.data(),
                        s.out.data());
        for (int32_t q = 0; q < m; ++q) {
            const size_t v = plane(size_t(s.by_cell[size_t(first + q)]));
            s.local[v] = s.out[size_t(q)];
            if (gradient) s.local_x[v] = s.out_x[size_t(q)], s.local_y[v] = s.out_y[size_t(q)];
        }
    }
    // The other visits one cell per lane (padding lanes repeat the last visit; nobody reads them).
    const size_t lanes = s.lane_visit.size();
    if (lanes > 0) {
        const size_t pl = size_t(padded(int(lanes)));
        s.key.resize(pl), s.dx.resize(pl), s.dy.resize(pl), s.out.resize(pl), s.out_x.resize(pl), s.out_y.resize(pl);
        for (size_t q = 0; q < pl; ++q) {
            const size_t at = q < lanes ? q : lanes - 1;
            const size_t v = size_t(s.lane_visit[at]);
            s.key[q] = cell_key(v);
            offset(v, s.dx[q], s.dy[q]);
        }
        cell_lanes(row, int(pl), s.key.data(), s.dx.data(), s.dy.data(), s.out.data(),
                   gradient ? s.out_x.data() : nullptr, gradient ? s.out_y.data() : nullptr);
        for (size_t q = 0; q < lanes; ++q) {
            const size_t v = plane(size_t(s.lane_visit[q]));
            s.local[v] = s.out[q];
            if (gradient) s.local_x[v] = s.out_x[q], s.local_y[v] = s.out_y[q];
        }
    }
    // The window (M1, M2) over the 4 cells, in the reference's order; stratum_value() sums from 0
    // and random_phase_value() adds each stratum in turn.
    const AxisGrid &gx = s.gx, &gy = s.gy;
    const float *l00 = s.local.data(), *l01 = l00 + n, *l10 = l01 + n, *l11 = l10 + n;
    if (!gradient) {
        for (size_t i = 0; i < n; ++i) {
            float sum = 0.0f;
            sum = sum + gx.w_near[i] * gy.w_near[i] * l00[i];
            sum = sum + gx.w_far[i] * gy.w_near[i] * l01[i];
            sum = sum + gx.w_near[i] * gy.w_far[i] * l10[i];
            sum = sum + gx.w_far[i] * gy.w_far[i] * l11[i];
            noise[i] += 0.0f + sum;
        }
        return;
    }
    const float *x00 = s.local_x.data(), *x01 = x00 + n, *x10 = x01 + n, *x11 = x10 + n;
    const float *y00 = s.local_y.data(), *y01 = y00 + n, *y10 = y01 + n, *y11 = y10 + n;
    for (size_t i = 0; i < n; ++i) {
        float sum = 0.0f, sum_x = 0.0f, sum_y = 0.0f;
        const float w[2] = {gx.w_near[i], gx.w_far[i]}, dw[2] = {gx.dw_near[i], gx.dw_far[i]};
        const float wy[2] = {gy.w_near[i], gy.w_far[i]}, dwy[2] = {gy.dw_near[i], gy.dw_far[i]};
        const float lv[4] = {l00[i], l01[i], l10[i], l11[i]};
        const float lx[4] = {x00[i], x01[i], x10[i], x11[i]}, ly[4] = {y00[i], y01[i], y10[i], y11[i]};
        for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a) {
                const int v = 2 * b + a;
                sum = sum + w[a] * wy[b] * lv[v];
                sum_x = sum_x + (dw[a] * wy[b] * lv[v] + w[a] * wy[b] * lx[v]);
                sum_y = sum_y + (w[a] * dwy[b] * lv[v] + w[a] * wy[b] * ly[v]);
            }
        noise[i] += 0.0f + sum;
        noise_x[i] += 0.0f + sum_x, noise_y[i] += 0.0f + sum_y;
    }
}

// The noise of the lanes' points per channel (the run's arrays at the lanes' first point; null
// where the layer has none), its gradient for channel 0 when asked.
struct LaneNoise {
    const float* value[kMaxChannels] = {};
    const float *dx = nullptr, *dy = nullptr;
};

// Channel `c` at the lanes' points, mean included (evaluate_channel()'s sums in its order).
void channel_lanes(const Model& model, const PointPlan& l, uint32_t c, int n, const LaneNoise& noise,
                   const StructureSite* site, SiteTaps* taps, bool gradient, float* value, float* gx, float* gy) {
    const EvalPlan& plan = *l.plan;
    const Channel& ch = model.channels[c];
    const bool structure = plan.params.layer != Layer::Noise && ch.structure.present() && !plan.structure_left_out[c];
    float st[kLanes], sx[kLanes], sy[kLanes];
    if (structure) structure_at_sites(model, plan, c, n, site, taps, gradient, st, sx, sy);
    for (int k = 0; k < n; ++k) {
        float v = ch.mean + (noise.value[c] ? noise.value[c][k] : 0.0f);
        float g0 = gradient && noise.dx ? noise.dx[k] : 0.0f, g1 = gradient && noise.dy ? noise.dy[k] : 0.0f;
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
                    const LaneNoise& noise, ShiftCache& cache, float* const* out, HeightSample* const* height) {
    const EvalPlan& plan = *l.plan;
    const bool gradient = height[0] != nullptr;
    StructureSite site[kLanes];
    SiteTaps taps[kLanes];
    if (l.structure) structure_sites(model, plan.params, l.shift, n, px, py, gradient, cache, site);
    float v0[kLanes], g0[kLanes], g1[kLanes];
    channel_lanes(model, l, 0, n, noise, site, taps, gradient, v0, g0, g1);
    if (model.palette.present()) {
        // Eq. M16 (M18 under a footprint), as evaluate(): the index is the height.
        float v1[kLanes];
        channel_lanes(model, l, 1, n, noise, site, taps, false, v1, nullptr, nullptr);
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
        if (c > 0) channel_lanes(model, l, c, n, noise, site, taps, false, vc, nullptr, nullptr);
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

// Points order[begin .. end) (order null: the indices themselves) of one plan: kNoiseBatch at a
// time through the noise, then kLanes at a time through the rest.
void evaluate_run(const Model& model, const PointPlan& l, const uint32_t* order, size_t begin, size_t end,
                  const double* xy, float* out, HeightSample* height) {
    const EvalPlan& plan = *l.plan;
    const uint32_t channels = model.output_channels();
    const bool noise_layer = plan.params.layer == Layer::Noise || plan.params.layer == Layer::All;
    NoiseScratch scratch;
    ShiftCache shift_cache;
    std::vector<double> px, py;
    std::vector<float> noise[kMaxChannels], noise_x, noise_y;
    for (size_t b0 = begin; b0 < end; b0 += kNoiseBatch) {
        const size_t n = std::min(kNoiseBatch, end - b0);
        // Padded to whole vectors, repeating the last point.
        const size_t pn = size_t(padded(int(n)));
        px.resize(pn), py.resize(pn);
        for (size_t k = 0; k < pn; ++k) {
            const size_t at = b0 + std::min(k, n - 1);
            const size_t i = order ? order[at] : at;
            px[k] = xy[2 * i], py[k] = xy[2 * i + 1];
        }
        // The noise of every channel (eq. 1), its gradient for the height channel 0.
        for (uint32_t c = 0; noise_layer && c < model.channels.size(); ++c) {
            const bool gradient = c == 0 && height;
            noise[c].assign(n, 0.0f);
            if (gradient) noise_x.assign(n, 0.0f), noise_y.assign(n, 0.0f);
            for (uint32_t si = 0; si < model.channels[c].strata.size(); ++si) {
                if ((plan.skipped_strata[c] >> si) & 1U) continue;  // negligible (M17) or unresolved (M19)
                stratum_noise(model, l, c, si, n, px, py, noise[c].data(), gradient ? noise_x.data() : nullptr,
                              gradient ? noise_y.data() : nullptr, scratch);
            }
        }
        for (size_t k0 = 0; k0 < n; k0 += kLanes) {
            const int m = int(std::min<size_t>(kLanes, n - k0));
            float* o[kLanes];
            HeightSample* h[kLanes];
            for (int k = 0; k < m; ++k) {
                const size_t i = order ? order[b0 + k0 + size_t(k)] : b0 + k0 + size_t(k);
                o[k] = out + i * channels;
                h[k] = height ? height + i : nullptr;
            }
            LaneNoise lanes;
            for (uint32_t c = 0; noise_layer && c < model.channels.size(); ++c) lanes.value[c] = noise[c].data() + k0;
            if (noise_layer && height) lanes.dx = noise_x.data() + k0, lanes.dy = noise_y.data() + k0;
            evaluate_lanes(model, l, m, px.data() + k0, py.data() + k0, lanes, shift_cache, o, h);
        }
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
