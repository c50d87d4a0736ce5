// SPDX-License-Identifier: BSD-3-Clause
#include "model.h"

#include <cmath>
#include <string>

namespace lrp {

namespace {

bool is_pow2(uint32_t v) { return v && !(v & (v - 1)); }

bool fail(std::string& error, std::string msg) {
    error = std::move(msg);
    return false;
}

}  // namespace

uint32_t Model::table_bits() const {
    uint32_t b = 0;
    while ((1U << b) < table_size) ++b;
    return b;
}

bool validate_model(const Model& m, std::string& error) {
    // Ranges are what the evaluator and the file format can serve, not what the analysis makes.
    if (m.input_width < 16 || m.input_height < 16 || m.input_width > (1U << 20) ||
        m.input_height > (1U << 20))
        return fail(error, "input size " + std::to_string(m.input_width) + "x" +
                               std::to_string(m.input_height) + " is outside 16..1048576");
    if (!is_pow2(m.welch_block) || m.welch_block < 8 || m.welch_block > 4096)
        return fail(error, "welch_block " + std::to_string(m.welch_block) +
                               " is not a power of two in 8..4096");
    if (!is_pow2(m.table_size) || m.table_size > 1024)
        return fail(error, "table_size " + std::to_string(m.table_size) +
                               " is not a power of two in 1..1024");
    if (m.cosines < 1 || m.cosines > 4096)
        return fail(error, "cosines " + std::to_string(m.cosines) + " is outside 1..4096");
    if (m.strata_asked < 1 || m.strata_asked > 64)
        return fail(error, "strata " + std::to_string(m.strata_asked) + " is outside 1..64");
    if (!std::isfinite(m.delta_scale) || m.delta_scale < 0.01f || m.delta_scale > 100.0f)
        return fail(error, "delta_scale is outside 0.01..100");
    if (m.channels.empty() || m.channels.size() > 4)
        return fail(error, "channel count " + std::to_string(m.channels.size()) +
                               " is outside 1..4");
    const float fmax = 0.5f;
    for (size_t c = 0; c < m.channels.size(); ++c) {
        const NoiseChannel& ch = m.channels[c];
        const std::string where = "channel " + std::to_string(c) + ": ";
        if (ch.name.empty() || ch.name.size() > 32)
            return fail(error, where + "name is empty or longer than 32 bytes");
        if (!std::isfinite(ch.mean)) return fail(error, where + "mean is not finite");
        if (!std::isfinite(ch.variance) || ch.variance <= 0)
            return fail(error, where + "variance is not a positive finite number");
        if (ch.strata.empty() || ch.strata.size() > 64)
            return fail(error, where + "stratum count " + std::to_string(ch.strata.size()) +
                                   " is outside 1..64");
        uint32_t next = 0;
        for (size_t s = 0; s < ch.strata.size(); ++s) {
            const Stratum& st = ch.strata[s];
            const std::string ws = where + "stratum " + std::to_string(s) + ": ";
            if (!std::isfinite(st.delta) || st.delta < 0.5f || st.delta > 1.0e6f)
                return fail(error, ws + "delta is outside 0.5..1e6");
            if (st.count < 1 || st.count > 4096)
                return fail(error, ws + "cosine count " + std::to_string(st.count) +
                                       " is outside 1..4096");
            if (st.first != next)
                return fail(error, ws + "cosines are not contiguous (first " +
                                       std::to_string(st.first) + ", expected " +
                                       std::to_string(next) + ")");
            if (!std::isfinite(st.effective_bins) || st.effective_bins < 0 ||
                st.effective_bins > float(st.bins) * 1.001f + 1.0f)
                return fail(error, ws + "effective_bins is outside 0..bins");
            if (!std::isfinite(st.energy) || st.energy < 0)
                return fail(error, ws + "energy is not a non-negative finite number");
            next += st.count;
        }
        if (ch.amplitude.size() != next)
            return fail(error, where + "amplitude table has " +
                                   std::to_string(ch.amplitude.size()) + " entries, strata need " +
                                   std::to_string(next));
        if (ch.frequency.size() != size_t(next) * m.table_size * 2)
            return fail(error, where + "frequency table has " +
                                   std::to_string(ch.frequency.size()) + " entries, expected " +
                                   std::to_string(size_t(next) * m.table_size * 2));
        for (float a : ch.amplitude)
            if (!std::isfinite(a) || a < 0)
                return fail(error, where + "an amplitude is negative or not finite");
        for (float f : ch.frequency)
            if (!std::isfinite(f) || std::fabs(f) > fmax)
                return fail(error, where + "a frequency is outside [-0.5, 0.5] cycles/unit");
    }
    return true;
}

}  // namespace lrp
