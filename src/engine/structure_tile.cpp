// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R over a tile: the raster (eq. M11; a view's filtered table under a footprint,
// M19), on the rectangle each shifted copy's cross-fade covers (M12), or per pixel (structure_sites.h)
// where the read position is not separable (turbulence, M13) or the shift cells are
// finer than 2 pixels.
#include <algorithm>
#include <cmath>

#include "src/engine/structure_sites.h"
#include "src/engine/tile.h"
#include "src/eval/grid.h"
#include "src/eval/structure_value.h"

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

// The inner sums of table_sum() (sum_a wx[a] value[row][ix[a]], in its order) along a
// rectangle's columns, for the few raster rows its tile rows read: a raster row serves every tile
// row whose taps hold it (4 of them where the raster has a sample per pixel), so each is summed
// once per rectangle instead of once per tile row. The values are table_sum's bits.
class RasterRows {
  public:
    static constexpr int kSlots = 8;  // a tile row reads 4; the rest are kept for the next rows

    RasterRows(const RasterRef& t, const TileScratch& s, int c0, int c1, bool slopes, std::vector<float>& store)
        : t_(t), s_(s), c0_(c0), n_(c1 - c0), slopes_(slopes), store_(store) {
        store_.resize(size_t(kSlots) * n_ * (slopes ? 2 : 1));
    }

    // The slots of the 4 rows of `ty`, summed where they are not yet (a slot another of the 4
    // holds is never taken).
    void find(const TableTaps& ty, int* slot) {
        for (int b = 0; b < 4; ++b) slot[b] = -1;
        for (int b = 0; b < 4; ++b)
            for (int k = 0; k < used_; ++k)
                if (row_[k] == ty.index[b]) slot[b] = k;
        for (int b = 0; b < 4; ++b) {
            if (slot[b] >= 0) continue;
            int k = used_ < kSlots ? used_++ : -1;
            while (k < 0) {
                const int candidate = next_;
                next_ = (next_ + 1) % kSlots;
                bool pinned = false;
                for (int e = 0; e < 4; ++e) pinned = pinned || slot[e] == candidate;
                if (!pinned) k = candidate;
            }
            row_[k] = ty.index[b];
            sum(ty.index[b], k);
            for (int e = b; e < 4; ++e)
                if (ty.index[e] == ty.index[b]) slot[e] = k;
        }
    }
    const float* value(int slot) const { return &store_[size_t(slot) * n_]; }
    const float* slope(int slot) const { return &store_[(size_t(kSlots) + slot) * n_]; }

  private:
    void sum(uint32_t row_index, int slot) {
        const float* row = &t_.values[size_t(row_index) * t_.nx];
        float* v = &store_[size_t(slot) * n_];
        float* d = slopes_ ? &store_[(size_t(kSlots) + slot) * n_] : nullptr;
        for (int c = 0; c < n_; ++c) {
            const TableTaps& tx = s_.column_taps[c0_ + c];
            float across = 0.0f;
            for (int a = 0; a < 4; ++a) across += tx.weight[a] * row[tx.index[a]];
            v[c] = across;
            if (!d) continue;
            float along = 0.0f;
            for (int a = 0; a < 4; ++a) along += tx.slope[a] * row[tx.index[a]];
            d[c] = along;
        }
    }

    const RasterRef& t_;
    const TileScratch& s_;
    int c0_, n_;
    bool slopes_;
    std::vector<float>& store_;
    uint32_t row_[kSlots] = {};
    int used_ = 0, next_ = 0;
};

// The raster over the rectangle of a copy: per pixel the 4 x 4 interpolation at its column's and
// row's taps (taps indexed by tile column and row; table_value()'s and table_gradient()'s bits
// through RasterRows), times the copy's separable weight (wx, wy from index c0, r0; null: 1) and,
// with a gradient, its slopes by the product rule.
void raster_rect(const RasterRef& t, TileScratch& s, int c0, int c1, int r0, int r1, const float* wx, const float* dwx,
                 const float* wy, const float* dwy, const Planes& p) {
    RasterRows rows(t, s, c0, c1, p.gradient(), s.raster_rows);
    const int n = c1 - c0;
    for (int r = r0; r < r1; ++r) {
        const TableTaps& ty = s.row_taps[r];
        int slot[4];
        rows.find(ty, slot);
        const float *h0 = rows.value(slot[0]), *h1 = rows.value(slot[1]), *h2 = rows.value(slot[2]),
                    *h3 = rows.value(slot[3]);
        const float y = wy ? wy[r - r0] : 1.0f;
        float* v = p.value + size_t(r) * p.stride + c0;
        // table_sum's outer sum, b = 0 to 3 from 0.
        auto value = [&](int c) {
            float sum = 0.0f;
            sum += ty.weight[0] * h0[c], sum += ty.weight[1] * h1[c];
            sum += ty.weight[2] * h2[c], sum += ty.weight[3] * h3[c];
            return sum;
        };
        if (!p.gradient()) {
            if (wx)
                for (int c = 0; c < n; ++c) v[c] += wx[c] * y * value(c);
            else
                for (int c = 0; c < n; ++c) v[c] += value(c);
            continue;
        }
        const float *d0 = rows.slope(slot[0]), *d1 = rows.slope(slot[1]), *d2 = rows.slope(slot[2]),
                    *d3 = rows.slope(slot[3]);
        float *vx = p.dx + size_t(r) * p.stride + c0, *vy = p.dy + size_t(r) * p.stride + c0;
        const float dy = dwy ? dwy[r - r0] : 0.0f;
        for (int c = 0; c < n; ++c) {
            const float x = wx ? wx[c] : 1.0f, dx = dwx ? dwx[c] : 0.0f, w = x * y;
            const float val = value(c);
            float gx = 0.0f, gy = 0.0f;  // table_gradient(): x slopes across, y slopes along
            gx += ty.weight[0] * d0[c], gx += ty.weight[1] * d1[c], gx += ty.weight[2] * d2[c],
                gx += ty.weight[3] * d3[c];
            gy += ty.slope[0] * h0[c], gy += ty.slope[1] * h1[c], gy += ty.slope[2] * h2[c], gy += ty.slope[3] * h3[c];
            v[c] += w * val;
            vx[c] += dx * y * val + w * gx, vy[c] += x * dy * val + w * gy;
        }
    }
}

// n_R from the raster, unshifted (`plain`) or shifted (M12): per shift cell, the taps of each
// column and row of its runs once, then one 4 x 4 interpolation per pixel, times the cell's
// weights.
void raster_tile(const RasterRef& t, bool plain, const ShiftFrame& f, uint32_t seed, TileScratch& s, const Planes& p) {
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

// Per pixel, structure_layer()'s values through the point evaluator's sites (structure_sites.h):
// the frame made once, and the tile's shift rows and cells drawn once for its pixels.
void per_pixel_tile(const Model& model, uint32_t channel, const EvalPlan& plan, const ShiftFrame& f, TileScratch& s,
                    const Planes& p) {
    constexpr int kRun = 16;
    const int tw = int(s.xs.size()), th = int(s.ys.size());
    const bool gradient = p.gradient();
    ShiftCache cache;
    StructureSite site[kRun];
    double py[kRun];
    float v[kRun], gx[kRun], gy[kRun];
    for (int r = 0; r < th; ++r) {
        for (double& y : py) y = s.ys[r];
        for (int k0 = 0; k0 < tw; k0 += kRun) {
            const int n = std::min(kRun, tw - k0);
            SiteTaps taps[kRun];
            structure_sites(model, plan.params, f, n, &s.xs[k0], py, gradient, cache, site);
            structure_at_sites(model, plan, channel, n, site, taps, gradient, v, gx, gy);
            for (int k = 0; k < n; ++k) {
                const size_t at = size_t(r) * p.stride + size_t(k0 + k);
                p.value[at] += v[k];
                if (gradient) p.dx[at] += gx[k], p.dy[at] += gy[k];
            }
        }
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
        per_pixel_tile(model, channel, plan, f, s, p);
        return;
    }
    raster_tile(structure_raster(ch.structure, model.input_width, model.input_height, table),
                params.layer == Layer::Structure, f, params.seed, s, p);
}

}  // namespace lrp
