// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/structure_sites.h"

#include "src/eval/grid.h"
#include "src/eval/turbulence.h"

namespace lrp {

double ShiftCache::stagger(const ShiftFrame& f, uint32_t seed, int32_t row) {
    Row& r = rows_[uint32_t(row) % kRows];
    if (!r.valid || r.row != row) r = {row, true, shift_row_offset(f, seed, row)};
    return r.stagger;
}

void ShiftCache::displacement(const ShiftFrame& f, uint32_t seed, int32_t col, int32_t row, double stagger, double& dx,
                              double& dy) {
    Cell& c = cells_[(uint32_t(col) * 31U + uint32_t(row) * 0x9E3779B1U) >> (32 - kCellBits)];
    if (!c.valid || c.col != col || c.row != row) {
        c.col = col, c.row = row, c.valid = true;
        shift_displacement(f, seed, col, row, stagger, c.dx, c.dy);
    }
    dx = c.dx, dy = c.dy;
}

void structure_sites(const Model& model, const EvalParams& p, const ShiftFrame& f, int n, const double* px,
                     const double* py, bool gradient, ShiftCache& cache, StructureSite* site) {
    const bool shifted = p.layer != Layer::Structure;
    for (int k = 0; k < n; ++k) {
        StructureSite& s = site[k];
        double tx, ty;
        turbulence_offset(model, p.seed, p.turbulence, px[k], py[k], tx, ty, gradient ? s.jac : nullptr);
        s.qx = px[k] + tx, s.qy = py[k] + ty;
        s.copies = -1;
        if (!shifted) continue;
        // Eq. M12 as shifted_structure_value(): the cells about the point. The weights are the
        // same bits with or without their derivatives (window_pair_derivative() calls window_pair()).
        const ShiftCells sc =
            shift_cells_with(f, s.qx, s.qy, gradient, [&](int32_t row) { return cache.stagger(f, p.seed, row); });
        s.copies = 0;
        for (int b = 0; b < 2; ++b) {
            if (sc.wy[b] == 0.0f) continue;  // a plateau
            const int32_t row = neighbour(sc.row, b);
            for (int a = 0; a < 2; ++a) {
                if (sc.wx[b][a] == 0.0f) continue;
                const int i = s.copies++;
                cache.displacement(f, p.seed, neighbour(sc.col[b], a), row, sc.stagger[b], s.dx[i], s.dy[i]);
                s.weight[i] = sc.wx[b][a] * sc.wy[b];
                if (gradient) s.weight_x[i] = sc.dwx[b][a] * sc.wy[b], s.weight_y[i] = sc.wx[b][a] * sc.dwy[b];
            }
        }
    }
}

void structure_at_sites(const Model& model, const EvalPlan& plan, uint32_t c, int n, const StructureSite* site,
                        SiteTaps* taps, bool gradient, float* value, float* gx, float* gy) {
    const RasterRef raster = structure_raster(model.channels[c].structure, model.input_width, model.input_height,
                                              plan.structure_table[c].get());
    for (int k = 0; k < n; ++k) {
        const StructureSite& s = site[k];
        SiteTaps& t = taps[k];
        const int copies = s.copies < 0 ? 1 : s.copies;
        if (t.nx != raster.nx || t.ny != raster.ny || t.width != raster.width || t.height != raster.height ||
            (gradient && !t.slopes)) {
            // Taps with slopes have the same weights as those without (table_taps()).
            t.nx = raster.nx, t.ny = raster.ny, t.width = raster.width, t.height = raster.height, t.slopes = gradient;
            for (int i = 0; i < copies; ++i) {
                const double x = s.copies < 0 ? s.qx : s.qx + s.dx[i], y = s.copies < 0 ? s.qy : s.qy + s.dy[i];
                t.x[i] = table_taps(x, raster.nx, raster.width, gradient);
                t.y[i] = table_taps(y, raster.ny, raster.height, gradient);
            }
        }
        float v = 0.0f, g[2] = {0.0f, 0.0f};
        if (s.copies < 0) {
            if (gradient) table_gradient(raster, t.x[0], t.y[0], g);
            v = table_value(raster, t.x[0], t.y[0]);
        } else {
            for (int i = 0; i < s.copies; ++i) {
                float r[2] = {0.0f, 0.0f};
                if (gradient) table_gradient(raster, t.x[i], t.y[i], r);
                const float sv = table_value(raster, t.x[i], t.y[i]);
                v += s.weight[i] * sv;
                if (gradient) {
                    g[0] += s.weight_x[i] * sv + s.weight[i] * r[0];
                    g[1] += s.weight_y[i] * sv + s.weight[i] * r[1];
                }
            }
        }
        value[k] = v;
        if (gradient) {
            // grad n_R(q(x)) = J_q^T (grad n_R)(q), q(x) = x + sigma n_T(x).
            gx[k] = g[0] * (1.0f + s.jac[0]) + g[1] * s.jac[2];
            gy[k] = g[0] * s.jac[1] + g[1] * (1.0f + s.jac[3]);
        }
    }
}

}  // namespace lrp
