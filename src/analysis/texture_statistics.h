// SPDX-License-Identifier: BSD-3-Clause
// Texture statistics beyond the spectrum (docs/method.md, section 20; after Portilla and
// Simoncelli 2000): random-phase noise keeps an example's power spectrum by construction, so a
// structured example (bricks, tiles, veins) and its random-phase noise have the same
// autocorrelation and look nothing alike. What tells them apart is of higher order: where the
// edges of each scale and orientation sit relative to each other. On a log-Gabor bank of 4 scales
// and 4 orientations this measures, per band, the autocorrelation of its magnitude (where edges
// recur), the correlations of neighbouring bands' magnitudes (edges that line up across scales
// and orientations) and the skewness and kurtosis of its response (sharp lines against soft
// blobs). `analyze --structure auto` compares renders of candidate models with their example by
// it.
#pragma once

#include <vector>

namespace lrp {

struct TextureStatistics {
    std::vector<double> envelope, coupling, marginal;
};

// The wavelengths (texels) of the bank that an image of w x h can measure: 4, 8, 16 and 32, up to
// a quarter of the shorter side.
std::vector<double> statistics_scales(int w, int h);

// The statistics of a w x h grey image (row-major; normalised to mean 0 and unit variance
// first, so only the texture's form counts) at the wavelengths `scales`.
TextureStatistics texture_statistics(const std::vector<float>& grey, int w, int h, const std::vector<double>& scales);

// An example larger than this on a side is measured by windows (texture_statistics_windowed).
constexpr int kStatisticsWindow = 1024;

// texture_statistics() of an image of any size, in bounded memory: at most kStatisticsWindow on a
// side, the image itself (the same numbers); larger, the mean of the statistics of the windows of
// a grid that tiles it (as equal as the sides divide, each at most kStatisticsWindow square),
// measured one after the other. Every statistic is a mean over its window, so the grid's mean
// estimates the whole image's, and the memory is one window's (about 350 bytes a pixel of it)
// whatever the image's size. A window whose statistics are not finite (flat: a band with no
// response) is left out of the mean. `scales` as for the whole image.
TextureStatistics texture_statistics_windowed(const std::vector<float>& grey, int w, int h,
                                              const std::vector<double>& scales);

// The mean over the three groups of the RMS difference of their statistics: 0 for the same
// statistics, larger for textures less alike. Both must have been measured at the same scales.
double statistics_distance(const TextureStatistics& a, const TextureStatistics& b);

}  // namespace lrp
