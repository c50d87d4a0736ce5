// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/value_table.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace lrp {

const ValueTable* output_table(const Model& model, const EvalPlan& plan, uint32_t channel) {
    if (plan.value_table[channel]) return plan.value_table[channel].get();
    const ValueTable& t = model.channels[channel].histogram;
    return t.present() ? &t : nullptr;
}

ValueTable smoothed_value_table(const ValueTable& t, double variance, uint32_t knots) {
    if (!t.present() || !(variance > 0.0)) return t;
    // Eq. M23. The table is f(x) = y_0 + sum_k c_k (x - z_k)_+, c_k the change of slope at knot
    // k (the slope is 0 below the first knot and above the last), and for X ~ N(z, s^2)
    //   E[(X - a)_+] = (z - a) Phi((z - a) / s) + s phi((z - a) / s).
    const double s = std::sqrt(variance);
    const size_t n = t.y.size();
    const double step = (double(t.z_hi) - double(t.z_lo)) / double(n - 1);
    std::vector<double> knot(n), change(n, 0.0);
    double before = 0.0;
    for (size_t k = 0; k < n; ++k) {
        knot[k] = double(t.z_lo) + step * double(k);
        const double after = k + 1 < n ? (double(t.y[k + 1]) - double(t.y[k])) / step : 0.0;
        change[k] = after - before;
        before = after;
    }
    // Widened domain: beyond 6 s of the ends the expectation is the end value to 1e-9.
    const double lo = double(t.z_lo) - 6.0 * s, hi = double(t.z_hi) + 6.0 * s;
    const size_t m = knots >= 2 ? std::min<size_t>(knots, kMaxValueTableKnots)
                                : size_t(std::min<double>(kMaxValueTableKnots, std::ceil((hi - lo) / step) + 1.0));
    ValueTable out;
    out.z_lo = float(lo), out.z_hi = float(hi);
    out.y.resize(m);
    const double out_step = (double(out.z_hi) - double(out.z_lo)) / double(m - 1);
    const double inv_sqrt2 = 0.70710678118654752, inv_sqrt_2pi = 0.39894228040143268;
    // Knots more than 9 s below z add their linear part (Phi = 1, phi = 0 in double), those more
    // than 9 s above add nothing: one pass over the knots as z grows.
    size_t below = 0, until = 0;
    double c_sum = 0.0, cz_sum = 0.0;
    for (size_t i = 0; i < m; ++i) {
        const double z = double(out.z_lo) + out_step * double(i);
        while (below < n && knot[below] < z - 9.0 * s)
            c_sum += change[below], cz_sum += change[below] * knot[below], ++below;
        until = std::max(until, below);
        while (until < n && knot[until] <= z + 9.0 * s) ++until;
        double e = double(t.y[0]) + c_sum * z - cz_sum;
        for (size_t k = below; k < until; ++k) {
            const double d = (z - knot[k]) / s;
            e += change[k] *
                 ((z - knot[k]) * 0.5 * std::erfc(-d * inv_sqrt2) + s * inv_sqrt_2pi * std::exp(-0.5 * d * d));
        }
        out.y[i] = float(std::clamp(e, double(t.y.front()), double(t.y.back())));
    }
    // Rounding may not break the order the evaluators rely on.
    for (size_t i = 1; i < m; ++i) out.y[i] = std::max(out.y[i], out.y[i - 1]);
    return out;
}

}  // namespace lrp
