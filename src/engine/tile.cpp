// SPDX-License-Identifier: BSD-3-Clause
#include "engine/tile.h"

#include <algorithm>

#include "core/window.h"
#include "eval/grid.h"

namespace lrp {

void axis_grid(const std::vector<double>& pos, double side, AxisGrid& g, bool derivatives, float shift_inverse,
               float shift_correlation) {
    const bool shift = shift_inverse > 0.0f;
    const size_t n = pos.size();
    g.k.resize(n), g.t.resize(n), g.w_near.resize(n), g.w_far.resize(n);
    g.dw_near.resize(derivatives ? n : 0), g.dw_far.resize(derivatives ? n : 0);
    const float per_unit = float(1.0 / side);  // d/dx = d/dt / side, as neighbourhood()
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
            shift_window_pair_derivative(p.t, shift_inverse, shift_correlation, g.w_near[i], g.w_far[i], g.dw_near[i], g.dw_far[i]);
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

namespace {

// A run copied into padded buffers (zero weights and slopes in the padding).
void pad_run(const Run& r, int n, int pn, std::vector<float>& w, std::vector<float>& o, std::vector<float>& d,
             bool slopes) {
    w.assign(size_t(pn), 0.0f), o.assign(size_t(pn), 0.0f);
    std::copy(r.weight.begin(), r.weight.begin() + n, w.begin());
    std::copy(r.offset.begin(), r.offset.begin() + n, o.begin());
    if (slopes) d.assign(size_t(pn), 0.0f), std::copy(r.slope.begin(), r.slope.begin() + n, d.begin());
}

}  // namespace

void accumulate_cell(TileScratch& s, const Planes& p, const Run& rx, const Run& ry, int terms, const float* amp,
                     const float* fx, const float* fy, const float* ph) {
    const int nc = rx.end - rx.begin, nr = ry.end - ry.begin;
    if (nc <= 0 || nr <= 0 || terms <= 0) return;
    // Both runs padded with zero weights (their factors are 0): columns to whole vectors of
    // accumulate_terms (the slack columns of the accumulator receive + 0), rows to kFactorLanes,
    // which covers its whole row blocks.
    static_assert(kFactorLanes % kAccumulateRows == 0, "padded rows cover whole row blocks");
    const int pc = padded(nc), pr = (nr + kFactorLanes - 1) / kFactorLanes * kFactorLanes;
    const bool gradient = p.gradient();
    pad_run(rx, nc, pc, s.wx, s.ox, s.sx_, gradient);
    pad_run(ry, nr, pr, s.wy, s.oy, s.sy_, gradient);
    s.ar.resize(size_t(terms) * pc), s.ai.resize(s.ar.size());
    s.br.resize(size_t(terms) * pr), s.bi.resize(s.br.size());
    const size_t at = size_t(ry.begin) * p.stride + rx.begin;
    if (!gradient) {
        cell_factors(terms, pc, amp, fx, ph, s.wx.data(), s.ox.data(), s.ar.data(), s.ai.data());
        cell_factors(terms, pr, nullptr, fy, nullptr, s.wy.data(), s.oy.data(), s.br.data(), s.bi.data());
        accumulate_terms(p.value + at, p.stride, nr, pc, terms, s.ar.data(), s.ai.data(), s.br.data(), s.bi.data(), pr);
        return;
    }
    s.axr.resize(s.ar.size()), s.axi.resize(s.ar.size()), s.byr.resize(s.br.size()), s.byi.resize(s.br.size());
    cell_factors_slope(terms, pc, amp, fx, ph, s.wx.data(), s.sx_.data(), s.ox.data(), s.ar.data(), s.ai.data(),
                       s.axr.data(), s.axi.data());
    cell_factors_slope(terms, pr, nullptr, fy, nullptr, s.wy.data(), s.sy_.data(), s.oy.data(), s.br.data(),
                       s.bi.data(), s.byr.data(), s.byi.data());
    const TermFactors f{s.ar.data(), s.ai.data(), s.axr.data(), s.axi.data(),
                        s.br.data(), s.bi.data(), s.byr.data(), s.byi.data(), pr};
    accumulate_terms_gradient(p.value + at, p.dx + at, p.dy + at, p.stride, nr, pc, terms, f);
}

void accumulate_cell_direct(TileScratch& s, const Planes& p, const Run& rx, const Run& ry, int terms,
                            const float* amp, const float* fx, const float* fy, const float* ph) {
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
