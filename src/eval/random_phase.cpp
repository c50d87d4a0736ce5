// SPDX-License-Identifier: BSD-3-Clause
#include "src/eval/random_phase.h"

#include "src/core/hash.h"
#include "src/eval/grid.h"
#include "src/eval/prefilter.h"
#include "src/core/trig.h"

namespace lrp {

float stratum_value(const Model& model, const Channel& ch, uint32_t channel, uint32_t s, uint32_t seed, double x,
                    double y, Footprint fp, float* gradient) {
    const uint32_t shift = 32U - model.table_bits();
    const float bw = model.bin_width();
    const Stratum& st = ch.strata[s];
    const Neighbourhood nb = neighbourhood(x, y, st.delta, st.delta, gradient != nullptr);
    const GridPoint &gx = nb.gx, &gy = nb.gy;
    float sum = 0.0f, sum_x = 0.0f, sum_y = 0.0f;
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            const uint32_t key = cell_key(seed, stratum_stream(channel, s), neighbour(gx.k, a), neighbour(gy.k, b));
            // Offset from the cell centre, texture units: phases are relative to the centre,
            // so precision is the same at x = 1e6 as at x = 0.
            const float dx = (gx.t - float(a)) * st.delta, dy = (gy.t - float(b)) * st.delta;
            float local = 0.0f, local_x = 0.0f, local_y = 0.0f;
            for (uint32_t j = 0; j < st.count; ++j) {
                const uint32_t k = st.first + j;
                const CosineDraw d = cosine_draw(key, j);
                const float* f =
                    &ch.frequency[(size_t(k) * model.table_size + (shift < 32U ? d.table >> shift : 0U)) * 2];
                // Attenuated by the response at the table entry (M17); negligible ones skipped.
                const float h = footprint_attenuation(fp, f[0], f[1]);
                if (h == 0.0f) continue;
                const float fx = f[0] + (d.jitter_x - 0.5f) * bw;
                const float fy = f[1] + (d.jitter_y - 0.5f) * bw;
                const float arg = fx * dx + fy * dy + d.phase;
                const float amp = ch.amplitude[k] * h;
                local += amp * cos_cycles(arg);
                if (gradient) {
                    // d/dx A cos(2 pi (f . (x - c) + phi)) = -2 pi f_x A sin(...).
                    const float slope = kTwoPi * amp * sin_cycles(arg);
                    local_x -= fx * slope, local_y -= fy * slope;
                }
            }
            sum += nb.wx[a] * nb.wy[b] * local;
            if (gradient) {
                sum_x += nb.dwx[a] * nb.wy[b] * local + nb.wx[a] * nb.wy[b] * local_x;
                sum_y += nb.wx[a] * nb.dwy[b] * local + nb.wx[a] * nb.wy[b] * local_y;
            }
        }
    if (gradient) gradient[0] = sum_x, gradient[1] = sum_y;
    return sum;
}

float random_phase_value(const Model& model, const Channel& ch, uint32_t channel, uint32_t seed, double x, double y,
                         Footprint fp, uint64_t skipped, float* gradient) {
    float sum = 0.0f, g[2] = {0.0f, 0.0f};
    for (uint32_t s = 0; s < ch.strata.size(); ++s) {
        if ((skipped >> s) & 1U) continue;  // negligible (M17) or unresolved (M19)
        float gs[2];
        sum += stratum_value(model, ch, channel, s, seed, x, y, fp, gradient ? gs : nullptr);
        if (gradient) g[0] += gs[0], g[1] += gs[1];
    }
    if (gradient) gradient[0] = g[0], gradient[1] = g[1];
    return sum;
}

}  // namespace lrp
