// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R over a tile: the blocks factorised as the random-phase cells are (eq. M11),
// each shifted copy on the rectangle its cross-fade covers (M12), the filtered table of a coarse
// view (M19), or per pixel through the reference where the read position is not separable
// (turbulence, M13) or blocks are finer than a pixel.
#include <algorithm>
#include <cmath>

#include "engine/tile.h"
#include "eval/grid.h"
#include "eval/prefilter.h"
#include "eval/structure_value.h"

namespace lrp {

namespace {

// Structure blocks smaller than this many pixels go per pixel, and half-period shift cells
// under kPerPixelShiftCells pixels make the whole structure go per pixel.
constexpr double kPerPixelBlocks = 1.0, kPerPixelShiftCells = 2.0;

// The separable weight of a shifted copy on [c0, c1) x [r0, r1): per column and row, the shift
// grid's cross-fade weight and its slope (null: weight 1, slope 0).
struct CopyWeights {
    const float *wx = nullptr, *wy = nullptr, *dx = nullptr, *dy = nullptr;
};

// A run of a piece starting at tile index `from`: its weights squared (eq. M11) and times the
// copy's weight `extra` (tile-indexed), slopes by the product rule; then moved to tile indices.
void fold_weights(Run& r, const float* extra, const float* extra_slope, int from) {
    const bool slopes = !r.slope.empty();
    for (int i = 0; i < r.end - r.begin; ++i) {
        const int at = from + r.begin + i;
        const float w = r.weight[i], e = extra ? extra[at] : 1.0f;
        r.weight[i] = w * w * e;
        if (slopes) r.slope[i] = 2.0f * w * r.slope[i] * e + w * w * (extra_slope ? extra_slope[at] : 0.0f);
    }
    r.begin += from, r.end += from;
}

// Each block's terms under a footprint (eq. M17): amplitude times attenuation, negligible terms
// dropped (the others keep their order). Returns the terms kept.
int attenuate_terms(Footprint fp, int n, float* amp, float* fx, float* fy, float* ph) {
    if (!fp.active()) return n;
    int kept = 0;
    for (int j = 0; j < n; ++j) {
        const float h = footprint_attenuation(fp, fx[j], fy[j]);
        fx[kept] = fx[j], fy[kept] = fy[j], ph[kept] = ph[j], amp[kept] = amp[j] * h;
        kept += h != 0.0f;
    }
    return kept;
}

// Splits a sequence of wrapped positions into monotone pieces at the wraps.
std::vector<std::pair<int, int>> monotone_pieces(const std::vector<double>& v) {
    std::vector<std::pair<int, int>> out;
    int b = 0;
    for (int i = 1; i <= int(v.size()); ++i)
        if (i == int(v.size()) || v[i] < v[i - 1]) out.push_back({b, i}), b = i;
    return out;
}

// n_R at positions (xs + ox, ys + oy) over [c0, c1) x [r0, r1) of the tile, times the copy's
// weights (eq. M11, and M12 for shifted copies).
void blocks_tile(const Structure& st, uint32_t width, uint32_t height, Footprint fp, TileScratch& s,
                 const Planes& p, int c0, int c1, int r0, int r1, double ox, double oy, const CopyWeights& cw) {
    const double bs_x = double(width) / st.blocks_x, bs_y = double(height) / st.blocks_y;
    const bool gradient = p.gradient();
    // Wrapped positions of the sub-rectangle; the wrap may cut it once per axis.
    s.sx.resize(size_t(c1 - c0)), s.sy.resize(size_t(r1 - r0));
    for (int c = c0; c < c1; ++c) s.sx[c - c0] = wrap_period(s.xs[c] + ox, width);
    for (int r = r0; r < r1; ++r) s.sy[r - r0] = wrap_period(s.ys[r] + oy, height);
    AxisGrid gx, gy;
    Run rx, ry;
    for (auto [ya, yb] : monotone_pieces(s.sy)) {
        axis_grid(std::vector<double>(s.sy.begin() + ya, s.sy.begin() + yb), bs_y, gy, false, gradient);
        for (auto [xa, xb] : monotone_pieces(s.sx)) {
            axis_grid(std::vector<double>(s.sx.begin() + xa, s.sx.begin() + xb), bs_x, gx, false, gradient);
            for (int32_t by = gy.k.front(); by <= gy.k.back() + 1; ++by) {
                cell_run(gy, by, float(bs_y), ry);
                fold_weights(ry, cw.wy, cw.dy, r0 + ya);
                const int64_t bby = ((int64_t(by) % st.blocks_y) + st.blocks_y) % st.blocks_y;
                for (int32_t bx = gx.k.front(); bx <= gx.k.back() + 1; ++bx) {
                    cell_run(gx, bx, float(bs_x), rx);
                    fold_weights(rx, cw.wx, cw.dx, c0 + xa);
                    const int64_t bbx = ((int64_t(bx) % st.blocks_x) + st.blocks_x) % st.blocks_x;
                    const float* t = &st.terms[(size_t(bby) * st.blocks_x + size_t(bbx)) * st.cosines * 4];
                    s.amp.resize(st.cosines), s.fx.resize(st.cosines), s.fy.resize(st.cosines),
                        s.ph.resize(st.cosines);
                    for (uint32_t j = 0; j < st.cosines; ++j)
                        s.fx[j] = t[4 * j], s.fy[j] = t[4 * j + 1], s.amp[j] = t[4 * j + 2], s.ph[j] = t[4 * j + 3];
                    const int n = attenuate_terms(fp, int(st.cosines), s.amp.data(), s.fx.data(), s.fy.data(),
                                                  s.ph.data());
                    accumulate_cell(s, p, rx, ry, n, s.amp.data(), s.fx.data(), s.fy.data(), s.ph.data());
                }
            }
        }
    }
}

// The half-period cells of the shift grid (eq. M12) that touch the tile, in row-major order:
// visit(rx, ry, ox, oy) with the cell's runs (weights: the power-complementary cross-fade, zeros
// trimmed; slopes with a gradient) and its read offset.
template <class Visit>
void for_each_shift_cell(const TileScratch& s, uint32_t width, uint32_t height, uint32_t seed, bool slopes,
                         Visit visit) {
    AxisGrid gx, gy;
    axis_grid(s.xs, 0.5 * width, gx, true, slopes);
    axis_grid(s.ys, 0.5 * height, gy, true, slopes);
    Run rx, ry;
    for (int32_t cy = gy.k.front(); cy <= gy.k.back() + 1; ++cy) {
        cell_run(gy, cy, 0.5f * height, ry);
        trim_run(ry);
        for (int32_t cx = gx.k.front(); cx <= gx.k.back() + 1; ++cx) {
            cell_run(gx, cx, 0.5f * width, rx);
            trim_run(rx);
            if (rx.end <= rx.begin || ry.end <= ry.begin) continue;
            double ox, oy;
            shift_offset(seed, cx, cy, width, height, ox, oy);
            visit(rx, ry, ox, oy);
        }
    }
}

// A shift cell's runs spread over the tile's columns and rows, for CopyWeights.
CopyWeights copy_weights(TileScratch& s, const Run& rx, const Run& ry) {
    s.shift_wx.resize(s.xs.size()), s.shift_wy.resize(s.ys.size());
    for (int c = rx.begin; c < rx.end; ++c) s.shift_wx[c] = rx.weight[c - rx.begin];
    for (int r = ry.begin; r < ry.end; ++r) s.shift_wy[r] = ry.weight[r - ry.begin];
    CopyWeights cw{s.shift_wx.data(), s.shift_wy.data(), nullptr, nullptr};
    if (!rx.slope.empty()) {
        s.shift_dx.resize(s.xs.size()), s.shift_dy.resize(s.ys.size());
        for (int c = rx.begin; c < rx.end; ++c) s.shift_dx[c] = rx.slope[c - rx.begin];
        for (int r = ry.begin; r < ry.end; ++r) s.shift_dy[r] = ry.slope[r - ry.begin];
        cw.dx = s.shift_dx.data(), cw.dy = s.shift_dy.data();
    }
    return cw;
}

// The table over the rectangle of a copy: per pixel the 4 x 4 interpolation at its column's and
// row's taps (taps indexed by tile column and row), times the copy's separable weight (wx, wy
// from index c0, r0; null: 1) and, with a gradient, its slopes by the product rule.
void table_rect(const StructureTable& t, const TileScratch& s, int c0, int c1, int r0, int r1, const float* wx,
                const float* dwx, const float* wy, const float* dwy, const Planes& p) {
    for (int r = r0; r < r1; ++r) {
        const TableTaps& ty = s.row_taps[r];
        const float y = wy ? wy[r - r0] : 1.0f;
        float* v = p.value + size_t(r) * p.stride;
        if (!p.gradient()) {
            if (wx)
                for (int c = c0; c < c1; ++c) v[c] += wx[c - c0] * y * table_value(t, s.column_taps[c], ty);
            else
                for (int c = c0; c < c1; ++c) v[c] += table_value(t, s.column_taps[c], ty);
            continue;
        }
        float *vx = p.dx + size_t(r) * p.stride, *vy = p.dy + size_t(r) * p.stride;
        const float dy = dwy ? dwy[r - r0] : 0.0f;
        for (int c = c0; c < c1; ++c) {
            const TableTaps& tx = s.column_taps[c];
            const float x = wx ? wx[c - c0] : 1.0f, dx = dwx ? dwx[c - c0] : 0.0f, w = x * y;
            const float value = table_value(t, tx, ty);
            float g[2];
            table_gradient(t, tx, ty, g);
            v[c] += w * value;
            vx[c] += dx * y * value + w * g[0], vy[c] += x * dy * value + w * g[1];
        }
    }
}

// n_R read from a coarse view's table (eq. M19), unshifted (`plain`) or shifted (M12): per shift
// cell, the taps of each column and row of its runs once, then one 4 x 4 interpolation per
// pixel, times the cell's weights.
void tabled_tile(const StructureTable& t, bool plain, uint32_t width, uint32_t height, uint32_t seed,
                 TileScratch& s, const Planes& p) {
    const int tw = int(s.xs.size()), th = int(s.ys.size());
    const bool gradient = p.gradient();
    s.column_taps.resize(size_t(tw)), s.row_taps.resize(size_t(th));
    if (plain) {
        for (int c = 0; c < tw; ++c) s.column_taps[c] = table_taps(s.xs[c], t.nx, t.width, gradient);
        for (int r = 0; r < th; ++r) s.row_taps[r] = table_taps(s.ys[r], t.ny, t.height, gradient);
        table_rect(t, s, 0, tw, 0, th, nullptr, nullptr, nullptr, nullptr, p);
        return;
    }
    for_each_shift_cell(s, width, height, seed, gradient, [&](const Run& rx, const Run& ry, double ox, double oy) {
        for (int c = rx.begin; c < rx.end; ++c) s.column_taps[c] = table_taps(s.xs[c] + ox, t.nx, t.width, gradient);
        for (int r = ry.begin; r < ry.end; ++r) s.row_taps[r] = table_taps(s.ys[r] + oy, t.ny, t.height, gradient);
        table_rect(t, s, rx.begin, rx.end, ry.begin, ry.end, rx.weight.data(), gradient ? rx.slope.data() : nullptr,
                   ry.weight.data(), gradient ? ry.slope.data() : nullptr, p);
    });
}

// The blocks attenuated under `fp` once per tile (attenuated_structure(), eval/prefilter.h).
const Structure& filtered_structure(const Structure& st, Footprint fp, TileScratch& s) {
    attenuated_structure(st, fp, s.filtered);
    return s.filtered;
}

// Per pixel, with the reference's structure_layer(): from the table (M19), or under a footprint
// from the blocks with their cosines attenuated once for the tile, the negligible ones dropped.
void per_pixel_tile(const Model& model, const Channel& ch, const EvalPlan& plan, const StructureTable* table,
                    TileScratch& s, const Planes& p) {
    const Footprint fp = plan.params.footprint;
    const Structure& st = !table && fp.active() ? filtered_structure(ch.structure, fp, s) : ch.structure;
    const int tw = int(s.xs.size()), th = int(s.ys.size());
    for (int r = 0; r < th; ++r)
        for (int k = 0; k < tw; ++k) {
            float g[2];
            const size_t at = size_t(r) * p.stride + k;
            p.value[at] += structure_layer(model, plan.params, st, {}, table, s.xs[k], s.ys[r], p.gradient() ? g : nullptr);
            if (p.gradient()) p.dx[at] += g[0], p.dy[at] += g[1];
        }
}

}  // namespace

void structure_tile(const Model& model, uint32_t channel, const EvalPlan& plan, double pixel, TileScratch& s,
                    const Planes& p) {
    const Channel& ch = model.channels[channel];
    const EvalParams& params = plan.params;
    const StructureTable* table = plan.structure_table[channel].get();
    const bool tabled = table && table->present();
    if (!ch.structure.present() || plan.structure_left_out[channel] ||
        (!tabled && structure_negligible(ch.structure, params.footprint)))
        return;
    const uint32_t width = model.input_width, height = model.input_height;
    const double block = std::min(double(width) / ch.structure.blocks_x, double(height) / ch.structure.blocks_y);
    const bool turbulent = params.turbulence > 0.0f && !model.turbulence.strata.empty();
    // Half-period shift cells under 2 pixels (the coarsest levels): per cell the work would grow
    // with the cells a pixel covers.
    const bool fine_shift = 0.5 * std::min(width, height) < kPerPixelShiftCells * pixel;
    if (tabled && !turbulent && !fine_shift) {
        tabled_tile(*table, params.layer == Layer::Structure, width, height, params.seed, s, p);
    } else if (tabled || turbulent || block < kPerPixelBlocks * pixel) {
        // Turbulence makes the read position non-separable; blocks smaller than a pixel, or shift
        // cells under 2 pixels, would cost per block or cell what grows with those a pixel covers.
        per_pixel_tile(model, ch, plan, tabled ? table : nullptr, s, p);
    } else if (params.layer == Layer::Structure) {
        blocks_tile(ch.structure, width, height, params.footprint, s, p, 0, int(s.xs.size()), 0, int(s.ys.size()),
                    0.0, 0.0, CopyWeights{});
    } else {
        // Each half-period cell a shifted copy on the runs it touches, with the shift grid's weights.
        for_each_shift_cell(s, width, height, params.seed, p.gradient(),
                            [&](const Run& rx, const Run& ry, double ox, double oy) {
                                const CopyWeights cw = copy_weights(s, rx, ry);
                                blocks_tile(ch.structure, width, height, params.footprint, s, p, rx.begin, rx.end,
                                            ry.begin, ry.end, ox, oy, cw);
                            });
    }
}

}  // namespace lrp
