// SPDX-License-Identifier: BSD-3-Clause
// Rasters of the structure n_R (eqs. M11, M19, docs/method.md): the model's raster of the
// structure image, and, for a view with a footprint, the same filtered: n_R is periodic, so its
// Gaussian-filtered version (eq. M17) over one period is a finite Fourier series, computed
// exactly by an FFT of the raster and sampled on a grid fine against the footprint. Both are read
// the same way, by Catmull-Rom interpolation of the 4 x 4 samples around a point: a pixel costs
// 16 multiply-adds per shifted copy, however much of the example its footprint covers.
#pragma once

#include <cstdint>
#include <vector>

#include <lrp/evaluate.h>

namespace lrp {

// Samples of n_R over one period (width x height texture units): value [t * nx + s] at
// (0.5 + s width / nx, 0.5 + t height / ny), the example's texel centres when nx = width.
struct StructureTable {
    uint32_t nx = 0, ny = 0;
    double width = 0, height = 0;
    std::vector<float> values;
    bool present() const { return !values.empty(); }
};

// A raster to read, without owning it: a view's table or the model's raster.
struct RasterRef {
    uint32_t nx = 0, ny = 0;
    double width = 0, height = 0;
    const float* values = nullptr;
};
inline RasterRef raster_of(const StructureTable& t) { return {t.nx, t.ny, t.width, t.height, t.values.data()}; }
inline RasterRef raster_of(const Structure& st, uint32_t width, uint32_t height) {
    return {st.samples_x, st.samples_y, double(width), double(height), st.samples.data()};
}
// What a view reads for a channel: its filtered table where it has one (a footprint), else the
// model's raster.
inline RasterRef structure_raster(const Structure& st, uint32_t width, uint32_t height, const StructureTable* table) {
    return table && table->present() ? raster_of(*table) : raster_of(st, width, height);
}

// Whether `fp` reads the structure from a filtered table: every footprint does (the raster is the
// point-sampled structure).
bool structure_table_wanted(const Structure& st, Footprint fp);

// One table per footprint (empty where not wanted), from one FFT of the raster of `st` over
// width x height: each Fourier coefficient times the Gaussian response K(f) of eq. M17, then an
// inverse FFT onto the table's grid of 8 samples per footprint width (at least 8, at most the
// raster's own count rounded up to a 2-3-5-smooth size: the raster holds no finer detail).
std::vector<StructureTable> make_structure_tables(const Structure& st, uint32_t width, uint32_t height,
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
inline float table_sum(const RasterRef& t, const uint32_t* ix, const float* wx, const uint32_t* iy, const float* wy) {
    float sum = 0.0f;
    for (int b = 0; b < 4; ++b) {
        const float* row = &t.values[size_t(iy[b]) * t.nx];
        float across = 0.0f;
        for (int a = 0; a < 4; ++a) across += wx[a] * row[ix[a]];
        sum += wy[b] * across;
    }
    return sum;
}

// The raster at the taps, and its gradient with slopes.
inline float table_value(const RasterRef& t, const TableTaps& tx, const TableTaps& ty) {
    return table_sum(t, tx.index, tx.weight, ty.index, ty.weight);
}
inline void table_gradient(const RasterRef& t, const TableTaps& tx, const TableTaps& ty, float* gradient) {
    gradient[0] = table_sum(t, tx.index, tx.slope, ty.index, ty.weight);
    gradient[1] = table_sum(t, tx.index, tx.weight, ty.index, ty.slope);
}

// The raster at (x, y), periodic, by separable Catmull-Rom interpolation of the 4 x 4 samples
// around it (eqs. M11, M19), and its gradient if `gradient` is not null. Exact at the samples;
// Catmull-Rom is C1, so the gradient is continuous.
float structure_table_value(const RasterRef& t, double x, double y, float* gradient = nullptr);

}  // namespace lrp
