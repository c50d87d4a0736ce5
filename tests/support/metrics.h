// SPDX-License-Identifier: BSD-3-Clause
// Image measurements used by the structure tests: PSNR, periodicity, spectral orientation.
#pragma once

#include <cstddef>
#include <vector>

namespace lrp::test {

// 10 log10(peak^2 / MSE) between two images of `count` values.
double psnr_db(const float* a, const float* b, size_t count, double peak);

// Best PSNR of `render` (w x h) against `input` (w x h) over cyclic shifts of up to `search`
// pixels each way (the "best-matching position"). `best_dx/dy` receive the shift.
double best_psnr_db(const std::vector<float>& input, const std::vector<float>& render, int w, int h, int search,
                    int* best_dx = nullptr, int* best_dy = nullptr);

// Maximum of the normalised autocorrelation of a w x h image over lags of Euclidean length
// >= min_lag (and at most half the image in each axis), with the linear (zero-padded)
// estimator normalised by the overlap.
double max_autocorrelation(const std::vector<float>& image, int w, int h, double min_lag);

// Dominant orientation of a square PSD in FFT order, degrees in [0, 180): the principal axis of
// its second moments in frequency.
double psd_orientation_deg(const std::vector<double>& psd, int n);

}  // namespace lrp::test
