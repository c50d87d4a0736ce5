// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R at points in any order (eqs. M11-M13, M19; docs/engine.md "Points"): the
// reference's arithmetic (structure_layer()) split where its reads share work. A point's site
// (where turbulence moves it, the shifted copies over it and their weights) serves every channel;
// its Catmull-Rom taps serve every channel whose raster has the same grid; a run of points shares
// its shift rows' staggers and its cells' displacements. The point evaluator uses them, and the
// fast engine's tiles whose structure goes per pixel (turbulence, shift cells under 2 pixels).
#pragma once

#include <cstdint>

#include <lrp/evaluate.h>

#include "src/eval/structure_table.h"
#include "src/eval/structure_value.h"

namespace lrp {

// Where a point's structure is read (structure_layer() up to the raster): the position q that
// turbulence moves it to (M13) and its Jacobian, and the shifted copies over q (M12) in
// shifted_structure_value()'s order, with their weights and the weights' derivatives.
struct StructureSite {
    double qx, qy;
    float jac[4];
    int copies;  // -1: unshifted (Layer::Structure), n_R read at q itself
    double dx[4], dy[4];
    float weight[4], weight_x[4], weight_y[4];  // wx wy, (dwx) wy, wx (dwy)
};

// A run's share of the shift grid (M12): its rows' staggers and its cells' displacements, each
// computed once (direct-mapped caches of shift_row_offset() and shift_displacement(): the same
// values). For one frame and seed.
class ShiftCache {
  public:
    double stagger(const ShiftFrame& f, uint32_t seed, int32_t row);
    void displacement(const ShiftFrame& f, uint32_t seed, int32_t col, int32_t row, double stagger, double& dx,
                      double& dy);

  private:
    static constexpr uint32_t kRows = 64, kCellBits = 8;
    struct Row {
        int32_t row = 0;
        bool valid = false;
        double stagger = 0;
    } rows_[kRows];
    struct Cell {
        int32_t col = 0, row = 0;
        bool valid = false;
        double dx = 0, dy = 0;
    } cells_[1U << kCellBits];
};

// The sites of n points (px[k], py[k]) under `params` (its layer, seed, turbulence) and the
// shift frame `f` (shift_frame() of the model and the plan's footprint); with `gradient`, the
// Jacobian and the weights' derivatives too.
void structure_sites(const Model& model, const EvalParams& params, const ShiftFrame& f, int n, const double* px,
                     const double* py, bool gradient, ShiftCache& cache, StructureSite* site);

// The Catmull-Rom taps of a site's reads (table_taps() of each copy's position), for the raster
// grid they were made for (nx 0: none yet). Start each site's with a fresh one.
struct SiteTaps {
    uint32_t nx = 0, ny = 0;
    double width = 0, height = 0;
    bool slopes = false;
    TableTaps x[4], y[4];
};

// n_R of channel c at the n sites, without the mean (the plan's table or the model's raster, M11,
// M19), and with `gradient` its gradient through the warp (M21): structure_layer()'s values bit
// for bit. taps[k] is made for the channel's raster grid, or reused where it already is.
void structure_at_sites(const Model& model, const EvalPlan& plan, uint32_t c, int n, const StructureSite* site,
                        SiteTaps* taps, bool gradient, float* value, float* gx, float* gy);

}  // namespace lrp
