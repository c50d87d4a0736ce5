// SPDX-License-Identifier: BSD-3-Clause
#include "eval/prefilter.h"

#include <algorithm>
#include <cmath>

#include "eval/structure_table.h"
#include "eval/structure_value.h"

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

double structure_variance(const Model& model, const Structure& s, Footprint fp) {
    constexpr int kPoints = 1024;
    const double a1 = 0.75487766624669276, a2 = 0.56984029099805327;
    double sum = 0, sum2 = 0;
    for (int n = 0; n < kPoints; ++n) {
        const double u = 0.5 + a1 * n, v = 0.5 + a2 * n;
        const double x = (u - std::floor(u)) * model.input_width, y = (v - std::floor(v)) * model.input_height;
        const double value = structure_value(s, model.input_width, model.input_height, x, y, fp);
        sum += value, sum2 += value * value;
    }
    const double mean = sum / kPoints;
    return std::max(0.0, sum2 / kPoints - mean * mean);
}

double table_variance(const StructureTable& t) {
    double sum = 0, sum2 = 0;
    for (float v : t.values) sum += v, sum2 += double(v) * v;
    const double n = double(t.values.size());
    return std::max(0.0, sum2 / n - (sum / n) * (sum / n));
}

std::vector<float> entry_attenuation(const Model& model, const Channel& ch, Footprint fp) {
    std::vector<float> k(ch.frequency.size() / 2);
    for (size_t e = 0; e < k.size(); ++e) k[e] = footprint_attenuation(fp, ch.frequency[2 * e], ch.frequency[2 * e + 1]);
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

bool structure_negligible(const Structure& s, Footprint fp) {
    if (!fp.active()) return false;
    for (size_t t = 0; t < s.terms.size(); t += 4)
        if (s.terms[t + 2] != 0.0f && footprint_attenuation(fp, s.terms[t], s.terms[t + 1]) != 0.0f) return false;
    return true;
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
        // A block's cosines are fitted jointly and are far from orthogonal over it, so their
        // A^2 / 2 overstates the variance many times. n_R is periodic: measure its variance,
        // point-sampled and filtered, over one period instead (shifting moves it, keeping the
        // variance). Where the filter leaves none of its cosines, or the structure is left out
        // (M19), all of it is removed.
        const StructureTable* table = p.structure_table[c].get();
        double filtered = 0;
        if (p.structure_left_out[c])
            filtered = 0;
        else if (table && table->present())
            filtered = table_variance(*table);
        else if (!structure_negligible(s, fp))
            filtered = structure_variance(model, s, fp);
        var += std::max(0.0, unfiltered - filtered);
    }
    return var;
}

void attenuated_structure(const Structure& st, Footprint fp, Structure& f) {
    f.blocks_x = st.blocks_x, f.blocks_y = st.blocks_y;
    const size_t blocks = st.block_count(), in = size_t(st.cosines) * 4;
    // Each block's kept terms at the start of its slot of the original size...
    f.terms.assign(blocks * in, 0.0f);
    size_t longest = 0;
    for (size_t b = 0; b < blocks; ++b) {
        float* out = &f.terms[b * in];
        size_t n = 0;
        for (uint32_t j = 0; j < st.cosines; ++j) {
            const float* t = &st.terms[b * in + j * 4];
            const float h = footprint_attenuation(fp, t[0], t[1]);
            if (h == 0.0f) continue;
            out[4 * n] = t[0], out[4 * n + 1] = t[1], out[4 * n + 2] = t[2] * h, out[4 * n + 3] = t[3];
            ++n;
        }
        longest = std::max(longest, n);
    }
    // ... then the slots shrunk to the longest (moving forward never overwrites a source).
    f.cosines = uint32_t(std::max<size_t>(longest, 1));
    const size_t kept = size_t(f.cosines) * 4;
    if (kept < in)
        for (size_t b = 1; b < blocks; ++b) std::copy_n(&f.terms[b * in], kept, &f.terms[b * kept]);
    f.terms.resize(blocks * kept);
}

}  // namespace lrp
