// SPDX-License-Identifier: BSD-3-Clause
// The structure n_R of a coarse view, read from a table (eq. M19, docs/method.md): n_R is
// periodic, so its Gaussian-filtered version (eq. M17) over one period is a finite Fourier series,
// computed exactly by an FFT of the period and sampled on a grid fine against the footprint. A
// pixel then costs one interpolation per shifted copy, however many blocks its footprint covers.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/evaluate.h>

namespace lrp {

// Samples of the filtered n_R over one period (width x height texture units): value [t * nx + s]
// at (0.5 + s width / nx, 0.5 + t height / ny), texel centres of the example when nx = width.
struct StructureTable {
    uint32_t nx = 0, ny = 0;
    double width = 0, height = 0;
    std::vector<float> values;
    bool present() const { return !values.empty(); }
};

// The unfiltered n_R of `st` over one period (width x height texture units) on a grid of
// samples_x x samples_y points, (0.5 + i width / samples_x, 0.5 + j height / samples_y): the
// texel centres when the counts equal the size: each block's cosines under its squared window
// (eq. M11), separable per axis. The input of make_structure_tables().
std::vector<float> structure_period(const Structure& st, uint32_t width, uint32_t height, uint32_t samples_x,
                                    uint32_t samples_y);

// Samples per axis of the period for a table: the smallest 2-3-5-smooth count >= the size (so
// that the FFT runs at kissfft's fast radices whatever the example's size).
uint32_t period_samples(uint32_t size);

// Whether `fp` reads the structure from a table: its blocks are narrower than 8 footprints
// (below that, per-block attenuation neglects more of the window's spread, and a tile covers so
// many blocks that their per-block set-up dominates), and the table, 8 samples per footprint,
// stays within kMaxTableSide per axis. 1536: the footprint of a MIP level (eq. M20,
// sqrt(4^L - 1) level-0 pixels) is a little narrower than 2^L, so the 8 samples per footprint of a
// 512-texel example's level 2 need 1080 samples, just above a power of two (a table of 1536^2
// floats is 9 MB; a level falls back to the blocks above it).
constexpr uint32_t kMaxTableSide = 1536;
// And the period's samples within kMaxPeriodSamples (2048^2; examples larger than that use the
// blocks, which keeps opening a view within a second and 100 MB of scratch).
constexpr uint64_t kMaxPeriodSamples = uint64_t(2048) * 2048;
bool structure_table_wanted(const Structure& st, uint32_t width, uint32_t height, Footprint fp);

// One table per footprint (empty where not wanted), from one FFT of `period` (structure_period()
// with samples_x x samples_y points over width x height): each Fourier coefficient times the
// Gaussian response K(f) of eq. M17, then an inverse FFT onto the table's grid.
std::vector<StructureTable> make_structure_tables(const std::vector<float>& period, uint32_t samples_x,
                                                  uint32_t samples_y, uint32_t width, uint32_t height,
                                                  const std::vector<Footprint>& footprints,
                                                  const std::vector<bool>& wanted);

// The 4 samples of one axis of the table around coordinate `x` (texture units; wrapped to the
// period), their Catmull-Rom weights and, if asked, the weights' derivatives with respect to x
// (per texture unit; 0 otherwise).
struct TableTaps {
    uint32_t index[4];
    float weight[4];
    float slope[4];
};
TableTaps table_taps(double x, uint32_t samples, double period, bool slopes = false);

// sum_b wy[b] sum_a wx[a] value[row iy[b]][column ix[a]].
inline float table_sum(const StructureTable& t, const uint32_t* ix, const float* wx, const uint32_t* iy,
                       const float* wy) {
    float sum = 0.0f;
    for (int b = 0; b < 4; ++b) {
        const float* row = &t.values[size_t(iy[b]) * t.nx];
        float across = 0.0f;
        for (int a = 0; a < 4; ++a) across += wx[a] * row[ix[a]];
        sum += wy[b] * across;
    }
    return sum;
}

// The table at the taps, and its gradient with slopes.
inline float table_value(const StructureTable& t, const TableTaps& tx, const TableTaps& ty) {
    return table_sum(t, tx.index, tx.weight, ty.index, ty.weight);
}
inline void table_gradient(const StructureTable& t, const TableTaps& tx, const TableTaps& ty, float* gradient) {
    gradient[0] = table_sum(t, tx.index, tx.slope, ty.index, ty.weight);
    gradient[1] = table_sum(t, tx.index, tx.weight, ty.index, ty.slope);
}

// The table at (x, y), periodic, by separable Catmull-Rom interpolation of the 4 x 4 samples
// around it (eq. M19), and its gradient if `gradient` is not null. Exact at the samples; for the
// band the filter leaves (about 2 cycles per footprint, 4 samples per cycle at least) within
// 1e-3 of the Fourier series (tested). Catmull-Rom is C1, so the gradient is continuous.
float structure_table_value(const StructureTable& t, double x, double y, float* gradient = nullptr);

}  // namespace lrp
