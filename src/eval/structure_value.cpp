// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/structure_value.h"

#include <algorithm>
#include <cmath>

#include "src/core/hash.h"
#include "src/eval/grid.h"
#include "src/eval/turbulence.h"

namespace lrp {

namespace {

// floor(v + 1/2): ties up, the same in the mirrors (GLSL's round() leaves ties to the
// implementation, OSL's rounds them away from zero).
inline double round_half_up(double v) { return floor_exact(v + 0.5); }

}  // namespace

float structure_value(const Structure& st, uint32_t width, uint32_t height, double x, double y,
                      const StructureTable* table, float* gradient) {
    if (!st.present()) {
        if (gradient) gradient[0] = gradient[1] = 0.0f;
        return 0.0f;
    }
    // Eq. M11: the raster by Catmull-Rom interpolation (the filtered table, M19, the same way).
    return structure_table_value(structure_raster(st, width, height, table), x, y, gradient);
}

ShiftFrame shift_frame(const Model& m, Footprint fp) {
    double spacing = 1.0;
    for (const Channel& ch : m.channels)
        if (ch.structure.present())
            spacing = std::max({spacing, double(m.input_width) / ch.structure.samples_x,
                                double(m.input_height) / ch.structure.samples_y});
    return shift_frame(m.shift, m.input_width, m.input_height, spacing, fp);
}

namespace {

// v to the nearest multiple of 2^-8 texel (kShiftStep): every quantity a shift decision reads
// is one, so that each sum and product below is exact in float as in double while positions stay
// under 2^15 texels, and the mirrors pick the same cells and displacements as the reference.
constexpr double kShiftStep = 1.0 / 256.0;
inline double on_step(double v) { return std::round(v / kShiftStep) * kShiftStep; }

}  // namespace

ShiftFrame shift_frame(const ShiftGrid& g, uint32_t width, uint32_t height, double spacing, Footprint fp) {
    ShiftFrame f;
    f.width = width, f.height = height;
    if (!g.present()) return f;
    f.cell_x = std::max(kShiftStep, on_step(g.cell_x)), f.cell_y = std::max(kShiftStep, on_step(g.cell_y));
    f.origin_x = on_step(g.origin_x), f.origin_y = on_step(g.origin_y), f.shear = on_step(g.shear);
    // A row's random share of a cell: share_count steps of share_step (the quantum, or 2^-8
    // texel steps, at most 2^kStaggerBits of them).
    const double quantum = on_step(g.quantum);
    f.share_step =
        quantum > 0 ? quantum
                    : std::max(kShiftStep, std::ceil(f.cell_x / double(1U << kStaggerBits) / kShiftStep) * kShiftStep);
    f.share_count = uint32_t(std::clamp(std::floor(f.cell_x / f.share_step + 0.5), 1.0, double(1U << kStaggerBits)));
    f.fade_x = std::min(1.0f, std::max(g.fade_x, fp.x / float(f.cell_x)));
    f.fade_y = std::min(1.0f, std::max(g.fade_y, fp.y / float(f.cell_y)));
    f.inverse_fade_x = 1.0f / f.fade_x, f.inverse_fade_y = 1.0f / f.fade_y;
    f.correlation_x = g.correlation_x, f.correlation_y = g.correlation_y;
    // The reach of a cell: its side and half a fade band each way; beyond it, Catmull-Rom's 2
    // samples (of the coarsest raster) and the rounding to whole texels (half a texel). The
    // range is rounded inwards to steps.
    const double margin = 2.0 * spacing + 0.5;
    const double extent_x = (1.0 + double(g.fade_x)) * f.cell_x, extent_y = (1.0 + double(g.fade_y)) * f.cell_y;
    auto range = [&](double extent, double period, double& lo, double& span) {
        const double a = margin + 0.5 * extent, b = period - margin - 0.5 * extent;
        lo = std::ceil(a / kShiftStep) * kShiftStep;
        span = b >= a ? std::floor(b / kShiftStep) * kShiftStep - lo : -1.0;
        if (b >= a && span < 0) span = 0;
    };
    range(extent_x, f.width, f.lo_x, f.span_x);
    range(extent_y, f.height, f.lo_y, f.span_y);
    // A rank-1 lattice (stripes, rows) becomes rank 2 with a's perpendicular of its length: the
    // read centre then moves across the stripes by whole periods of a as well.
    f.rank = g.lattice_rank ? 2 : 0;
    for (int i = 0; i < 2; ++i) f.a[i] = on_step(g.lattice[i]), f.b[i] = on_step(g.lattice[2 + i]);
    if (g.lattice_rank == 1) f.b[0] = -f.a[1], f.b[1] = f.a[0];
    if (f.rank == 2) {
        const double det = f.a[0] * f.b[1] - f.a[1] * f.b[0];
        f.inverse[0] = f.b[1] / det, f.inverse[1] = -f.b[0] / det;
        f.inverse[2] = -f.a[1] / det, f.inverse[3] = f.a[0] / det;
    }
    return f;
}

double shift_row_offset(const ShiftFrame& f, uint32_t seed, int32_t row) {
    const uint32_t k = hash_u32(cell_key(seed, kStaggerStream, 0, row)) >> (32 - kStaggerBits);
    // shear row modulo the cell, exactly: the quotient's floor may be one off in float, the
    // remainder's fix-up puts it back.
    double sheared = f.shear * double(row);
    sheared -= f.cell_x * std::floor(sheared / f.cell_x);
    if (sheared < 0)
        sheared += f.cell_x;
    else if (sheared >= f.cell_x)
        sheared -= f.cell_x;
    const double share = f.share_step * double((k * f.share_count) >> kStaggerBits);
    return f.origin_x + sheared + share;
}

namespace {

// How far the read centre o lies outside [lo, lo + span] (0 inside; the whole period, where the
// span is negative, contains every o).
inline double outside(double o, double lo, double span) {
    return span < 0 ? 0.0 : std::max(0.0, lo - o) + std::max(0.0, o - (lo + span));
}

// A read centre from kReadCentreBits random bits: lo plus whole texels of the span (whole texels of the
// period where the span is negative), each product under 2^31.
inline double read_centre(uint32_t h, double lo, double span, double period) {
    const uint32_t k = h >> (32 - kReadCentreBits);
    return span >= 0 ? lo + double((uint32_t(span) * k) >> kReadCentreBits)
                     : double((uint32_t(period) * k) >> kReadCentreBits);
}

}  // namespace

void shift_displacement(const ShiftFrame& f, uint32_t seed, int32_t col, int32_t row, double stagger, double& dx,
                        double& dy) {
    const uint32_t h1 = hash_u32(cell_key(seed, kShiftStream, col, row)), h2 = hash_u32(h1);
    // The read centre: inside the example where it has room for a cell, else anywhere in the
    // period (every frequency of n_R then gets a uniform phase, as in the supplement's shift).
    const double ox = read_centre(h1, f.lo_x, f.span_x, f.width), oy = read_centre(h2, f.lo_y, f.span_y, f.height);
    const double cx = (double(col) + 0.5) * f.cell_x + stagger, cy = f.origin_y + (double(row) + 0.5) * f.cell_y;
    dx = ox - cx, dy = oy - cy;
    if (f.rank > 0) {
        // A whole number of lattice vectors (bricks meet bricks across the cells' borders): of
        // the nearest point (rounded, which float may round otherwise) and its 8 neighbours, the
        // one whose read centre is least outside the range, then nearest O (largest axis
        // distance), the first in this order on ties. Every compared value is exact.
        const double p = round_half_up(f.inverse[0] * dx + f.inverse[1] * dy);
        const double q = round_half_up(f.inverse[2] * dx + f.inverse[3] * dy);
        constexpr int kSteps[9][2] = {{0, 0}, {1, 0}, {-1, 0}, {0, 1}, {0, -1}, {1, 1}, {-1, -1}, {1, -1}, {-1, 1}};
        double best_out = 0, best_gap = 0, bx = 0, by = 0;
        for (int s = 0; s < 9; ++s) {
            const double i = p + kSteps[s][0], j = q + kSteps[s][1];
            const double tx = i * f.a[0] + j * f.b[0], ty = i * f.a[1] + j * f.b[1];
            const double out = outside(cx + tx, f.lo_x, f.span_x) + outside(cy + ty, f.lo_y, f.span_y);
            const double gap = std::max(std::fabs(tx - dx), std::fabs(ty - dy));
            if (s == 0 || out < best_out || (out == best_out && gap < best_gap))
                best_out = out, best_gap = gap, bx = tx, by = ty;
        }
        dx = bx, dy = by;
    }
    dx = round_half_up(dx), dy = round_half_up(dy);
}

ShiftCells shift_cells(const ShiftFrame& f, uint32_t seed, double x, double y, bool derivatives) {
    return shift_cells_with(f, x, y, derivatives, [&](int32_t row) { return shift_row_offset(f, seed, row); });
}

float shifted_structure_value(const Structure& st, const ShiftFrame& f, uint32_t seed, double x, double y,
                              const StructureTable* table, float* gradient) {
    if (gradient) gradient[0] = gradient[1] = 0.0f;
    if (!st.present()) return 0.0f;
    // Eq. M12: each cell of the staggered grid reads n_R displaced into the example;
    // neighbouring cells cross-fade with weights that keep the variance of copies correlated as
    // the grid measured (M12b). The fade is narrow (shift_window_pair): most points see one copy.
    const ShiftCells c = shift_cells(f, seed, x, y, gradient != nullptr);
    const uint32_t w = uint32_t(f.width), h = uint32_t(f.height);
    float sum = 0.0f;
    for (int b = 0; b < 2; ++b) {
        if (c.wy[b] == 0.0f) continue;  // a plateau, where the derivative is 0 too
        const int32_t row = neighbour(c.row, b);
        for (int a = 0; a < 2; ++a) {
            if (c.wx[b][a] == 0.0f) continue;
            double dx, dy;
            shift_displacement(f, seed, neighbour(c.col[b], a), row, c.stagger[b], dx, dy);
            float g[2];
            const float s = structure_value(st, w, h, x + dx, y + dy, table, gradient ? g : nullptr);
            const float weight = c.wx[b][a] * c.wy[b];
            sum += weight * s;
            if (gradient) {
                gradient[0] += c.dwx[b][a] * c.wy[b] * s + weight * g[0];
                gradient[1] += c.wx[b][a] * c.dwy[b] * s + weight * g[1];
            }
        }
    }
    return sum;
}

float structure_layer(const Model& model, const EvalParams& p, const Structure& st, const StructureTable* table,
                      double x, double y, float* gradient) {
    double tx, ty;
    float jacobian[4], g[2];
    turbulence_offset(model, p.seed, p.turbulence, x, y, tx, ty, gradient ? jacobian : nullptr);
    const float value =
        p.layer == Layer::Structure
            ? structure_value(st, model.input_width, model.input_height, x + tx, y + ty, table, gradient ? g : nullptr)
            : shifted_structure_value(st, shift_frame(model, p.footprint), p.seed, x + tx, y + ty, table,
                                      gradient ? g : nullptr);
    if (gradient) {
        // grad n_R(q(x)) = J_q^T (grad n_R)(q), q(x) = x + sigma n_T(x).
        gradient[0] = g[0] * (1.0f + jacobian[0]) + g[1] * jacobian[2];
        gradient[1] = g[0] * jacobian[1] + g[1] * (1.0f + jacobian[3]);
    }
    return value;
}

}  // namespace lrp
