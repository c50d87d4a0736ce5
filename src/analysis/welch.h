// SPDX-License-Identifier: BSD-3-Clause
// Welch's power spectral density estimate of a 2D scalar image: the mean periodogram of
// Hann-windowed square blocks.
#pragma once

#include <vector>

namespace lrp {

struct WelchOptions {
    int block = 64;            // N, side of the square blocks (any size >= 4)
    int stride = 32;           // step between block origins
    bool block_mean = true;    // subtract each block's mean (scipy's detrend="constant"); false
                               // subtracts the image mean, so the DC bin keeps the energy of
                               // scales larger than a block
    bool cover_edges = false;  // add blocks flush with the right and bottom edges
};

// Square PSD of side N in FFT order (index ky * N + kx; bin (0, 0) is DC, bin k is frequency
// k / N cycles per pixel, wrapped). Normalised so that the sum over all bins is the mean windowed
// power of the blocks, i.e. an estimate of the variance (Parseval). Needs width, height >= N.
std::vector<double> welch_psd(const float* image, int width, int height, const WelchOptions& options);

}  // namespace lrp
