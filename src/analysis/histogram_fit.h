// SPDX-License-Identifier: BSD-3-Clause
// The example's value distribution (docs/method.md, section 18, eq. M22; Heitz and Neyret,
// HPG 2018): the values are Gaussianised before the spectral analysis, and the model keeps the
// monotone table that takes the Gaussian values back.
#pragma once

#include <vector>

#include <lrp/model.h>

namespace lrp {

// Phi^-1(p), to double precision for p in (0, 1) (Acklam's rational approximation refined by
// one Halley step on erfc); -inf at p <= 0, +inf at p >= 1.
double normal_quantile(double p);

// The Gaussianised values and the table of the inverse map.
struct Gaussianised {
    std::vector<float> values;  // g_i = Phi^-1((rank_i + 1/2) / n), equal values at their mean rank,
                                // scaled to unit variance inside their run's quantiles
    ValueTable table;           // table(g) = the example's quantile at Phi(g) (eq. M22)
    bool few_levels = false;    // fewer than kDenseLevels (32) distinct values: a CDF of steps
};

// Gaussianises `values` (at least 2). The table has `knots` knots evenly spaced on
// [-z_n, z_n], z_n = Phi^-1(1 - 1 / (2 n)) the Gaussian value of the extreme ranks, its ends the
// smallest and the largest value: table(g_i) = values_i up to the interpolation between knots,
// and no output leaves the example's range.
Gaussianised gaussianise(const std::vector<float>& values, uint32_t knots = kValueTableKnots);

// The spectrum correction of the Gaussian field (eq. M24, docs/method.md, section 18): for a
// stationary Gaussian field G of unit variance and correlation rho, table(G) has the
// autocovariance h(rho) = sum_k b_k rho^k, b_k = (E[table(Z) He_k(Z)])^2 / k! (the Hermite
// expansion of the table). Given the example's PSD `target` and the Gaussianised example's PSD
// `gaussian` (n x n Welch grids, DC excluded, each summing to its signal's variance), returns per
// bin the factor by which the Gaussian field's PSD is multiplied so that table(G) has the
// example's autocovariance: the PSD of h^-1(example's autocorrelation) over the Gaussianised
// example's. Factors are clamped to [1/16, 16]; 1 where either PSD is 0.
std::vector<double> spectrum_correction(const ValueTable& table, const std::vector<double>& target,
                                        const std::vector<double>& gaussian, int n);

// What table(G) costs of the example's spectrum where G's PSD is corrected as above: the
// log-spectral distance (dB, docs/method.md M8) between the Welch PSD that table(G) has in
// expectation (the forward map h of G's correlation) and `target` (the example's, n x n, DC
// excluded). h^-1 reaches every autocovariance only where the result is one: a bimodal table
// (mortar against brick) leaves part of a peaked spectrum out of reach, and this says how much
// (against a linear table's, which shows what the lag-wise clamps alone cost).
double table_spectrum_cost(const ValueTable& table, const std::vector<double>& target, int n);

// `t` blended towards the Gaussian of its own mean and variance, (1 - strength) of the way
// (quantile by quantile), scaled back to its variance (beyond the example's range where the
// Gaussian part reaches out, as Gaussian values do); t itself at strength 1.
ValueTable weakened_table(const ValueTable& t, double strength);

}  // namespace lrp
