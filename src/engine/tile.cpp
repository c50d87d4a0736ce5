// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/tile.h"

#include <algorithm>
#include <cmath>

#include "src/core/window.h"
#include "src/eval/grid.h"

namespace lrp {

void axis_grid(const std::vector<double>& pos, double side, AxisGrid& g, bool derivatives, float shift_inverse,
               float shift_correlation) {
    const bool shift = shift_inverse > 0.0f;
    const size_t n = pos.size();
    g.k.resize(n), g.t.resize(n), g.w_near.resize(n), g.w_far.resize(n);
    g.dw_near.resize(derivatives ? n : 0), g.dw_far.resize(derivatives ? n : 0);
    const float per_unit = float(1.0 / side);  // d/dx = d/dt / side, as neighbourhood()
    if (!shift) {
        // The window vectorised, where every cell index fits an int32 (window_grid).
        const double limit = 2.0e9 * side;
        bool fits = true;
        for (size_t i = 0; i < n; ++i) fits = fits && std::fabs(pos[i]) < limit;
        if (fits) {
            window_grid(int(n), pos.data(), side, per_unit, g.k.data(), g.t.data(), g.w_near.data(), g.w_far.data(),
                        derivatives ? g.dw_near.data() : nullptr, derivatives ? g.dw_far.data() : nullptr);
            return;
        }
    }
    for (size_t i = 0; i < n; ++i) {
        const GridPoint p = grid_point(pos[i], side);
        g.k[i] = p.k, g.t[i] = p.t;
        if (!derivatives) {
            if (shift)
                shift_window_pair(p.t, shift_inverse, shift_correlation, g.w_near[i], g.w_far[i]);
            else
                window_pair(p.t, g.w_near[i], g.w_far[i]);
            continue;
        }
        if (shift)
            shift_window_pair_derivative(p.t, shift_inverse, shift_correlation, g.w_near[i], g.w_far[i], g.dw_near[i],
                                         g.dw_far[i]);
        else
            window_pair_derivative(p.t, g.w_near[i], g.w_far[i], g.dw_near[i], g.dw_far[i]);
        g.dw_near[i] *= per_unit, g.dw_far[i] *= per_unit;
    }
}

void cell_run(const AxisGrid& g, int32_t cell, float side, Run& run) {
    const int n = int(g.k.size());
    int b = 0;
    while (b < n && g.k[b] < cell - 1) ++b;
    int e = b;
    while (e < n && g.k[e] <= cell) ++e;
    run.begin = b, run.end = e;
    const bool slopes = g.derivatives();
    run.weight.resize(size_t(e - b)), run.offset.resize(size_t(e - b)), run.slope.resize(slopes ? size_t(e - b) : 0);
    for (int i = b; i < e; ++i) {
        const bool near = g.k[i] == cell;  // the cell is k (near) or k + 1 (far)
        run.weight[i - b] = near ? g.w_near[i] : g.w_far[i];
        run.offset[i - b] = (g.t[i] - (near ? 0.0f : 1.0f)) * side;
        if (slopes) run.slope[i - b] = near ? g.dw_near[i] : g.dw_far[i];
    }
}

void trim_run(Run& run) {
    int b = 0, e = run.end - run.begin;
    while (b < e && run.weight[b] == 0.0f) ++b;
    while (e > b && run.weight[e - 1] == 0.0f) --e;
    for (std::vector<float>* v : {&run.weight, &run.offset, &run.slope}) {
        if (v->empty()) continue;
        v->erase(v->begin() + e, v->end());
        v->erase(v->begin(), v->begin() + b);
    }
    run.end = run.begin + e, run.begin += b;
}

void pad_run(Run& run) {
    const size_t n = size_t(padded(run.end - run.begin));
    run.weight.resize(n, 0.0f), run.offset.resize(n, 0.0f);
    if (!run.slope.empty()) run.slope.resize(n, 0.0f);
}

// The anchors of a cell's rows (row_factors). A row at texture position y is row
// l = floor((y - centre) / scale) of the cell's own grid; rows 8 m + 4 of that grid anchor the
// rows within 4 before and 3 after them. The anchor is a row of the view (its position computed
// as the view's rows are), found from y alone, so the same position gives the same factors in any
// tile and any view of the same scale that holds it.
void row_segments(const TileScratch& s, const Run& ry, double centre, std::vector<RowSegment>& out) {
    out.clear();
    const TileRows& rows = s.rows;
    const double per_row = 1.0 / rows.scale;
    for (int r = 0, nr = ry.end - ry.begin; r < nr; ++r) {
        const int64_t l = int64_t(std::floor((s.ys[size_t(ry.begin + r)] - centre) * per_row));
        const int64_t anchor_l = (l & ~int64_t(7)) + 4;  // floor to a multiple of 8, negative rows too
        const int anchor = r - int(l - anchor_l);        // in run rows
        if (!out.empty() && out.back().anchor == anchor && out.back().end == r) {
            out.back().end = r + 1;
            continue;
        }
        RowSegment seg;
        seg.begin = r, seg.end = r + 1, seg.anchor = anchor;
        const int64_t view_row = rows.first_row + ry.begin + anchor;
        seg.offset = float(pixel_to_texture(rows.origin, rows.scale, view_row) - centre);
        out.push_back(seg);
    }
}

void accumulate_cell(TileScratch& s, const Planes& p, const Run& rx, const Run& ry,
                     const std::vector<RowSegment>& segments, int terms, const float* amp, const float* fx,
                     const float* fy, const float* ph) {
    const int nc = rx.end - rx.begin, nr = ry.end - ry.begin;
    if (nc <= 0 || nr <= 0 || terms <= 0) return;
    // Columns padded with zero weights to whole vectors of accumulate_terms (pad_run: their
    // factors are 0, the slack columns of the accumulator receive + 0); rows to whole row blocks
    // (their sums are dropped) and the terms of a row to whole chunks of row_factors (fy is
    // readable that far).
    const int pc = padded(nc), pr = (nr + kAccumulateRows - 1) / kAccumulateRows * kAccumulateRows;
    const int jstride = padded(terms);
    const bool gradient = p.gradient();
    const int nseg = int(segments.size());
    const float step = float(s.rows.scale);
    s.ar.resize(size_t(terms) * pc), s.ai.resize(s.ar.size());
    // row_factors writes the run's rows; those past it are read by whole row blocks: zero.
    const size_t written = size_t(nr) * jstride, size = size_t(pr) * jstride;
    s.br.resize(size), s.bi.resize(size);
    std::fill(s.br.begin() + written, s.br.end(), 0.0f), std::fill(s.bi.begin() + written, s.bi.end(), 0.0f);
    const size_t at = size_t(ry.begin) * p.stride + rx.begin;
    if (!gradient) {
        cell_factors(terms, pc, amp, fx, ph, rx.weight.data(), rx.offset.data(), s.ar.data(), s.ai.data());
        row_factors(terms, jstride, fy, step, nseg, segments.data(), ry.weight.data(), nullptr, s.br.data(),
                    s.bi.data(), nullptr, nullptr);
        accumulate_terms(p.value + at, p.stride, nr, pc, terms, s.ar.data(), s.ai.data(), s.br.data(), s.bi.data(),
                         jstride);
        return;
    }
    s.axr.resize(s.ar.size()), s.axi.resize(s.ar.size());
    s.byr.resize(size), s.byi.resize(size);
    std::fill(s.byr.begin() + written, s.byr.end(), 0.0f), std::fill(s.byi.begin() + written, s.byi.end(), 0.0f);
    cell_factors_slope(terms, pc, amp, fx, ph, rx.weight.data(), rx.slope.data(), rx.offset.data(), s.ar.data(),
                       s.ai.data(), s.axr.data(), s.axi.data());
    row_factors(terms, jstride, fy, step, nseg, segments.data(), ry.weight.data(), ry.slope.data(), s.br.data(),
                s.bi.data(), s.byr.data(), s.byi.data());
    const TermFactors f{s.ar.data(), s.ai.data(),  s.axr.data(), s.axi.data(), s.br.data(),
                        s.bi.data(), s.byr.data(), s.byi.data(), jstride};
    accumulate_terms_gradient(p.value + at, p.dx + at, p.dy + at, p.stride, nr, pc, terms, f);
}

void accumulate_cell_direct(TileScratch& s, const Planes& p, const Run& rx, const Run& ry, int terms, const float* amp,
                            const float* fx, const float* fy, const float* ph) {
    const int nc = rx.end - rx.begin, nr = ry.end - ry.begin;
    if (nc <= 0 || nr <= 0 || terms <= 0) return;
    const int n = nc * nr, pn = padded(n);
    const bool gradient = p.gradient();
    s.ox.assign(size_t(pn), 0.0f), s.oy.assign(size_t(pn), 0.0f), s.ar.resize(size_t(pn));
    for (int r = 0; r < nr; ++r)
        for (int c = 0; c < nc; ++c) s.ox[size_t(r) * nc + c] = rx.offset[c], s.oy[size_t(r) * nc + c] = ry.offset[r];
    if (gradient) {
        s.axr.resize(size_t(pn)), s.axi.resize(size_t(pn));
        cell_direct_gradient(terms, pn, amp, fx, fy, ph, s.ox.data(), s.oy.data(), s.ar.data(), s.axr.data(),
                             s.axi.data());
    } else {
        cell_direct(terms, pn, amp, fx, fy, ph, s.ox.data(), s.oy.data(), s.ar.data());
    }
    for (int r = 0; r < nr; ++r) {
        const size_t row = size_t(ry.begin + r) * p.stride + rx.begin;
        float* v = p.value + row;
        for (int c = 0; c < nc; ++c) v[c] += rx.weight[c] * ry.weight[r] * s.ar[size_t(r) * nc + c];
        if (!gradient) continue;
        // d/dx (W local) = W' local + W local', W = wx wy.
        float *vx = p.dx + row, *vy = p.dy + row;
        for (int c = 0; c < nc; ++c) {
            const size_t k = size_t(r) * nc + c;
            const float w = rx.weight[c] * ry.weight[r];
            vx[c] += rx.slope[c] * ry.weight[r] * s.ar[k] + w * s.axr[k];
            vy[c] += rx.weight[c] * ry.slope[r] * s.ar[k] + w * s.axi[k];
        }
    }
}

}  // namespace lrp
