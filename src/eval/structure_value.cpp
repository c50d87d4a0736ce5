// SPDX-License-Identifier: BSD-3-Clause
#include "eval/structure_value.h"

#include "core/hash.h"
#include "eval/grid.h"
#include "eval/prefilter.h"
#include "eval/structure_table.h"
#include "eval/trig.h"
#include "eval/turbulence.h"

namespace lrp {

float structure_value(const Structure& st, uint32_t width, uint32_t height, double x, double y, Footprint fp,
                      const StructureTable* table, float* gradient) {
    if (!st.present()) {
        if (gradient) gradient[0] = gradient[1] = 0.0f;
        return 0.0f;
    }
    if (table && table->present()) return structure_table_value(*table, x, y, gradient);
    // Blocks tile one period; a point blends the 2 x 2 nearest block centres with the squared
    // window, a partition of unity (eq. M11). Offsets are taken from each block's centre, so
    // wrapping around the period needs no special case.
    const double sx = double(width) / st.blocks_x, sy = double(height) / st.blocks_y;
    const Neighbourhood nb =
        neighbourhood(wrap_period(x, width), wrap_period(y, height), sx, sy, gradient != nullptr);
    const GridPoint &gx = nb.gx, &gy = nb.gy;
    float sum = 0.0f, sum_x = 0.0f, sum_y = 0.0f;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            const int64_t bx = (int64_t(gx.k) + a + st.blocks_x) % st.blocks_x;
            const int64_t by = (int64_t(gy.k) + b + st.blocks_y) % st.blocks_y;
            const float* t = &st.terms[(size_t(by) * st.blocks_x + size_t(bx)) * st.cosines * 4];
            const float dx = (gx.t - float(a)) * float(sx), dy = (gy.t - float(b)) * float(sy);
            float local = 0.0f, local_x = 0.0f, local_y = 0.0f;
            for (uint32_t j = 0; j < st.cosines; ++j, t += 4) {
                const float h = footprint_attenuation(fp, t[0], t[1]);
                if (h == 0.0f) continue;
                const float arg = t[0] * dx + t[1] * dy + t[3];
                local += t[2] * h * cos_cycles(arg);
                if (gradient) {
                    const float slope = kTwoPi * (t[2] * h) * sin_cycles(arg);
                    local_x -= t[0] * slope, local_y -= t[1] * slope;
                }
            }
            const float weight = nb.wx[a] * nb.wy[b];
            sum += weight * weight * local;
            if (gradient) {
                // d(W^2)/dx = 2 W dW/dx.
                const float wdx = nb.dwx[a] * nb.wy[b], wdy = nb.wx[a] * nb.dwy[b];
                sum_x += 2.0f * weight * wdx * local + weight * weight * local_x;
                sum_y += 2.0f * weight * wdy * local + weight * weight * local_y;
            }
        }
    if (gradient) gradient[0] = sum_x, gradient[1] = sum_y;
    return sum;
}

Neighbourhood shift_neighbourhood(double x, double y, uint32_t width, uint32_t height, bool derivatives) {
    return neighbourhood_with(x, y, 0.5 * width, 0.5 * height, derivatives, shift_window_pair,
                              shift_window_pair_derivative);
}

void shift_offset(uint32_t seed, int32_t cx, int32_t cy, uint32_t width, uint32_t height, double& ox, double& oy) {
    const uint32_t h1 = hash_u32(cell_key(seed, kShiftStream, cx, cy)), h2 = hash_u32(h1);
    ox = 0.5 * (2.0 * hash_unit(h1)) * width;
    oy = 0.5 * (2.0 * hash_unit(h2)) * height;
}

float shifted_structure_value(const Structure& st, uint32_t width, uint32_t height, uint32_t seed, double x,
                              double y, Footprint fp, const StructureTable* table, float* gradient) {
    if (gradient) gradient[0] = gradient[1] = 0.0f;
    if (!st.present()) return 0.0f;
    // Eq. M12: x <- x + 1/2 t(floor(2 x)) in units of the period, on the grid of half-periods,
    // with t uniform in [0, 2)^2: the offset is uniform over the whole period, so every
    // frequency of n_R gets a uniform phase and copies decorrelate. Neighbouring half-cells
    // cross-fade with weights whose squares sum to 1, which keeps the variance of the copies.
    // The fade is narrow (shift_window_pair): most points see one copy.
    const Neighbourhood nb = shift_neighbourhood(x, y, width, height, gradient != nullptr);
    const float *wx = nb.wx, *wy = nb.wy, *dwx = nb.dwx, *dwy = nb.dwy;
    float sum = 0.0f;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            // A zero weight lies on a plateau, where its derivative is 0 too.
            if (wx[a] == 0.0f || wy[b] == 0.0f) continue;
            double ox, oy;
            shift_offset(seed, neighbour(nb.gx.k, a), neighbour(nb.gy.k, b), width, height, ox, oy);
            float g[2];
            const float s = structure_value(st, width, height, x + ox, y + oy, fp, table, gradient ? g : nullptr);
            sum += wx[a] * wy[b] * s;
            if (gradient) {
                gradient[0] += dwx[a] * wy[b] * s + wx[a] * wy[b] * g[0];
                gradient[1] += wx[a] * dwy[b] * s + wx[a] * wy[b] * g[1];
            }
        }
    return sum;
}

float structure_layer(const Model& model, const EvalParams& p, const Structure& st, Footprint fp,
                      const StructureTable* table, double x, double y, float* gradient) {
    double tx, ty;
    float jacobian[4], g[2];
    turbulence_offset(model, p.seed, p.turbulence, x, y, tx, ty, gradient ? jacobian : nullptr);
    const uint32_t w = model.input_width, h = model.input_height;
    const float value = p.layer == Layer::Structure
                            ? structure_value(st, w, h, x + tx, y + ty, fp, table, gradient ? g : nullptr)
                            : shifted_structure_value(st, w, h, p.seed, x + tx, y + ty, fp, table, gradient ? g : nullptr);
    if (gradient) {
        // grad n_R(q(x)) = J_q^T (grad n_R)(q), q(x) = x + sigma n_T(x).
        gradient[0] = g[0] * (1.0f + jacobian[0]) + g[1] * jacobian[2];
        gradient[1] = g[0] * jacobian[1] + g[1] * (1.0f + jacobian[3]);
    }
    return value;
}

}  // namespace lrp
