// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R over a tile: the raster (eq. M11; a view's filtered table under a footprint,
// M19), on the rectangle each shifted copy's cross-fade covers (M12), or per pixel through the
// reference where the read position is not separable (turbulence, M13) or the shift cells are
// finer than 2 pixels.
#include <algorithm>
#include <cmath>

#include "engine/tile.h"
#include "eval/grid.h"
#include "eval/structure_value.h"

namespace lrp {

namespace {

// Shift cells under this many pixels make the whole structure go per pixel.
constexpr double kPerPixelShiftCells = 2.0;

// The cells of the shift grid (eq. M12) that touch the tile, row by row of the staggered grid:
// visit(rx, ry, dx, dy) with the cell's runs (weights: the cross-fade of M12b, zeros
// trimmed; slopes with a gradient) and its displacement, as shift_cells() and
// shift_displacement() give them for each pixel.
template <class Visit>
void for_each_shift_cell(TileScratch& s, const ShiftFrame& f, uint32_t seed, bool slopes, Visit visit) {
    AxisGrid gy;
    s.sy.resize(s.ys.size());
    for (size_t r = 0; r < s.ys.size(); ++r) s.sy[r] = s.ys[r] - f.origin_y;
    axis_grid(s.sy, f.cell_y, gy, slopes, f.inverse_fade_y, f.correlation_y);
    Run rx, ry;
    for (int32_t row = gy.k.front(); row <= gy.k.back() + 1; ++row) {
        cell_run(gy, row, float(f.cell_y), ry);
        trim_run(ry);
        if (ry.end <= ry.begin) continue;
        // The row's cells start at its stagger: the columns' positions less it, as shift_cells().
        const double stagger = shift_row_offset(f, seed, row);
        s.sx.resize(s.xs.size());
        for (size_t c = 0; c < s.xs.size(); ++c) s.sx[c] = s.xs[c] - stagger;
        axis_grid(s.sx, f.cell_x, s.gx, slopes, f.inverse_fade_x, f.correlation_x);
        for (int32_t col = s.gx.k.front(); col <= s.gx.k.back() + 1; ++col) {
            cell_run(s.gx, col, float(f.cell_x), rx);
            trim_run(rx);
            if (rx.end <= rx.begin) continue;
            double dx, dy;
            shift_displacement(f, seed, col, row, stagger, dx, dy);
            visit(rx, ry, dx, dy);
        }
    }
}

// The raster over the rectangle of a copy: per pixel the 4 x 4 interpolation at its column's and
// row's taps (taps indexed by tile column and row), times the copy's separable weight (wx, wy
// from index c0, r0; null: 1) and, with a gradient, its slopes by the product rule.
void raster_rect(const RasterRef& t, const TileScratch& s, int c0, int c1, int r0, int r1, const float* wx,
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

// n_R from the raster, unshifted (`plain`) or shifted (M12): per shift cell, the taps of each
// column and row of its runs once, then one 4 x 4 interpolation per pixel, times the cell's
// weights.
void raster_tile(const RasterRef& t, bool plain, const ShiftFrame& f, uint32_t seed, TileScratch& s,
                 const Planes& p) {
    const int tw = int(s.xs.size()), th = int(s.ys.size());
    const bool gradient = p.gradient();
    s.column_taps.resize(size_t(tw)), s.row_taps.resize(size_t(th));
    if (plain) {
        for (int c = 0; c < tw; ++c) s.column_taps[c] = table_taps(s.xs[c], t.nx, t.width, gradient);
        for (int r = 0; r < th; ++r) s.row_taps[r] = table_taps(s.ys[r], t.ny, t.height, gradient);
        raster_rect(t, s, 0, tw, 0, th, nullptr, nullptr, nullptr, nullptr, p);
        return;
    }
    for_each_shift_cell(s, f, seed, gradient, [&](const Run& rx, const Run& ry, double dx, double dy) {
        for (int c = rx.begin; c < rx.end; ++c) s.column_taps[c] = table_taps(s.xs[c] + dx, t.nx, t.width, gradient);
        for (int r = ry.begin; r < ry.end; ++r) s.row_taps[r] = table_taps(s.ys[r] + dy, t.ny, t.height, gradient);
        raster_rect(t, s, rx.begin, rx.end, ry.begin, ry.end, rx.weight.data(), gradient ? rx.slope.data() : nullptr,
                    ry.weight.data(), gradient ? ry.slope.data() : nullptr, p);
    });
}

// Per pixel, with the reference's structure_layer().
void per_pixel_tile(const Model& model, const Channel& ch, const EvalPlan& plan, const StructureTable* table,
                    TileScratch& s, const Planes& p) {
    const int tw = int(s.xs.size()), th = int(s.ys.size());
    for (int r = 0; r < th; ++r)
        for (int k = 0; k < tw; ++k) {
            float g[2];
            const size_t at = size_t(r) * p.stride + k;
            p.value[at] += structure_layer(model, plan.params, ch.structure, table, s.xs[k], s.ys[r],
                                           p.gradient() ? g : nullptr);
            if (p.gradient()) p.dx[at] += g[0], p.dy[at] += g[1];
        }
}

}  // namespace

void structure_tile(const Model& model, uint32_t channel, const EvalPlan& plan, double pixel, TileScratch& s,
                    const Planes& p) {
    const Channel& ch = model.channels[channel];
    const EvalParams& params = plan.params;
    if (!ch.structure.present() || plan.structure_left_out[channel]) return;
    const StructureTable* table = plan.structure_table[channel].get();
    const bool turbulent = params.turbulence > 0.0f && !model.turbulence.strata.empty();
    const ShiftFrame f = shift_frame(model, params.footprint);
    // Shift cells under 2 pixels (the coarsest levels): per cell the work would grow with the
    // cells a pixel covers.
    const bool fine_shift =
        params.layer != Layer::Structure && std::min(f.cell_x, f.cell_y) < kPerPixelShiftCells * pixel;
    if (turbulent || fine_shift) {
        // Turbulence makes the read position non-separable.
        per_pixel_tile(model, ch, plan, table, s, p);
        return;
    }
    raster_tile(structure_raster(ch.structure, model.input_width, model.input_height, table),
                params.layer == Layer::Structure, f, params.seed, s, p);
}

}  // namespace lrp
