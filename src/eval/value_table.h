// SPDX-License-Identifier: BSD-3-Clause
// The value tables of eq. M22 (docs/method.md, section 18): the map from the Gaussian space a
// channel is synthesised in back to the example's values, read by both engines through
// table_value(), and its expectation under a footprint's residual variance (eq. M23), built once
// per view by smoothed_value_table().
#pragma once

#include <cstdint>

#include <lrp/evaluate.h>
#include <lrp/model.h>

namespace lrp {

// A table as the evaluators read it: knots y[0 .. n-1] at z_lo + i / inv_step.
struct ValueLookup {
    const float* y = nullptr;
    int32_t last = 0;  // n - 1
    float z_lo = 0, inv_step = 0;
};
inline ValueLookup value_lookup(const ValueTable& t) {
    ValueLookup l;
    l.y = t.y.data();
    l.last = int32_t(t.y.size()) - 1;
    l.z_lo = t.z_lo;
    l.inv_step = float(double(l.last) / (double(t.z_hi) - double(t.z_lo)));
    return l;
}

// The slope at a knot between secants dl and dr (per knot step) of a monotone table: their
// harmonic mean where both rise, 0 at a flat or an extremum (Fritsch and Butland), which keeps
// the interpolant monotone.
__attribute__((always_inline)) inline float knot_slope(float dl, float dr) {
    const float p = dl * dr, s = dl + dr;
    const float h = 2.0f * p / (s > 0.0f ? s : 1.0f);
    return p > 0.0f ? h : 0.0f;
}

// The table's value at z and, if `slope` is not null, its derivative there (eq. M22): monotone
// cubic Hermite interpolation of the knots, C1 (a bump map's gradient has no seams at the
// knots), flat at the ends and the end values beyond. Plain operations and selects, so that a
// loop over pixels vectorises (gathers) and every ISA gives the same bits.
__attribute__((always_inline)) inline float table_value(const ValueLookup& t, float z, float* slope = nullptr) {
    float u = (z - t.z_lo) * t.inv_step;
    const float top = float(t.last);
    const bool inside = u > 0.0f && u < top;
    u = u > 0.0f ? u : 0.0f;
    u = u < top ? u : top;
    int32_t i = int32_t(u);
    i = i < t.last - 1 ? i : t.last - 1;
    const int32_t below = i > 0 ? i - 1 : 0, above = i + 2 < t.last ? i + 2 : t.last;
    const float f = u - float(i), y0 = t.y[i], y1 = t.y[i + 1];
    const float d = y1 - y0, dl = y0 - t.y[below], dr = t.y[above] - y1;
    const float m0 = i > 0 ? knot_slope(dl, d) : 0.0f, m1 = i + 1 < t.last ? knot_slope(d, dr) : 0.0f;
    const float f2 = f * f, f3 = f2 * f;
    if (slope) {
        const float du = d * (6.0f * f - 6.0f * f2) + m0 * (3.0f * f2 - 4.0f * f + 1.0f) + m1 * (3.0f * f2 - 2.0f * f);
        *slope = inside ? du * t.inv_step : 0.0f;
    }
    return y0 + d * (3.0f * f2 - 2.0f * f3) + m0 * (f3 - 2.0f * f2 + f) + m1 * (f3 - f2);
}

// E[table(Z)] for Z ~ N(z, variance) as a table of z (eq. M23): the linear interpolant of the
// knots convolved with the Gaussian, exactly (within the knot spacing of the cubic one), over the
// table's domain widened by 6 standard deviations, at knots no farther apart than the table's (at
// most kMaxValueTableKnots), or at `knots` knots when it is not 0 (the OSL exporter's coarser
// levels, where the expectation is smooth). variance <= 0 returns the table itself.
ValueTable smoothed_value_table(const ValueTable& table, double variance, uint32_t knots = 0);

// The table channel `channel`'s value goes through in a view: the plan's smoothed one under a
// footprint, else the model's; null for the identity.
const ValueTable* output_table(const Model& model, const EvalPlan& plan, uint32_t channel);

}  // namespace lrp
