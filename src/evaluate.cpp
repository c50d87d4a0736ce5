// SPDX-License-Identifier: BSD-3-Clause
#include "evaluate.h"

#include <cmath>

#include "hash.h"
#include "window.h"

namespace lrp {

namespace {

// cos(2 pi a) with the argument reduced in cycles first, as the mirrors do: the value depends on
// the fractional part only, so float precision does not decay with |a|.
inline float cos_cycles(float a) { return std::cos(kTwoPi * (a - std::floor(a))); }

}  // namespace

float evaluate_channel(const Model& model, uint32_t channel, uint32_t seed, double x, double y) {
    const NoiseChannel& ch = model.channels[channel];
    const uint32_t shift = 32U - model.table_bits();
    const float bw = model.bin_width();
    float sum = 0.0f;
    for (uint32_t s = 0; s < ch.strata.size(); ++s) {
        const Stratum& st = ch.strata[s];
        // Cells of side Delta, centres at (k + 1/2) Delta. The point lies between the centres of
        // cells kx and kx + 1 (per axis), at fraction t of the way (docs/method.md, eq. M1).
        const double ux = x / st.delta - 0.5, uy = y / st.delta - 0.5;
        const double fx0 = std::floor(ux), fy0 = std::floor(uy);
        const int32_t kx = int32_t(int64_t(fx0)), ky = int32_t(int64_t(fy0));
        const float tx = float(ux - fx0), ty = float(uy - fy0);
        float wx[2], wy[2];
        window_pair(tx, wx[0], wx[1]);
        window_pair(ty, wy[0], wy[1]);
        for (int b = 0; b < 2; ++b)
            for (int a = 0; a < 2; ++a) {
                const uint32_t key =
                    cell_key(seed, stratum_stream(channel, s), int32_t(uint32_t(kx) + uint32_t(a)),
                             int32_t(uint32_t(ky) + uint32_t(b)));
                // Offset from the cell centre, texture units: phases are relative to the centre,
                // so precision is the same at x = 1e6 as at x = 0.
                const float dx = (tx - float(a)) * st.delta, dy = (ty - float(b)) * st.delta;
                float local = 0.0f;
                for (uint32_t j = 0; j < st.count; ++j) {
                    const uint32_t k = st.first + j;
                    const CosineDraw d = cosine_draw(key, j);
                    const float* f = &ch.frequency[(size_t(k) * model.table_size +
                                                    (shift < 32U ? d.table >> shift : 0U)) * 2];
                    const float fx = f[0] + (d.jitter_x - 0.5f) * bw;
                    const float fy = f[1] + (d.jitter_y - 0.5f) * bw;
                    local += ch.amplitude[k] * cos_cycles(fx * dx + fy * dy + d.phase);
                }
                sum += wx[a] * wy[b] * local;
            }
    }
    return ch.mean + sum;
}

void evaluate(const Model& model, uint32_t seed, double x, double y, float* out) {
    for (uint32_t c = 0; c < model.channels.size(); ++c)
        out[c] = evaluate_channel(model, c, seed, x, y);
}

}  // namespace lrp
