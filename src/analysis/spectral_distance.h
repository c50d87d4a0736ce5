// SPDX-License-Identifier: BSD-3-Clause
// The fidelity metric of the project: energy-weighted RMS log-spectral distance between an
// input's PSD and a synthesis's PSD (docs/method.md, "Measuring fidelity").
#pragma once

#include <cstddef>
#include <vector>

#include "src/analysis/welch.h"

namespace lrp {

// Welch settings of the metric: Hann window, 50% overlap, blocks of 64 (32 for inputs whose
// shorter side is under 256 px), block mean removed.
WelchOptions metric_welch_options(int input_width, int input_height);

// LSD = sqrt(sum_f P_in d^2 / sum_f P_in), d = 10 log10((P_out + e) / (P_in + e)),
// e = 1e-3 mean(P_in), over all bins but DC. Both PSDs square, same size, FFT order. Decibels.
double log_spectral_distance_db(const std::vector<double>& p_in, const std::vector<double>& p_out);

// Population variance of a scalar image.
double image_variance(const float* values, size_t count);

}  // namespace lrp
