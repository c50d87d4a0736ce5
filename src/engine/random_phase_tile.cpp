// SPDX-License-Identifier: BSD-3-Clause
// The random-phase noise over a tile (eq. 1): per stratum, per cell touching the tile, the
// cell's draws (the reference's order, core/hash.h), then its terms factorised over the cell's
// runs; cells about a pixel wide go per pixel instead (stratum_row).
#include <algorithm>

#include "src/core/hash.h"
#include "src/engine/tile.h"

namespace lrp {

StratumRow stratum_row_setup(const Model& model, uint32_t channel, uint32_t si, uint32_t seed, const float* kt,
                             std::vector<float>& split) {
    const Channel& ch = model.channels[channel];
    const Stratum& st = ch.strata[si];
    StratumRow row;
    row.key_base = cell_key_base(seed, stratum_stream(channel, si));
    row.first = st.first, row.count = st.count;
    row.amplitude = ch.amplitude.data(), row.frequency = ch.frequency.data();
    row.table_size = model.table_size, row.shift = 32U - model.table_bits();
    row.bin_width = model.bin_width(), row.delta = st.delta;
    row.attenuation = kt;
    if (model.table_size > kRowTable) return row;
    // The stratum's tables split into runs of kRowTable x, y and K (StratumRow::split).
    split.assign(size_t(st.count) * 3 * kRowTable, 0.0f);
    for (uint32_t j = 0; j < st.count; ++j)
        for (uint32_t e = 0; e < model.table_size; ++e) {
            const size_t entry = (size_t(st.first) + j) * model.table_size + e;
            float* out = &split[size_t(j) * 3 * kRowTable + e];
            out[0] = ch.frequency[2 * entry], out[kRowTable] = ch.frequency[2 * entry + 1];
            out[2 * kRowTable] = kt ? kt[entry] : 1.0f;
        }
    row.split = split.data();  // from the stratum's first cosine
    return row;
}

void cell_terms(const Model& model, const Channel& ch, const Stratum& st, uint32_t key, const float* kt, CellTerms& t) {
    const uint32_t shift = 32U - model.table_bits();
    const float bw = model.bin_width();
    // fy to whole chunks of row_factors (the lanes past a cell's terms compute factors nobody reads).
    t.amp.resize(st.count), t.fx.resize(st.count), t.fy.resize(size_t(padded(int(st.count)))), t.ph.resize(st.count);
    t.draw_table.resize(st.count), t.draw_jx.resize(st.count), t.draw_jy.resize(st.count);
    t.draw_phase.resize(st.count);
    cosine_draws(key, st.count, t.draw_table.data(), t.draw_jx.data(), t.draw_jy.data(), t.draw_phase.data());
    int n = 0;
    for (uint32_t j = 0; j < st.count; ++j) {
        const uint32_t k = st.first + j;
        const size_t entry = size_t(k) * model.table_size + (shift < 32U ? t.draw_table[j] >> shift : 0U);
        const float h = kt ? kt[entry] : 1.0f;
        if (h == 0.0f) continue;
        const float* f = &ch.frequency[entry * 2];
        t.fx[n] = f[0] + (t.draw_jx[j] - 0.5f) * bw;
        t.fy[n] = f[1] + (t.draw_jy[j] - 0.5f) * bw;
        t.ph[n] = t.draw_phase[j];
        t.amp[n] = kt ? ch.amplitude[k] * h : ch.amplitude[k];
        ++n;
    }
    t.count = n;
}

namespace {

// Cells at most this many pixels wide go through cell_direct, and cells at most kPerPixelCells
// wide per pixel (stratum_row). Decided per stratum and view, never per cut cell, so a pixel's
// value does not depend on the tiling.
constexpr double kDirectCellPixels = 4.0;
constexpr double kPerPixelCells = 2.0;

// A stratum of cells about a pixel wide or smaller (small strata, coarse MIP levels): per cell,
// the work would grow with the cells a pixel covers; per pixel it is 2 x 2 cells, as in the
// reference, vectorised over the pixels of a row.
void per_pixel_stratum(const Model& model, uint32_t channel, uint32_t si, uint32_t seed, const float* kt,
                       TileScratch& s, const Planes& p) {
    const int tw = int(s.xs.size()), th = int(s.ys.size()), pw = padded(tw);
    const bool gradient = p.gradient();
    // The column grid padded to whole vectors (the padding repeats the last cell, weight 0).
    s.kx.assign(size_t(pw), s.gx.k.back());
    s.tx.assign(size_t(pw), 0.0f), s.wn.assign(size_t(pw), 0.0f), s.wf.assign(size_t(pw), 0.0f);
    std::copy(s.gx.k.begin(), s.gx.k.end(), s.kx.begin());
    std::copy(s.gx.t.begin(), s.gx.t.end(), s.tx.begin());
    std::copy(s.gx.w_near.begin(), s.gx.w_near.end(), s.wn.begin());
    std::copy(s.gx.w_far.begin(), s.gx.w_far.end(), s.wf.begin());
    RowColumns columns{s.kx.data(), s.tx.data(), s.wn.data(), s.wf.data(), nullptr, nullptr};
    if (gradient) {
        s.dwn.assign(size_t(pw), 0.0f), s.dwf.assign(size_t(pw), 0.0f);
        std::copy(s.gx.dw_near.begin(), s.gx.dw_near.end(), s.dwn.begin());
        std::copy(s.gx.dw_far.begin(), s.gx.dw_far.end(), s.dwf.begin());
        columns.dw_near = s.dwn.data(), columns.dw_far = s.dwf.data();
    }
    const StratumRow row = stratum_row_setup(model, channel, si, seed, kt, s.split);
    s.row.assign(size_t(pw), 0.0f);
    if (gradient) s.row_x.assign(size_t(pw), 0.0f), s.row_y.assign(size_t(pw), 0.0f);
    for (int r = 0; r < th; ++r) {
        RowLine line{s.gy.k[r], s.gy.t[r], s.gy.w_near[r], s.gy.w_far[r], 0.0f, 0.0f};
        std::fill(s.row.begin(), s.row.end(), 0.0f);
        float* a = p.value + size_t(r) * p.stride;
        if (!gradient) {
            stratum_row(row, pw, columns, line, s.row.data());
            for (int c = 0; c < tw; ++c) a[c] += s.row[c];
            continue;
        }
        line.dw_near = s.gy.dw_near[r], line.dw_far = s.gy.dw_far[r];
        std::fill(s.row_x.begin(), s.row_x.end(), 0.0f), std::fill(s.row_y.begin(), s.row_y.end(), 0.0f);
        stratum_row_gradient(row, pw, columns, line, s.row.data(), s.row_x.data(), s.row_y.data());
        float *ax = p.dx + size_t(r) * p.stride, *ay = p.dy + size_t(r) * p.stride;
        for (int c = 0; c < tw; ++c) a[c] += s.row[c], ax[c] += s.row_x[c], ay[c] += s.row_y[c];
    }
}

// A stratum of cells larger than a pixel: per cell touching the tile, in row-major order, its
// draws, then its terms over its runs.
void per_cell_stratum(const Model& model, const Channel& ch, uint32_t channel, uint32_t si, uint32_t seed,
                      const float* kt, bool direct, TileScratch& s, const Planes& p) {
    const Stratum& st = ch.strata[si];
    const int32_t kx0 = s.gx.k.front(), kx1 = s.gx.k.back() + 1;
    const int32_t ky0 = s.gy.k.front(), ky1 = s.gy.k.back() + 1;
    // Column runs once per stratum, not once per cell row.
    s.column_runs.resize(size_t(kx1 - kx0 + 1));
    for (int32_t cx = kx0; cx <= kx1; ++cx) {
        Run& run = s.column_runs[cx - kx0];
        cell_run(s.gx, cx, st.delta, run);
        if (!direct) pad_run(run);
    }
    const uint32_t base = cell_key_base(seed, stratum_stream(channel, si));
    for (int32_t cy = ky0; cy <= ky1; ++cy) {
        cell_run(s.gy, cy, st.delta, s.ry);
        const uint32_t row = cell_row_term(cy);
        if (!direct)
            row_segments(s, s.ry, (double(cy) + 0.5) * double(st.delta), s.row_segments);  // centre as grid_point()
        for (int32_t cx = kx0; cx <= kx1; ++cx) {
            const Run& rx = s.column_runs[cx - kx0];
            const uint32_t key = cell_key_from_base(base, cx, row);
            cell_terms(model, ch, st, key, kt, s.terms);
            const CellTerms& t = s.terms;
            if (direct)
                accumulate_cell_direct(s, p, rx, s.ry, t.count, t.amp.data(), t.fx.data(), t.fy.data(), t.ph.data());
            else
                accumulate_cell(s, p, rx, s.ry, s.row_segments, t.count, t.amp.data(), t.fx.data(), t.fy.data(),
                                t.ph.data());
        }
    }
}

}  // namespace

void random_phase_tile(const Model& model, uint32_t channel, const EvalPlan& plan, double pixel, TileScratch& s,
                       const Planes& p) {
    const Channel& ch = model.channels[channel];
    const float* kt = plan.entry_attenuation[channel] ? plan.entry_attenuation[channel]->data() : nullptr;
    for (uint32_t si = 0; si < ch.strata.size(); ++si) {
        // Under a footprint wide against its wavelengths or its cells the stratum is left out.
        if ((plan.skipped_strata[channel] >> si) & 1U) continue;
        const Stratum& st = ch.strata[si];
        axis_grid(s.xs, st.delta, s.gx, p.gradient());
        axis_grid(s.ys, st.delta, s.gy, p.gradient());
        if (st.delta <= kPerPixelCells * pixel)
            per_pixel_stratum(model, channel, si, plan.params.seed, kt, s, p);
        else
            per_cell_stratum(model, ch, channel, si, plan.params.seed, kt, st.delta <= kDirectCellPixels * pixel, s, p);
    }
}

}  // namespace lrp
