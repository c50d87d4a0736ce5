// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R at one point, written plainly (docs/method.md, sections 11-12): the raster
// read by Catmull-Rom interpolation (eq. M11; a view's filtered table under a footprint, M19), and
// random shifting (eq. M12): staggered rows of square cells, each showing the raster displaced
// into the example. Each takes an optional `gradient` (d/dx, d/dy; eq. M21).
#pragma once

#include <cstdint>

#include <lrp/evaluate.h>

#include "src/core/window.h"
#include "src/eval/grid.h"
#include "src/eval/structure_table.h"

namespace lrp {

// n_R at (x, y), without the mean: periodic with period (width, height). The view's table where
// it has one (a footprint, eq. M19), else the model's raster.
float structure_value(const Structure& st, uint32_t width, uint32_t height, double x, double y,
                      const StructureTable* table = nullptr, float* gradient = nullptr);

// What random shifting needs of a model (eq. M12), derived once: the grid (ShiftGrid's fields
// rounded to multiples of 2^-8 texel, so that every decision below is exact in float as in
// double while positions stay under 2^15 texels; the fades' reciprocals in float), a row's random
// share of a cell (share_count steps of share_step), where a cell may read (its read centre O in
// [lo, lo + span] per axis, so that the cell and its fade band stay a margin inside the example;
// span < 0: anywhere in the period, the example being too small for a cell), and the lattice its
// displacement snaps to (always rank 2: a rank-1 lattice gets a's perpendicular as b).
struct ShiftFrame {
    double cell_x = 0, cell_y = 0, origin_x = 0, origin_y = 0, shear = 0;
    double share_step = 0;
    uint32_t share_count = 1;
    float fade_x = 1, fade_y = 1;                  // the fades' shares of a cell, widened to the footprint
    float inverse_fade_x = 1, inverse_fade_y = 1;  // their reciprocals (float, as the mirrors get them)
    float correlation_x = 0, correlation_y = 0;    // the grid's (ShiftGrid)
    double width = 0, height = 0;
    double lo_x = 0, span_x = -1, lo_y = 0, span_y = -1;
    uint32_t rank = 0;            // 0 or 2
    double a[2] = {}, b[2] = {};  // lattice vectors
    double inverse[4] = {};       // [a b]^-1, row-major: only to find the nearest lattice point
    bool present() const { return cell_x > 0; }
};
// Under a footprint each fade is at least the footprint's width (a share min(1, max(fade, w /
// cell)) of the cell): a seam narrower than a pixel would alias; the read range stays the
// point-sampled grid's.
ShiftFrame shift_frame(const Model& model, Footprint footprint = {});
// The same of a grid over an example of width x height whose rasters' coarsest sample spacing is
// `spacing` texels (shift_frame(model) of a model with that grid).
ShiftFrame shift_frame(const ShiftGrid& grid, uint32_t width, uint32_t height, double spacing,
                       Footprint footprint = {});

// The random bits of the shift decisions: a row's share of a cell takes kStaggerBits (at most
// 2^kStaggerBits steps), a read centre kReadCentreBits per axis (whole texels of its span, each
// product under 2^31).
constexpr uint32_t kStaggerBits = 12, kReadCentreBits = 11;

// Where row `row` of the shift grid starts its cells along x (texture units): origin_x, plus
// row shear wrapped to [0, cell_x), plus a random share of a cell (k share_step, k < share_count).
double shift_row_offset(const ShiftFrame& f, uint32_t seed, int32_t row);

// The displacement of cell (col, row) (texture units): the point x of the cell reads n_R at
// x + d. Its centre C = ((col + 1/2) cell_x + stagger, origin_y + (row + 1/2) cell_y) maps to a
// read centre O drawn in the frame's range (whole texels from lo); d = O - C snapped to the
// lattice (of the nearest point and its neighbours, the one least out of range, then nearest O),
// then to whole texels (so a render at scale 1 reads the raster at its samples).
void shift_displacement(const ShiftFrame& f, uint32_t seed, int32_t col, int32_t row, double stagger, double& dx,
                        double& dy);

// The shift cells about (x, y) and their cross-fade weights (eq. M12; shift_window_pair), with
// derivatives per texture unit when asked: rows row and row + 1 with weights wy[b]; in row
// row + b, with stagger[b], cells col[b] and col[b] + 1 with weights wx[b][a]. Cell
// (col[b] + a, row + b) weighs wx[b][a] wy[b] (squares summing to 1).
struct ShiftCells {
    int32_t row;
    float wy[2], dwy[2];
    double stagger[2];
    int32_t col[2];
    float wx[2][2], dwx[2][2];
};
ShiftCells shift_cells(const ShiftFrame& f, uint32_t seed, double x, double y, bool derivatives);
// The same with each row's stagger from stagger(row) (shift_row_offset() of the frame and seed,
// or a cache of it: the point evaluator's).
template <class Stagger>
ShiftCells shift_cells_with(const ShiftFrame& f, double x, double y, bool derivatives, const Stagger& stagger);

// n_R with random shifting (eq. M12): each cell sees n_R displaced, cross-faded with the
// power-complementary window.
float shifted_structure_value(const Structure& st, const ShiftFrame& f, uint32_t seed, double x, double y,
                              const StructureTable* table = nullptr, float* gradient = nullptr);

// n_R as the layers read it (supplement section 3): at the position turbulence moves (x, y) to
// (eq. M13), unshifted for Layer::Structure, else shifted (M12); its gradient, if asked, through
// the warp by the chain rule (eq. M21). `table` as for structure_value().
float structure_layer(const Model& model, const EvalParams& params, const Structure& st, const StructureTable* table,
                      double x, double y, float* gradient = nullptr);

// ---- Implementation

template <class Stagger>
ShiftCells shift_cells_with(const ShiftFrame& f, double x, double y, bool derivatives, const Stagger& stagger) {
    ShiftCells c{};
    const GridPoint gy = grid_point(y - f.origin_y, f.cell_y);
    c.row = gy.k;
    if (derivatives) {
        const float per_unit = float(1.0 / f.cell_y);
        shift_window_pair_derivative(gy.t, f.inverse_fade_y, f.correlation_y, c.wy[0], c.wy[1], c.dwy[0], c.dwy[1]);
        c.dwy[0] *= per_unit, c.dwy[1] *= per_unit;
    } else {
        shift_window_pair(gy.t, f.inverse_fade_y, f.correlation_y, c.wy[0], c.wy[1]);
    }
    for (int b = 0; b < 2; ++b) {
        c.stagger[b] = stagger(neighbour(c.row, b));
        const GridPoint gx = grid_point(x - c.stagger[b], f.cell_x);
        c.col[b] = gx.k;
        if (derivatives) {
            const float per_unit = float(1.0 / f.cell_x);
            shift_window_pair_derivative(gx.t, f.inverse_fade_x, f.correlation_x, c.wx[b][0], c.wx[b][1], c.dwx[b][0],
                                         c.dwx[b][1]);
            c.dwx[b][0] *= per_unit, c.dwx[b][1] *= per_unit;
        } else {
            shift_window_pair(gx.t, f.inverse_fade_x, f.correlation_x, c.wx[b][0], c.wx[b][1]);
        }
    }
    return c;
}

}  // namespace lrp
