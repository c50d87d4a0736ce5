// SPDX-License-Identifier: BSD-3-Clause
#include "src/analysis/spectral_distance.h"

#include <algorithm>
#include <cmath>

namespace lrp {

WelchOptions metric_welch_options(int input_width, int input_height) {
    WelchOptions o;
    o.block = std::min(input_width, input_height) < 256 ? 32 : 64;
    o.stride = o.block / 2;
    o.block_mean = true;
    o.cover_edges = false;
    return o;
}

double log_spectral_distance_db(const std::vector<double>& p_in, const std::vector<double>& p_out) {
    if (p_in.size() != p_out.size() || p_in.size() < 2) return INFINITY;
    double mean_in = 0;
    for (size_t i = 1; i < p_in.size(); ++i) mean_in += p_in[i];
    mean_in /= double(p_in.size() - 1);
    const double e = 1e-3 * mean_in;
    double num = 0, den = 0;
    for (size_t i = 1; i < p_in.size(); ++i) {
        double d = 10.0 * std::log10((p_out[i] + e) / (p_in[i] + e));
        num += p_in[i] * d * d;
        den += p_in[i];
    }
    return den > 0 ? std::sqrt(num / den) : INFINITY;
}

double image_variance(const float* v, size_t n) {
    double mean = 0, var = 0;
    for (size_t i = 0; i < n; ++i) mean += v[i];
    mean /= double(n);
    for (size_t i = 0; i < n; ++i) var += (v[i] - mean) * (v[i] - mean);
    return var / double(n);
}

}  // namespace lrp
