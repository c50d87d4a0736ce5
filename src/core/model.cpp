// SPDX-License-Identifier: BSD-3-Clause
#include <lrp/model.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace lrp {

namespace {

bool is_pow2(uint32_t v) { return v && !(v & (v - 1)); }

bool fail(std::string& error, std::string msg) {
    error = std::move(msg);
    return false;
}

bool validate_random_phase(const Channel& ch, uint32_t table_size, const std::string& where, std::string& error) {
    if (ch.strata.size() > kMaxChannelStrata)
        return fail(error, where + "stratum count " + std::to_string(ch.strata.size()) + " is above " +
                               std::to_string(kMaxChannelStrata));
    uint32_t next = 0;
    for (size_t s = 0; s < ch.strata.size(); ++s) {
        const Stratum& st = ch.strata[s];
        const std::string ws = where + "stratum " + std::to_string(s) + ": ";
        if (!std::isfinite(st.delta) || st.delta < 0.5f || st.delta > 1.0e6f)
            return fail(error, ws + "delta is outside 0.5..1e6");
        if (st.count < 1 || st.count > kMaxModelCosines)
            return fail(error, ws + "cosine count " + std::to_string(st.count) + " is outside 1.." +
                                   std::to_string(kMaxModelCosines));
        if (st.first != next)
            return fail(error, ws + "cosines are not contiguous (first " + std::to_string(st.first) + ", expected " +
                                   std::to_string(next) + ")");
        if (!std::isfinite(st.effective_bins) || st.effective_bins < 0 ||
            st.effective_bins > float(st.bins) * 1.001f + 1.0f)
            return fail(error, ws + "effective_bins is outside 0..bins");
        if (!std::isfinite(st.energy) || st.energy < 0 || st.energy > kMaxValue * kMaxValue)
            return fail(error, ws + "energy is not a number in 0..1e18");
        next += st.count;
    }
    if (ch.amplitude.size() != next)
        return fail(error, where + "amplitude table has " + std::to_string(ch.amplitude.size()) +
                               " entries, strata need " + std::to_string(next));
    if (ch.frequency.size() != size_t(next) * table_size * 2)
        return fail(error, where + "frequency table has " + std::to_string(ch.frequency.size()) +
                               " entries, expected " + std::to_string(size_t(next) * table_size * 2));
    for (float a : ch.amplitude)
        if (!std::isfinite(a) || a < 0 || a > kMaxValue) return fail(error, where + "an amplitude is outside 0..1e9");
    for (float f : ch.frequency)
        if (!std::isfinite(f) || std::fabs(f) > 0.5f)
            return fail(error, where + "a frequency is outside [-0.5, 0.5] cycles/unit");
    return true;
}

// A value table (eq. M22), when present: 2..kMaxValueTableKnots finite knots over an increasing
// finite domain, non-decreasing (the map keeps the order of the values), at most 1e9.
bool validate_value_table(const ValueTable& t, const std::string& where, std::string& error) {
    if (!t.present()) return true;
    if (t.y.size() < 2 || t.y.size() > kMaxValueTableKnots)
        return fail(error, where + "value table has " + std::to_string(t.y.size()) + " knots, not 2.." +
                               std::to_string(kMaxValueTableKnots));
    if (!std::isfinite(t.z_lo) || !std::isfinite(t.z_hi) || !(t.z_lo < t.z_hi) || t.z_lo < -kMaxValueTableZ ||
        t.z_hi > kMaxValueTableZ)
        return fail(error, where + "value table's domain is not an interval inside [-40, 40]");
    for (size_t i = 0; i < t.y.size(); ++i) {
        if (!std::isfinite(t.y[i]) || std::fabs(t.y[i]) > kMaxValue)
            return fail(error, where + "value table holds a value that is not finite or beyond 1e9");
        if (i > 0 && t.y[i] < t.y[i - 1]) return fail(error, where + "value table is not non-decreasing");
    }
    return true;
}

bool validate_palette(const Palette& p, size_t channels, std::string& error) {
    if (!p.present()) {
        if (!p.colour.empty() || !p.variation.empty() || !p.v_max.empty() || !p.coordinate.empty() ||
            !p.index_value.empty() || !p.threshold.empty() || !p.share.empty())
            return fail(error, "palette: has tables but no colours");
        return true;
    }
    const size_t k = p.size();
    if (k > kMaxPaletteColours)
        return fail(error, "palette: " + std::to_string(k) + " colours, at most " + std::to_string(kMaxPaletteColours));
    if (channels != 2) return fail(error, "palette: a colour model needs exactly 2 channels (I, v)");
    if (p.colour.size() != 3 * k || p.variation.size() != 3 * k || p.v_max.size() != k || p.index_value.size() != k ||
        p.share.size() != k || p.threshold.size() != k - 1)
        return fail(error, "palette: table sizes do not match its " + std::to_string(k) + " colours");
    auto finite = [](const std::vector<float>& v) {
        for (float x : v)
            if (!std::isfinite(x) || std::fabs(x) > kMaxValue) return false;
        return true;
    };
    if (!finite(p.colour) || !finite(p.variation) || !finite(p.v_min) || !finite(p.v_max) || !finite(p.index_value) ||
        !finite(p.threshold) || !finite(p.share))
        return fail(error, "palette: a value is not finite or beyond 1e9 in magnitude");
    for (size_t i = 0; i < k; ++i) {
        if (p.v_min[i] > p.v_max[i]) return fail(error, "palette: v_min > v_max");
        if (p.share[i] < 0 || p.share[i] > 1) return fail(error, "palette: a share is outside [0, 1]");
        if (i > 0 && !(p.index_value[i] > p.index_value[i - 1]))
            return fail(error, "palette: index values are not increasing");
        if (i > 0 && !(p.threshold[i - 1] > p.index_value[i - 1] && p.threshold[i - 1] < p.index_value[i]))
            return fail(error, "palette: threshold " + std::to_string(i - 1) + " is not between its index values");
    }
    if (!p.coordinate.empty()) {
        if (p.coordinate.size() != k)
            return fail(error, "palette: " + std::to_string(p.coordinate.size()) + " coordinate tables for " +
                                   std::to_string(k) + " colours");
        for (size_t i = 0; i < k; ++i) {
            if (!p.coordinate[i].present())
                return fail(error, "palette: coordinate table " + std::to_string(i) + " is empty");
            if (!validate_value_table(p.coordinate[i], "palette: colour " + std::to_string(i) + ": ", error))
                return false;
        }
    }
    return true;
}

bool validate_structure(const Structure& st, const std::string& where, std::string& error) {
    const std::string w = where + "structure: ";
    // The scalar fields are checked whether or not the channel has a structure: a file's header
    // must say what docs/model-format.md allows, not what the evaluator happens to ignore.
    if (!(st.proportion >= 0 && st.proportion <= 1)) return fail(error, w + "proportion r is outside [0, 1]");
    if (!(st.region_fraction >= 0 && st.region_fraction <= 1))
        return fail(error, w + "region fraction is outside [0, 1]");
    if (!std::isfinite(st.energy) || st.energy < 0 || st.energy > kMaxValue * kMaxValue)
        return fail(error, w + "energy is not a number in 0..1e18");
    if (!std::isfinite(st.relative_error) || st.relative_error < 0)
        return fail(error, w + "relative error is not a non-negative finite number");
    if (!st.present()) {
        if (st.samples_x || st.samples_y || !st.levels.empty())
            return fail(error, w + "has a raster size or levels but no samples");
        return true;
    }
    if (st.samples_x < kMinStructureSide || st.samples_y < kMinStructureSide || st.samples_x > kMaxStructureSide ||
        st.samples_y > kMaxStructureSide || uint64_t(st.samples_x) * st.samples_y > kMaxStructureSamples)
        return fail(error, w + "raster of " + std::to_string(st.samples_x) + "x" + std::to_string(st.samples_y) +
                               " samples is outside " + std::to_string(kMinStructureSide) + ".." +
                               std::to_string(kMaxStructureSide) + " per side or above " +
                               std::to_string(kMaxStructureSamples) + " samples");
    if (st.samples.size() != size_t(st.samples_x) * st.samples_y)
        return fail(error, w + "has " + std::to_string(st.samples.size()) + " samples, its raster " +
                               std::to_string(size_t(st.samples_x) * st.samples_y));
    // The coding: every sample one of at most 256 levels, so the file holds them exactly.
    if (st.levels.empty() || st.levels.size() > 256)
        return fail(error, w + "has " + std::to_string(st.levels.size()) + " levels, not 1..256");
    for (size_t i = 0; i < st.levels.size(); ++i)
        if (!std::isfinite(st.levels[i]) || std::fabs(st.levels[i]) > kMaxValue ||
            (i > 0 && !(st.levels[i] > st.levels[i - 1])))
            return fail(error, w + "levels are not increasing finite values within 1e9");
    for (float v : st.samples)
        if (!std::binary_search(st.levels.begin(), st.levels.end(), v))
            return fail(error, w + "a sample is not one of its levels");
    return true;
}

bool validate_shift(const Model& m, std::string& error) {
    const ShiftGrid& g = m.shift;
    bool any = false;
    for (const Channel& ch : m.channels) any = any || ch.structure.present();
    if (!any) {
        if (g.present() || g.cell_y != 0 || g.lattice_rank)
            return fail(error, "shift: a model without structure has no shift grid");
        return true;
    }
    const float side = float(std::max(m.input_width, m.input_height));
    auto within = [](float v, float lo, float hi) { return std::isfinite(v) && v >= lo && v <= hi; };
    if (!within(g.cell_x, 1.0f, side) || !within(g.cell_y, 1.0f, side))
        return fail(error, "shift: cell side is outside 1..the example's larger side");
    if (!within(g.origin_x, 0.0f, g.cell_x) || !within(g.origin_y, 0.0f, g.cell_y) ||
        !within(g.shear, 0.0f, g.cell_x) || !within(g.quantum, 0.0f, g.cell_x))
        return fail(error, "shift: origin, shear or quantum is outside 0..the cell");
    if (!(g.fade_x > 0.0f && g.fade_x <= 1.0f) || !(g.fade_y > 0.0f && g.fade_y <= 1.0f))
        return fail(error, "shift: a fade is outside (0, 1]");
    if (!within(g.correlation_x, 0.0f, 1.0f) || !within(g.correlation_y, 0.0f, 1.0f))
        return fail(error, "shift: a correlation of neighbouring copies is outside [0, 1]");
    if (g.lattice_rank > 2) return fail(error, "shift: lattice rank is above 2");
    for (uint32_t v = 0; v < 2; ++v) {
        const double x = g.lattice[2 * v], y = g.lattice[2 * v + 1];
        if (!std::isfinite(x) || !std::isfinite(y)) return fail(error, "shift: a lattice vector is not finite");
        const double len = std::hypot(x, y);
        if (v < g.lattice_rank && !(len >= 1.0 && len <= side))
            return fail(error, "shift: a lattice vector is not 1..the example's larger side long");
        if (v >= g.lattice_rank && len != 0) return fail(error, "shift: a lattice vector beyond its rank is not 0");
    }
    if (g.lattice_rank == 2) {
        const double det = double(g.lattice[0]) * g.lattice[3] - double(g.lattice[1]) * g.lattice[2];
        if (!(std::fabs(det) >= 0.1 * std::hypot(g.lattice[0], g.lattice[1]) * std::hypot(g.lattice[2], g.lattice[3])))
            return fail(error, "shift: the lattice vectors are (nearly) parallel");
    }
    return true;
}

// An EXR channel name that every host accepts and every message can show on one line.
bool valid_channel_name(const std::string& name) {
    if (name.empty() || name.size() > kMaxChannelName) return false;
    for (char c : name)
        if (c < 0x21 || c > 0x7e) return false;  // printable ASCII, no space
    return true;
}

}  // namespace

std::vector<std::string> Model::output_names() const {
    if (palette.present()) return {"R", "G", "B"};
    std::vector<std::string> names;
    for (const Channel& ch : channels) names.push_back(ch.name);
    return names;
}

uint32_t Model::table_bits() const {
    uint32_t b = 0;
    while ((1U << b) < table_size) ++b;
    return b;
}

bool validate_model(const Model& m, std::string& error) {
    // Ranges are what the evaluator and the file format can serve, not what the analysis makes.
    if (m.input_width < 16 || m.input_height < 16 || m.input_width > (1U << 20) || m.input_height > (1U << 20))
        return fail(error, "input size " + std::to_string(m.input_width) + "x" + std::to_string(m.input_height) +
                               " is outside 16..1048576");
    if (!is_pow2(m.welch_block) || m.welch_block < 8 || m.welch_block > 4096)
        return fail(error, "welch_block " + std::to_string(m.welch_block) + " is not a power of two in 8..4096");
    if (!is_pow2(m.table_size) || m.table_size > kMaxTableSize)
        return fail(error, "table_size " + std::to_string(m.table_size) + " is not a power of two in 1.." +
                               std::to_string(kMaxTableSize));
    if (m.cosines < 1 || m.cosines > kMaxModelCosines)
        return fail(error,
                    "cosines " + std::to_string(m.cosines) + " is outside 1.." + std::to_string(kMaxModelCosines));
    if (m.strata_asked < 1 || m.strata_asked > 64)
        return fail(error, "strata " + std::to_string(m.strata_asked) + " is outside 1..64");
    if (!std::isfinite(m.delta_scale) || m.delta_scale < 0.01f || m.delta_scale > 100.0f)
        return fail(error, "delta_scale is outside 0.01..100");
    if (m.channels.empty() || m.channels.size() > kMaxChannels)
        return fail(error, "channel count " + std::to_string(m.channels.size()) + " is outside 1..4");
    for (size_t c = 0; c < m.channels.size(); ++c) {
        const Channel& ch = m.channels[c];
        const std::string where = "channel " + std::to_string(c) + ": ";
        if (!valid_channel_name(ch.name))
            return fail(error, where + "name is not 1.." + std::to_string(kMaxChannelName) +
                                   " printable ASCII characters without spaces");
        for (size_t d = 0; d < c; ++d)
            if (m.channels[d].name == ch.name)
                return fail(error, where + "name \"" + ch.name + "\" is also channel " + std::to_string(d) + "'s");
        if (!std::isfinite(ch.mean) || std::fabs(ch.mean) > kMaxValue)
            return fail(error, where + "mean is not a number in -1e9..1e9");
        // A palette's index or coordinate may be constant (one colour, flat colours): it then
        // has variance 0 and neither strata nor structure. Any other channel varies.
        const bool constant = m.palette.present() && ch.variance == 0;
        if (!std::isfinite(ch.variance) || ch.variance < 0 || ch.variance > kMaxValue * kMaxValue ||
            (ch.variance == 0 && !constant))
            return fail(error, where + "variance is not a positive finite number");
        if (!validate_structure(ch.structure, where, error)) return false;
        if (constant && (!ch.strata.empty() || ch.structure.present()))
            return fail(error, where + "is constant but has strata or structure");
        // Strata may be empty only when the structure holds the whole energy (r = 1).
        if (!constant && ch.strata.empty() && !ch.structure.present())
            return fail(error, where + "has neither strata nor structure");
        if (!validate_random_phase(ch, m.table_size, where, error)) return false;
        if (!validate_value_table(ch.histogram, where, error)) return false;
        if (m.palette.present() && ch.histogram.present())
            return fail(error, where + "a colour model's channels have no value table (its palette has them)");
        // The cost bound of docs/model-format.md: a channel's random-phase cosines are at most
        // the model's J.
        if (ch.amplitude.size() > m.cosines)
            return fail(error, where + std::to_string(ch.amplitude.size()) +
                                   " random-phase cosines are more than the model's J = " + std::to_string(m.cosines));
    }
    if (!validate_palette(m.palette, m.channels.size(), error)) return false;
    if (!validate_shift(m, error)) return false;
    if (!m.turbulence.strata.empty()) {
        if (m.turbulence.structure.present() || m.turbulence.histogram.present())
            return fail(error, "turbulence: must not have a structure or a value table");
        if (!validate_random_phase(m.turbulence, m.table_size, "turbulence: ", error)) return false;
        if (m.turbulence.amplitude.size() > kMaxTurbulenceCosines)
            return fail(error, "turbulence: " + std::to_string(m.turbulence.amplitude.size()) + " cosines, at most " +
                                   std::to_string(kMaxTurbulenceCosines));
    }
    return true;
}

}  // namespace lrp
