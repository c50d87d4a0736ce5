// SPDX-License-Identifier: BSD-3-Clause
// What the fast engine's tile functions share: a tile's per-axis grids and runs (eqs. M1, M2,
// M12), its scratch space, and the accumulation of one cell's terms into the tile (eq. 1 and
// M11 factorised; docs/engine.md).
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/evaluate.h>

#include "src/engine/tile_kernels.h"
#include "src/eval/structure_table.h"

namespace lrp {

// One axis of a tile against a grid of cells of side `side` (eq. M1): per pixel, the cell k
// before it, the fraction t, the two window weights and, with derivatives, their derivatives per
// texture unit (eq. M21).
struct AxisGrid {
    std::vector<int32_t> k;
    std::vector<float> t, w_near, w_far, dw_near, dw_far;
    bool derivatives() const { return !dw_near.empty(); }
};
// `shift_inverse` > 0 selects the shift grid's cross-fade (eq. M12, M12b) of that inverse fade and
// that correlation of neighbouring copies instead of the window.
void axis_grid(const std::vector<double>& pos, double side, AxisGrid& g, bool derivatives, float shift_inverse = 0,
               float shift_correlation = 0);

// The pixels of one axis that a cell touches: a run [begin, end) with per-pixel weight, offset
// from the cell centre and (with derivatives) the weight's slope. Positions are monotone along a
// tile, so the run is contiguous.
struct Run {
    int begin = 0, end = 0;
    std::vector<float> weight, slope, offset;
};
// Pixels whose cell k or k + 1 is `cell` (k non-decreasing along the axis).
void cell_run(const AxisGrid& g, int32_t cell, float side, Run& run);
// Drops the pixels of zero weight at the ends of a run (the shift grid's plateaus, where the
// slope is 0 too); weights rise then fall along a run, so zeros only sit at its ends.
void trim_run(Run& run);

// n rounded up to whole vectors of the kernels.
inline int padded(int n) { return (n + kAccumulateLanes - 1) / kAccumulateLanes * kAccumulateLanes; }

// The accumulators of one channel over the tile, row stride `stride` floats (slack for the
// kernels' padded columns): its value and, for the height channel when a gradient is asked, its
// derivatives (dx null otherwise).
struct Planes {
    float* value = nullptr;
    float* dx = nullptr;
    float* dy = nullptr;
    int stride = 0;
    bool gradient() const { return dx != nullptr; }
    Planes offset(size_t at) const { return {value + at, dx ? dx + at : nullptr, dy ? dy + at : nullptr, stride}; }
};

// Where a tile's rows sit in its view: row r is the view's row first_row + r, at texture position
// pixel_to_texture(origin, scale, first_row + r). Row factors anchor at rows of the view
// (row_factors), which keeps a pixel's value independent of the tiling.
struct TileRows {
    int64_t first_row = 0;
    double origin = 0, scale = 1;
};

// One cell's terms of a stratum (eq. 1): cosine_draws()'s draws, then the terms kept, amplitude,
// frequency and phase.
struct CellTerms {
    std::vector<uint32_t> draw_table;
    std::vector<float> draw_jx, draw_jy, draw_phase;
    std::vector<float> amp, fx, fy, ph;  // fy padded to padded(count) (row_factors reads chunks)
    int count = 0;                       // the terms kept
};
// The terms of the cell with key `key` (cell_key()) of stratum `st` of channel `ch`, its draws
// hashed for all the stratum's cosines at once: each frequency its table entry's, jittered in its
// bin; under the K table `kt` (null: none; eq. M17) attenuated by the entry's K and the negligible
// ones (K = 0) left out, the others in their order (a left-out term adds 0 to the reference's sum,
// so the sums keep the reference's bits).
void cell_terms(const Model& model, const Channel& ch, const Stratum& st, uint32_t key, const float* kt, CellTerms& t);

// Scratch space for one tile, reused across tiles of a thread.
struct TileScratch {
    std::vector<double> xs, ys, sx, sy;  // texture positions of the tile's columns and rows
    TileRows rows;                       // and where its rows are in the view
    AxisGrid gx, gy;
    Run ry;
    std::vector<Run> column_runs;
    // One cell's padded runs and factors (and their derivatives).
    std::vector<float> wx, sx_, ox, wy, sy_, oy, ar, ai, br, bi, axr, axi, byr, byi;
    std::vector<RowSegment> row_segments;  // one cell's row anchors
    CellTerms terms;                       // one cell's terms
    // stratum_row's padded column grid and row outputs.
    std::vector<int32_t> kx;
    std::vector<float> tx, wn, wf, dwn, dwf, row, row_x, row_y;
    std::vector<float> split;                                  // StratumRow::split
    std::vector<float> plane[kMaxChannels], plane_x, plane_y;  // the accumulators
    std::vector<float> index, coord, red, green, blue;         // one row of a colour model
    std::vector<TableTaps> column_taps, row_taps;              // the structure raster
    std::vector<float> raster_rows;                            // its rows' sums (structure_tile.cpp)
};

// Pads a run's weights, offsets and slopes with zeros to padded(its length) (zero weights make
// zero factors), as accumulate_cell reads its columns.
void pad_run(Run& run);

// The anchors of the rows of run `ry` of a cell whose centre is at texture position `centre`
// (row_factors): the same for every cell of a row of cells.
void row_segments(const TileScratch& s, const Run& ry, double centre, std::vector<RowSegment>& out);

// Terms of one local noise, accumulated into `p` (eq. M1-M4): term j has
// amplitude amp[j], frequency (fx[j], fy[j]) and phase ph[j] (cycles), on the columns run `rx`
// (padded by pad_run) and the rows run `ry` with its row_segments() (fy readable, any finite
// values, up to padded(terms)): by the separable factors
// (2 FMAs per term and pixel, 6 with the gradient), the row factors by row_factors.
void accumulate_cell(TileScratch& s, const Planes& p, const Run& rx, const Run& ry,
                     const std::vector<RowSegment>& segments, int terms, const float* amp, const float* fx,
                     const float* fy, const float* ph);

// The same for a small cell, evaluated directly (cell_direct), times the window weights.
void accumulate_cell_direct(TileScratch& s, const Planes& p, const Run& rx, const Run& ry, int terms, const float* amp,
                            const float* fx, const float* fy, const float* ph);

// The stratum_row() / stratum_points() set-up of stratum `si` of channel `channel` under `seed`
// and the view's K table `kt` (null: none): its hash base, cosines and tables, and, where the
// table has at most kRowTable entries, `split` filled and pointed at (StratumRow::split), so it
// must outlive the row.
StratumRow stratum_row_setup(const Model& model, uint32_t channel, uint32_t si, uint32_t seed, const float* kt,
                             std::vector<float>& split);

// The random-phase noise of channel `channel` over the tile (eq. 1; the strata `plan` leaves out
// skipped), `pixel` the larger side of a pixel in texture units.
void random_phase_tile(const Model& model, uint32_t channel, const EvalPlan& plan, double pixel, TileScratch& s,
                       const Planes& p);

// The structure n_R of channel `channel` over the tile as plan.params.layer reads it (eqs. M11,
// M12, M13, M19).
void structure_tile(const Model& model, uint32_t channel, const EvalPlan& plan, double pixel, TileScratch& s,
                    const Planes& p);

}  // namespace lrp
