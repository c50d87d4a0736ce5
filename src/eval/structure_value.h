// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R at one point, written plainly (docs/method.md, sections 10-12): blocks
// blended with the squared window (eq. M11), random shifting (eq. M12), and, under a footprint,
// the filtered table (eq. M19). Each takes an optional `gradient` (d/dx, d/dy; eq. M21).
#pragma once

#include <cstdint>

#include <lrp/evaluate.h>

#include "eval/grid.h"

namespace lrp {

// n_R at (x, y), without the mean: periodic with period (width, height). With a table (eq. M19),
// the table's value; else the blocks, each cosine attenuated under `footprint` (eq. M17).
float structure_value(const Structure& st, uint32_t width, uint32_t height, double x, double y,
                      Footprint footprint = {}, const StructureTable* table = nullptr, float* gradient = nullptr);

// The offset (texture units) by which half-period cell (cx, cy) of the shift grid reads n_R
// (eq. M12): 1/2 t (width, height), t uniform in [0, 2)^2 from the cell's hash.
void shift_offset(uint32_t seed, int32_t cx, int32_t cy, uint32_t width, uint32_t height, double& ox, double& oy);

// The half-period cells of the shift grid about (x, y) and their cross-fade weights (eq. M12;
// shift_window_pair), with derivatives per texture unit when asked: the shift grid's
// Neighbourhood (eval/grid.h). Cell (k + a, l + b) is read with shift_offset() where its weight
// wx[a] wy[b] is not 0.
Neighbourhood shift_neighbourhood(double x, double y, uint32_t width, uint32_t height, bool derivatives);

// n_R with random shifting (eq. M12): the period's half-cells each see n_R shifted by a hashed
// offset, cross-faded with the power-complementary window.
float shifted_structure_value(const Structure& st, uint32_t width, uint32_t height, uint32_t seed, double x,
                              double y, Footprint footprint = {}, const StructureTable* table = nullptr,
                              float* gradient = nullptr);

// n_R as the layers read it (supplement section 3): at the position turbulence moves (x, y) to
// (eq. M13), unshifted for Layer::Structure, else shifted (M12); its gradient, if asked, through
// the warp by the chain rule (eq. M21). `st`, `footprint` and `table` as for structure_value().
float structure_layer(const Model& model, const EvalParams& params, const Structure& st, Footprint footprint,
                      const StructureTable* table, double x, double y, float* gradient = nullptr);

}  // namespace lrp
