// SPDX-License-Identifier: BSD-3-Clause
// A point against a grid of cells (eq. M1) and the window weights of the 2 x 2 cells around it
// (eq. M2), with their derivatives (eq. M21): shared by every part of the reference evaluator
// and by the fast engine's per-axis grids.
#pragma once

#include <cmath>
#include <cstdint>

#include "src/core/window.h"

namespace lrp {

// floor(x), exactly, for |x| < 2^62 (every coordinate here is below 2^31 cells): a truncation and
// a correction, inline, where std::floor is a libm call on the x86-64 baseline.
inline double floor_exact(double x) {
    const double t = double(int64_t(x));
    return t > x ? t - 1.0 : t;
}

// Eq. M1: position of x between the centres of cells k and k + 1 of side `side` (centres at
// (k + 1/2) side), t in [0, 1). In double, so that huge coordinates address cells exactly.
struct GridPoint {
    int32_t k;
    float t;
};
inline GridPoint grid_point(double x, double side) {
    const double u = x / side - 0.5;
    const double f = floor_exact(u);
    return {int32_t(int64_t(f)), float(u - f)};
}

// The 2 x 2 cells of a grid of cells (sx x sy) around (x, y) and their window weights (M1, M2):
// cell (k + a, l + b) has weight wx[a] * wy[b] and the point at offset ((tx - a) sx, (ty - b) sy)
// from its centre. With derivatives, dwx[a] = d wx[a] / dx (per texture unit), likewise dwy.
struct Neighbourhood {
    GridPoint gx, gy;
    float wx[2], wy[2];
    float dwx[2], dwy[2];
};
// The same with another window pair (`pair(t, near, far)`, `pair_derivative(t, near, far, dnear,
// dfar)`, derivatives per cell): the shift grid's cross-fade (structure_value.h).
template <class Pair, class PairDerivative>
inline Neighbourhood neighbourhood_with(double x, double y, double sx, double sy, bool derivatives, Pair pair,
                                        PairDerivative pair_derivative) {
    Neighbourhood n{grid_point(x, sx), grid_point(y, sy), {0, 0}, {0, 0}, {0, 0}, {0, 0}};
    if (!derivatives) {
        pair(n.gx.t, n.wx[0], n.wx[1]);
        pair(n.gy.t, n.wy[0], n.wy[1]);
        return n;
    }
    pair_derivative(n.gx.t, n.wx[0], n.wx[1], n.dwx[0], n.dwx[1]);
    pair_derivative(n.gy.t, n.wy[0], n.wy[1], n.dwy[0], n.dwy[1]);
    // d/dx = d/dt / side.
    const float ix = float(1.0 / sx), iy = float(1.0 / sy);
    n.dwx[0] *= ix, n.dwx[1] *= ix, n.dwy[0] *= iy, n.dwy[1] *= iy;
    return n;
}
inline Neighbourhood neighbourhood(double x, double y, double sx, double sy, bool derivatives = false) {
    return neighbourhood_with(x, y, sx, sy, derivatives, window_pair, window_pair_derivative);
}

// The index of cell k + a on a grid whose indices wrap at 2^32 (two's complement).
inline int32_t neighbour(int32_t k, int a) { return int32_t(uint32_t(k) + uint32_t(a)); }

inline double wrap_period(double x, double period) { return x - period * floor_exact(x / period); }

}  // namespace lrp
