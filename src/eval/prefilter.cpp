// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/prefilter.h"

#include <algorithm>
#include <cmath>

#include "src/eval/grid.h"
#include "src/eval/structure_table.h"
#include "src/eval/structure_value.h"

namespace lrp {

namespace {

// E[K^2] over the table entries of cosine k, from its channel's entry attenuation.
double mean_k2(const Model& model, const std::vector<float>& kt, uint32_t k) {
    double k2 = 0;
    for (uint32_t e = 0; e < model.table_size; ++e) {
        const double h = kt[size_t(k) * model.table_size + e];
        k2 += h * h;
    }
    return k2 / model.table_size;
}

}  // namespace

double structure_variance(const Structure& s) {
    StructureTable t;
    t.values = s.samples;
    return table_variance(t);
}

void structure_samples(const Model& model, const Structure& st, Layer layer, uint32_t seed, const StructureTable* table,
                       Footprint fp, std::vector<float>& point, std::vector<float>& filtered, uint32_t points) {
    point.clear(), filtered.clear();
    const ShiftFrame f = shift_frame(model), ff = shift_frame(model, fp);
    if (!st.present()) return;
    const bool shifted = layer != Layer::Structure && f.present();
    const double w = shifted ? 8.0 * f.cell_x : model.input_width, h = shifted ? 8.0 * f.cell_y : model.input_height;
    const double step = std::max(1.0, std::floor(std::sqrt(w * h / points)));
    for (double y = 0.5; y < h; y += step)
        for (double x = 0.5; x < w; x += step) {
            if (shifted) {
                point.push_back(shifted_structure_value(st, f, seed, x, y));
                if (table) filtered.push_back(shifted_structure_value(st, ff, seed, x, y, table));
            } else {
                point.push_back(structure_value(st, model.input_width, model.input_height, x, y));
                if (table) filtered.push_back(structure_value(st, model.input_width, model.input_height, x, y, table));
            }
        }
}

double shifted_variance(const Structure& st, const ShiftFrame& f, uint32_t seed, const StructureTable* table,
                        uint32_t seeds, uint32_t points) {
    if (!st.present() || !f.present()) return 0.0;
    const double w = 8.0 * f.cell_x, h = 8.0 * f.cell_y;
    const double step = std::max(1.0, std::floor(std::sqrt(w * h / points)));
    double sum = 0, sum2 = 0, n = 0;
    for (uint32_t s = 0; s < seeds; ++s)
        for (double y = 0.5; y < h; y += step)
            for (double x = 0.5; x < w; x += step) {
                const double v = shifted_structure_value(st, f, seed + s, x, y, table);
                sum += v, sum2 += v * v, n += 1;
            }
    return n > 0 ? std::max(0.0, sum2 / n - (sum / n) * (sum / n)) : 0.0;
}

void fade_correlation(const Structure& st, const ShiftFrame& f, uint32_t seed, uint32_t seeds, double& rho_x,
                      double& rho_y, uint32_t points) {
    rho_x = rho_y = 0.0;
    if (!st.present() || !f.present()) return;
    const uint32_t w = uint32_t(f.width), h = uint32_t(f.height);
    const double side_x = 8.0 * f.cell_x, side_y = 8.0 * f.cell_y;
    const double step = std::max(1.0, std::floor(std::sqrt(side_x * side_y / points)));
    // Sums of v0 v1, v0^2, v1^2 per direction.
    double sx[3] = {}, sy[3] = {};
    auto copy = [&](uint32_t s, int32_t col, int32_t row, double stagger, double x, double y) {
        double dx, dy;
        shift_displacement(f, s, col, row, stagger, dx, dy);
        return double(structure_value(st, w, h, x + dx, y + dy));
    };
    auto add = [](double* sum, double a, double b) { sum[0] += a * b, sum[1] += a * a, sum[2] += b * b; };
    for (uint32_t s = seed; s < seed + seeds; ++s)
        for (double y = 0.5; y < side_y; y += step)
            for (double x = 0.5; x < side_x; x += step) {
                const ShiftCells c = shift_cells(f, s, x, y, false);
                double row_copy[2] = {};
                for (int b = 0; b < 2; ++b) {
                    if (c.wy[b] == 0.0f) continue;
                    const int32_t row = neighbour(c.row, b);
                    const bool both = c.wx[b][0] > 0.0f && c.wx[b][1] > 0.0f;
                    const int a_main = c.wx[b][0] >= c.wx[b][1] ? 0 : 1;
                    row_copy[b] = copy(s, neighbour(c.col[b], a_main), row, c.stagger[b], x, y);
                    if (both) {
                        const double other = copy(s, neighbour(c.col[b], 1 - a_main), row, c.stagger[b], x, y);
                        add(sx, row_copy[b], other);
                    }
                }
                if (c.wy[0] > 0.0f && c.wy[1] > 0.0f) add(sy, row_copy[0], row_copy[1]);
            }
    auto rho = [](const double* sum) {
        const double d = std::sqrt(sum[1] * sum[2]);
        return d > 0.0 ? std::clamp(sum[0] / d, 0.0, 1.0) : 0.0;
    };
    rho_x = rho(sx), rho_y = rho(sy);
}

double table_variance(const StructureTable& t) {
    double sum = 0, sum2 = 0;
    for (float v : t.values) sum += v, sum2 += double(v) * v;
    const double n = double(t.values.size());
    return std::max(0.0, sum2 / n - (sum / n) * (sum / n));
}

std::vector<float> entry_attenuation(const Model& model, const Channel& ch, Footprint fp) {
    std::vector<float> k(ch.frequency.size() / 2);
    for (size_t e = 0; e < k.size(); ++e)
        k[e] = footprint_attenuation(fp, ch.frequency[2 * e], ch.frequency[2 * e + 1]);
    return k;
}

bool stratum_skipped(const Model& model, const Channel& ch, const Stratum& st, Footprint fp,
                     const std::vector<float>& kt) {
    if (!fp.active()) return false;
    // The variance the footprint leaves the stratum, sum of A^2 / 2 E[K^2] (as in M18).
    double kept = 0;
    bool any = false;
    for (uint32_t k = st.first; k < st.first + st.count; ++k) {
        for (uint32_t e = 0; e < model.table_size; ++e) any = any || kt[size_t(k) * model.table_size + e] != 0.0f;
        kept += 0.5 * double(ch.amplitude[k]) * ch.amplitude[k] * mean_k2(model, kt, k);
    }
    if (!any) return true;  // every entry negligible (M17)
    // Cells smaller than the footprint, and what is left of the stratum below kUnresolvedShare of
    // the channel's variance (M19).
    return double(st.delta) < double(std::max(fp.x, fp.y)) && kept < kUnresolvedShare * double(ch.variance);
}

double residual_variance(const Model& model, uint32_t c, const EvalPlan& p, double unfiltered) {
    const Channel& ch = model.channels[c];
    const Footprint fp = p.params.footprint;
    const Layer layer = p.params.layer;
    double var = 0;
    if (layer == Layer::Noise || layer == Layer::All) {
        // A random-phase cosine draws its frequency from its sub-stratum's table (the jitter is
        // a fraction of a bin and is left out); with power-complementary windows its variance
        // is A^2 / 2 wherever it is evaluated.
        for (uint32_t si = 0; si < ch.strata.size(); ++si) {
            const Stratum& st = ch.strata[si];
            // A skipped stratum (M19) leaves all of its variance to the residual.
            const bool skipped = (p.skipped_strata[c] >> si) & 1U;
            for (uint32_t k = st.first; k < st.first + st.count; ++k) {
                const double a = ch.amplitude[k];
                var += 0.5 * a * a * (1.0 - (skipped ? 0.0 : mean_k2(model, *p.entry_attenuation[c], k)));
            }
        }
    }
    const Structure& s = ch.structure;
    if (layer != Layer::Noise && s.present()) {
        // Its variance, point-sampled and filtered: unshifted, n_R is periodic, and the raster's
        // and the table's samples cover a period evenly; shifted, as its copies show it (they
        // read a part of the example), on the same sample points. Where the structure is left
        // out (M19), all of it is removed.
        const StructureTable* table = p.structure_table[c].get();
        double filtered = 0;
        if (p.structure_left_out[c])
            filtered = 0;
        else if (!table || !table->present())
            filtered = unfiltered;
        else if (layer == Layer::Structure)
            filtered = table_variance(*table);
        else
            filtered = shifted_variance(s, shift_frame(model, fp), kStatisticsSeed, table);
        var += std::max(0.0, unfiltered - filtered);
    }
    return var;
}

}  // namespace lrp
