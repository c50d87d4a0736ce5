// SPDX-License-Identifier: BSD-3-Clause
// Synthetic test textures with a known spectrum, and the ideal random-phase reference.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/image.h>
#include <lrp/model.h>

namespace lrp::test {

// Deterministic standard normal field (hash-based Box-Muller), size w*h.
std::vector<float> white_noise(int w, int h, uint32_t seed);

// A stationary Gaussian texture of side n whose PSD is `shape(fx, fy)` (cycles/px), scaled to
// standard deviation `sigma` around `mean`: white noise filtered in the Fourier domain.
Image filtered_noise(int n, uint32_t seed, double mean, double sigma, double (*shape)(double fx, double fy));

// Known spectra used by the tests.
double oriented_bandpass(double fx, double fy);  // Gaussian bumps at +-(0.08, 0.05)
double pink_isotropic(double fx, double fy);     // 1 / (f^2 + f0^2), f0 = 1/64

// Sum of three cosines of fixed frequencies and amplitudes, phases from `seed`.
Image cosine_sum(int n, uint32_t seed);

// A colour texture of a few dominant colours: band-pass noise thresholded at its quantiles into
// regions of 4 fixed colours, shaded by a low-frequency field (scene-linear RGB, n x n x 3).
Image palette_texture(int n, uint32_t seed);

// Asymptotic discrete spot noise of `input` (Galerne et al. 2011) on an n x n grid: the random-
// phase texture with the input's periodogram, the ideal that LRP noise approximates. n must be
// >= the input's sides.
Image spot_noise(const Image& input, int n, uint32_t seed);

// `image` analysed with the default options but structure r (a failed analysis fails the calling
// test and returns an empty model).
Model analysed(const Image& image, double r, bool histogram = true);

}  // namespace lrp::test
