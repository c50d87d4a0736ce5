// SPDX-License-Identifier: BSD-3-Clause
// render_fast(): tiles in parallel; fast_block(): one tile, channel by channel, then the palette.
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>

#include <lrp/engine.h>

#include "src/core/assert.h"
#include "src/engine/palette_kernels.h"
#include "src/core/window.h"
#include "src/engine/tile.h"
#include "src/engine/value_kernels.h"
#include "src/eval/palette_eval.h"
#include "src/eval/value_table.h"

namespace lrp {

namespace {

// The tile's channels into `out` (row stride out_stride floats): the model's output channels
// (the palette colour of a colour model, a row at a time), then the AOVs.
void write_tile(const Model& model, const View& view, TileScratch& s, int tw, int th, int stride, float* out,
                size_t out_stride) {
    const uint32_t nc = view_channels(model, view), colours = model.output_channels();
    const EvalPlan& plan = view.plan;
    const CoordinateLookups coordinate =
        model.palette.present() ? coordinate_lookups(model, plan) : CoordinateLookups{};
    // Eq. M22 (M23 under a footprint): each grey channel through its value table, if any.
    ValueLookup table[kMaxChannels];
    bool mapped[kMaxChannels] = {};
    for (uint32_t c = 0; !model.palette.present() && c < colours; ++c)
        if (const ValueTable* t = output_table(model, plan, c)) table[c] = value_lookup(*t), mapped[c] = true;
    for (int r = 0; r < th; ++r) {
        const size_t row = size_t(r) * stride;
        float* o = out + size_t(r) * out_stride;
        if (model.palette.present()) {
            // The channels' values, then the expected colour of the row at once (M18).
            s.index.resize(size_t(tw)), s.coord.resize(size_t(tw));
            s.red.resize(size_t(tw)), s.green.resize(size_t(tw)), s.blue.resize(size_t(tw));
            for (int k = 0; k < tw; ++k)
                s.index[k] = model.channels[0].mean + s.plane[0][row + k],
                s.coord[k] = model.channels[1].mean + s.plane[1][row + k];
            expected_palette_colours(model.palette, coordinate, tw, s.index.data(), s.coord.data(),
                                     plan.residual_variance[0], plan.residual_variance[1], s.red.data(), s.green.data(),
                                     s.blue.data());
            for (int k = 0; k < tw; ++k)
                o[size_t(k) * nc] = s.red[k], o[size_t(k) * nc + 1] = s.green[k], o[size_t(k) * nc + 2] = s.blue[k];
        } else {
            // Channel 0 last, with its slope where the height's gradient needs it (s.coord), so
            // that its row stays in s.index and s.red for the AOVs.
            const bool slope0 = mapped[0] && view.aovs.gradient;
            for (uint32_t c = colours; c-- > 0;) {
                const float mean = model.channels[c].mean, *plane = &s.plane[c][row];
                s.index.resize(size_t(tw)), s.red.resize(size_t(tw));
                for (int k = 0; k < tw; ++k) s.index[k] = mean + plane[k];
                if (c == 0 && slope0) s.coord.resize(size_t(tw));
                if (mapped[c])
                    table_values(table[c], tw, s.index.data(), s.red.data(),
                                 c == 0 && slope0 ? s.coord.data() : nullptr);
                const float* v = mapped[c] ? s.red.data() : s.index.data();
                for (int k = 0; k < tw; ++k) o[size_t(k) * nc + c] = v[k];
            }
        }
        if (!view.aovs.height && !view.aovs.gradient) continue;
        // The height is channel 0 (grey: the value; colour: the index I), the gradient its
        // analytic one, through the value table's slope where there is one (chain rule). A grey
        // model's channel 0 went through its table above; a colour model's index has none.
        const bool grey_table = !model.palette.present() && mapped[0];
        if (model.palette.present())
            for (int k = 0; k < tw; ++k) s.index[k] = model.channels[0].mean + s.plane[0][row + k];
        const float* height = grey_table ? s.red.data() : s.index.data();
        for (int k = 0; k < tw; ++k) {
            float* a = o + size_t(k) * nc + colours;
            const float slope = grey_table ? s.coord[k] : 1.0f;
            if (view.aovs.height) *a++ = height[k];
            if (view.aovs.gradient) a[0] = slope * s.plane_x[row + k], a[1] = slope * s.plane_y[row + k];
        }
    }
}

// One block in the calling thread: the work of a tile of render_fast.
void fast_block(const Model& model, const View& view, int64_t px0, int64_t py0, int tw, int th, float* out,
                size_t out_stride, TileScratch& s) {
    const EvalPlan& plan = view.plan;
    const Layer layer = plan.params.layer;
    s.xs.resize(size_t(tw)), s.ys.resize(size_t(th));
    for (int c = 0; c < tw; ++c) s.xs[c] = pixel_to_texture(view.origin_x, view.scale_x, px0 + c);
    for (int r = 0; r < th; ++r) s.ys[r] = pixel_to_texture(view.origin_y, view.scale_y, py0 + r);
    s.rows = TileRows{py0, view.origin_y, view.scale_y};
    const double pixel = std::max(view.scale_x, view.scale_y);
    // Accumulator rows with slack for the kernels' padded columns.
    const int stride = tw + kAccumulateLanes;
    const size_t size = size_t(stride) * th + kAccumulateLanes;
    const bool gradient = view.aovs.gradient;
    if (gradient) s.plane_x.assign(size, 0.0f), s.plane_y.assign(size, 0.0f);
    for (uint32_t c = 0; c < model.channels.size(); ++c) {
        s.plane[c].assign(size, 0.0f);
        // The gradient of the height, channel 0, only.
        const Planes p{s.plane[c].data(), gradient && c == 0 ? s.plane_x.data() : nullptr,
                       gradient && c == 0 ? s.plane_y.data() : nullptr, stride};
        if (layer == Layer::Noise || layer == Layer::All) random_phase_tile(model, c, plan, pixel, s, p);
        if (layer != Layer::Noise) structure_tile(model, c, plan, pixel, s, p);
    }
    write_tile(model, view, s, tw, th, stride, out, out_stride);
}

}  // namespace

void render_fast(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out, int tile,
                 const std::atomic<bool>* cancel) {
    LRP_ASSERT(plan_fits(model, view.plan), "render_fast: the view's plan comes from prepare_evals() for this model");
    const size_t nc = view_channels(model, view), row = size_t(w) * nc;
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, h, size_t(tile), 0, w, size_t(tile)),
        [&](const tbb::blocked_range2d<int>& range) {
            if (cancel && cancel->load(std::memory_order_relaxed)) return;
            thread_local TileScratch s;
            const int tx0 = range.cols().begin(), ty0 = range.rows().begin();
            fast_block(model, view, x0 + tx0, y0 + ty0, range.cols().end() - tx0, range.rows().end() - ty0,
                       out + size_t(ty0) * row + size_t(tx0) * nc, row, s);
        },
        tbb::simple_partitioner());
}

void render_fast_block(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out,
                       size_t out_stride) {
    thread_local TileScratch s;
    fast_block(model, view, x0, y0, w, h, out, out_stride, s);
}

double terms_per_pixel(const Model& model, const View& view) {
    const Layer layer = view.plan.params.layer;
    double terms = 0;
    for (const Channel& ch : model.channels) {
        if (layer == Layer::Noise || layer == Layer::All) terms += 4.0 * ch.amplitude.size();
        if (layer != Layer::Noise && ch.structure.present())
            // A raster read is 16 multiply-adds, the work of 8 terms of 2 FMAs; shifted, in
            // (1 + kShiftTransition)^2 copies on average.
            terms += layer == Layer::Structure ? 8.0 : 8.0 * (1.0 + kShiftTransition) * (1.0 + kShiftTransition);
    }
    return terms;
}

}  // namespace lrp
