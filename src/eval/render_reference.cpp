// SPDX-License-Identifier: BSD-3-Clause
// render_reference(): evaluate() at every pixel of a view, in parallel.
#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <lrp/evaluate.h>

namespace lrp {

void render_reference(const Model& model, const View& view, int64_t x0, int64_t y0, int w, int h, float* out, int tile,
                      const std::atomic<bool>* cancel) {
    const size_t nc = view_channels(model, view), colours = model.output_channels();
    const bool aov = view.aovs.height || view.aovs.gradient;
    tbb::parallel_for(
        tbb::blocked_range2d<int>(0, h, size_t(tile), 0, w, size_t(tile)),
        [&](const tbb::blocked_range2d<int>& r) {
            if (cancel && cancel->load(std::memory_order_relaxed)) return;
            for (int j = r.rows().begin(); j < r.rows().end(); ++j) {
                const double y = pixel_to_texture(view.origin_y, view.scale_y, y0 + j);
                for (int i = r.cols().begin(); i < r.cols().end(); ++i) {
                    const double x = pixel_to_texture(view.origin_x, view.scale_x, x0 + i);
                    float* o = out + (size_t(j) * w + i) * nc;
                    HeightSample hs;
                    evaluate(model, view.plan, x, y, o, aov ? &hs : nullptr);
                    float* a = o + colours;
                    if (view.aovs.height) *a++ = hs.height;
                    if (view.aovs.gradient) a[0] = hs.dx, a[1] = hs.dy;
                }
            }
        },
        tbb::simple_partitioner());
}

}  // namespace lrp
