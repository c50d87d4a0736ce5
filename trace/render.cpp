// SPDX-License-Identifier: BSD-3-Clause
#include "trace/render.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "trace/camera.h"
#include "trace/footprint.h"
#include "trace/shading.h"
#include "trace/vec3.h"

namespace lrp::trace {

namespace {

constexpr int kTile = 16;
constexpr int kChunkSamples = 4096;  // samples traced and textured together, at most (one pixel at least)

// ---- Tiles

// A camera sample of a tile: its ray, its hit and texture reads, what it gives its pixel.
struct Sample {
    int pixel = 0;  // index within the tile
    bool hit = false;
    Ray ray;
    Surface s;
    int first_read = 0, reads = 0;
    SampleResult result;
};

}  // namespace

double texture_scale_for(const Mesh& mesh, const Model& model, Mapping mapping) {
    const double example = std::max(model.input_width, model.input_height);
    if (mapping == Mapping::Uv) return 2.0 * example;
    return example / bounds_of(mesh).radius;
}

void camera_matrix(const Mesh& mesh, const TraceOptions& o, float m[16]) {
    const Camera c = make_camera(mesh, o);
    // Rows: right, up, -forward; the translation takes the position to the origin.
    const V3 rows[3] = {c.right, c.up, -1.0 * c.forward};
    for (int i = 0; i < 3; ++i) {
        m[4 * i] = float(rows[i].x), m[4 * i + 1] = float(rows[i].y), m[4 * i + 2] = float(rows[i].z);
        m[4 * i + 3] = float(-dot(rows[i], c.position));
    }
    m[12] = m[13] = m[14] = 0, m[15] = 1;
}

// ---- The frame: what every tile shares, and one thread's tiles in stages

namespace {

// What every tile of a frame shares.
struct FrameContext {
    const Scene& scene;
    const PointEvaluator& texture;
    const TraceOptions& o;
    Camera cam;
    KeyLight light;
    double scale = 1, differential = 1, eps = 0;
    int channels = 4;
    uint32_t colours = 1, frame = 1;
    bool need_height = false;
};

// One thread's tiles: a tile's pixels in runs of at most kChunkSamples samples, each run traced
// in stages (camera rays, hits and their texture reads, the texture, shading and shadow rays,
// accumulation), the buffers kept from run to run.
class TileTracer {
  public:
    explicit TileTracer(const FrameContext& f) : f_(f) {}

    // Tile (x0, y0) of tw x th pixels into `out` (the band's pixels, rows from row_begin).
    void trace(int x0, int y0, int tw, int th, int row_begin, std::vector<float>& out) {
        const TraceOptions& o = f_.o;
        acc_.assign(size_t(tw) * th * size_t(f_.channels), 0.0);
        count_.assign(size_t(tw) * th, 0);
        // Runs of whole pixels (one at least), so memory stays bounded at any spp; each pixel's
        // samples stay together and in order, so the runs do not change a bit.
        const int run = std::max(1, kChunkSamples / o.spp);
        for (int p0 = 0; p0 < tw * th; p0 += run) {
            const auto t0 = std::chrono::steady_clock::now();
            camera_rays(x0, y0, tw, p0, std::min(tw * th, p0 + run));
            hits_and_reads();
            const auto t1 = std::chrono::steady_clock::now();
            // The texture: every read of the run in one batch.
            const size_t nq = fps_.size();
            values_.resize(nq * f_.colours);
            heights_.resize(f_.need_height ? nq : 0);
            f_.texture.evaluate(nq, xy_.data(), fps_.data(), values_.data(),
                                f_.need_height ? heights_.data() : nullptr);
            const auto t2 = std::chrono::steady_clock::now();
            shade(x0, y0, tw);
            const size_t traced = shadow_rays();
            accumulate_run();
            const auto t3 = std::chrono::steady_clock::now();
            texture_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(t2 - t1).count();
            other_ns += std::chrono::duration_cast<std::chrono::nanoseconds>((t1 - t0) + (t3 - t2)).count();
            camera_ray_count += samples_.size(), shadow_ray_count += traced, point_count += nq;
        }
        for (int j = 0; j < th; ++j)
            for (int i = 0; i < tw; ++i) {
                const size_t pi = size_t(j) * tw + i;
                resolve(&acc_[pi * f_.channels], count_[pi], o.spp, f_.channels,
                        &out[((size_t(y0 - row_begin + j) * o.width) + size_t(x0 + i)) * f_.channels]);
            }
    }

    uint64_t camera_ray_count = 0, shadow_ray_count = 0, point_count = 0;
    int64_t texture_ns = 0, other_ns = 0;

  private:
    // The run's samples (pixels [p0, p1) of the tile) and their rays, traced as one coherent
    // stream.
    void camera_rays(int x0, int y0, int tw, int p0, int p1) {
        const TraceOptions& o = f_.o;
        samples_.clear(), hits_.clear();
        for (int pi = p0; pi < p1; ++pi) {
            const int i = pi % tw, j = pi / tw;
            const int px = x0 + i, py = y0 + j;
            for (int k = 0; k < o.spp; ++k) {
                double sx, sy;
                pixel_sample(f_.frame, px, py, k, o.spp, sx, sy);
                Sample s;
                s.pixel = j * tw + i;
                s.ray = camera_ray(f_.cam, o, px + sx, py + sy, f_.differential);
                samples_.push_back(s);
                RTCRayHit h{};
                h.ray.org_x = float(s.ray.o.x), h.ray.org_y = float(s.ray.o.y), h.ray.org_z = float(s.ray.o.z);
                h.ray.dir_x = float(s.ray.d.x), h.ray.dir_y = float(s.ray.d.y), h.ray.dir_z = float(s.ray.d.z);
                h.ray.tnear = 0.0f, h.ray.tfar = INFINITY, h.ray.mask = ~0u;
                h.hit.geomID = h.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                hits_.push_back(h);
            }
        }
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        rtcIntersect1M(f_.scene.handle(), &ctx, hits_.data(), unsigned(hits_.size()), sizeof(RTCRayHit));
    }

    // Each hit's surface (refined in double), its texture reads and their footprints.
    void hits_and_reads() {
        const TraceOptions& o = f_.o;
        xy_.clear(), fps_.clear(), reads_.clear();
        for (size_t k = 0; k < samples_.size(); ++k) {
            Sample& s = samples_[k];
            if (hits_[k].hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
            const double o3[3] = {s.ray.o.x, s.ray.o.y, s.ray.o.z}, d3[3] = {s.ray.d.x, s.ray.d.y, s.ray.d.z};
            s.s = f_.scene.surface(hits_[k].hit.primID, o3, d3);
            s.hit = true;
            const V3 p = v3(s.s.p), ng = v3(s.s.ng);
            s.result.depth = dot(p - f_.cam.position, f_.cam.forward);
            V3 dpdx, dpdy;
            surface_differentials(s.ray, p, ng, dpdx, dpdy);
            TextureRead tr[3];
            const int n = texture_reads(s.s, o, f_.scale, tr);
            s.first_read = int(reads_.size()), s.reads = n;
            for (int q = 0; q < n; ++q) {
                reads_.push_back(tr[q]);
                xy_.push_back(tr[q].x), xy_.push_back(tr[q].y);
                fps_.push_back(o.filter ? read_footprint(tr[q], dpdx, dpdy) : Footprint{});
            }
            if (o.aov_uv) {
                if (o.mapping == Mapping::Uv)
                    s.result.uv[0] = s.s.uv[0], s.result.uv[1] = s.s.uv[1];
                else
                    s.result.uv[0] = tr[0].x / f_.scale, s.result.uv[1] = -tr[0].y / f_.scale;
            }
        }
    }

    // Each hit shaded: the texture's reads blended, the bump, then the key light's and the
    // environment's shadow rays.
    void shade(int x0, int y0, int tw) {
        const TraceOptions& o = f_.o;
        const uint32_t colours = f_.colours;
        shadows_.clear();
        for (size_t k = 0; k < samples_.size(); ++k) {
            Sample& s = samples_[k];
            if (!s.hit) continue;
            Rgb c;
            V3 grad;
            double height = 0;
            for (int q = 0; q < s.reads; ++q) {
                const size_t at = size_t(s.first_read + q);
                const TextureRead& tr = reads_[at];
                const float* v = &values_[at * colours];
                c = c + tr.weight * (colours == 3 ? Rgb{v[0], v[1], v[2]} : Rgb{v[0], v[0], v[0]});
                V3 term;
                if (f_.need_height) {
                    const HeightSample& h = heights_[at];
                    height += tr.weight * h.height;
                    if (bump_gradient(tr, h, term)) grad = grad + term;
                }
            }
            SampleResult& res = s.result;
            res.albedo = {std::clamp(c.r, 0.0, 1.0), std::clamp(c.g, 0.0, 1.0), std::clamp(c.b, 0.0, 1.0)};
            res.height = height;
            res.normal = v3(s.s.n);
            if (o.bump > 0) res.normal = normalize(res.normal - o.bump * grad);
            const V3 p = v3(s.s.p), ng = v3(s.s.ng), origin = p + f_.eps * ng;
            const int px = x0 + s.pixel % tw, py = y0 + s.pixel / tw, si = int(k % size_t(o.spp));
            // The key light: a direction in its cone; the environment: cosine-weighted about the
            // bumped normal.
            const uint32_t frame = f_.frame;
            const V3 wl = light_sample(f_.light, uniform(frame, px, py, si, 2), uniform(frame, px, py, si, 3));
            const V3 we = cosine_sample(res.normal, uniform(frame, px, py, si, 4), uniform(frame, px, py, si, 5));
            for (const V3& w : {wl, we}) {
                RTCRay ray{};
                ray.org_x = float(origin.x), ray.org_y = float(origin.y), ray.org_z = float(origin.z);
                ray.dir_x = float(w.x), ray.dir_y = float(w.y), ray.dir_z = float(w.z);
                ray.tnear = 0.0f, ray.mask = ~0u;
                // Below the geometric surface: blocked without tracing.
                ray.tfar = dot(w, ng) > 0 ? INFINITY : -INFINITY;
                shadows_.push_back(ray);
            }
        }
    }

    // The shadow rays (those below the surface are not traced); how many were.
    size_t shadow_rays() {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        size_t traced = 0;
        for (const RTCRay& ray : shadows_) traced += ray.tfar > 0;
        rtcOccluded1M(f_.scene.handle(), &ctx, shadows_.data(), unsigned(shadows_.size()), sizeof(RTCRay));
        return traced;
    }

    // Each hit's radiance from its unblocked lights, into its pixel's sums in sample order (the
    // same sums whatever the thread).
    void accumulate_run() {
        const TraceOptions& o = f_.o;
        size_t shadow = 0;
        for (Sample& s : samples_) {
            if (!s.hit) continue;
            SampleResult& res = s.result;
            const V3 wo = normalize(-1.0 * s.ray.d);
            const RTCRay& sun = shadows_[shadow++];
            const RTCRay& env = shadows_[shadow++];
            Rgb L;
            const V3 wl = {sun.dir_x, sun.dir_y, sun.dir_z}, we = {env.dir_x, env.dir_y, env.dir_z};
            const double nl = dot(res.normal, wl);
            if (sun.tfar > 0 && nl > 0) L = L + (o.light_intensity * nl) * brdf(o, res.albedo, res.normal, wo, wl);
            if (env.tfar > 0 && dot(res.normal, we) > 0)
                L = L + kPi * (environment(o, we) * brdf(o, res.albedo, res.normal, wo, we));
            res.radiance = L;
            accumulate(o, res, &acc_[size_t(s.pixel) * f_.channels]);
            ++count_[size_t(s.pixel)];
        }
    }

    const FrameContext& f_;
    std::vector<Sample> samples_;
    std::vector<RTCRayHit> hits_;
    std::vector<RTCRay> shadows_;
    std::vector<double> xy_;
    std::vector<Footprint> fps_;
    std::vector<float> values_;
    std::vector<HeightSample> heights_;
    std::vector<TextureRead> reads_;
    std::vector<double> acc_;
    std::vector<int> count_;
};

}  // namespace

bool trace_frame(const Scene& scene, const PointEvaluator& texture, const TraceOptions& o, int row_begin, int row_end,
                 std::vector<float>& pixels, TraceStats* stats, const std::atomic<bool>* cancel,
                 const std::function<void(double)>& progress, std::string& error) {
    row_end = std::min(row_end, o.height);
    if (row_begin < 0 || row_begin % kTile != 0 || row_end <= row_begin)
        return error = "trace_frame: rows [" + std::to_string(row_begin) + ", " + std::to_string(row_end) +
                       ") do not start on a tile row",
               false;
    FrameContext f{scene, texture, o, make_camera(scene.mesh(), o), {}};
    f.light = key_light(f.cam.light, o);
    f.scale = o.texture_scale > 0 ? o.texture_scale : texture_scale_for(scene.mesh(), texture.model(), o.mapping);
    f.differential = ray_differential_scale(o.spp);
    f.eps = 1e-4 * bounds_of(scene.mesh()).radius;
    f.channels = int(trace_channel_names(o).size());
    f.colours = texture.model().output_channels();
    f.frame = uint32_t(o.frame);
    f.need_height = o.bump > 0 || o.aov_height;
    pixels.assign(size_t(o.width) * size_t(row_end - row_begin) * size_t(f.channels), 0.0f);
    // Tiles of the band (the band starts on a tile row; the frame's last row ends the last tile).
    const int tiles_x = (o.width + kTile - 1) / kTile;
    const int tile_y0 = row_begin / kTile, tile_y1 = (row_end + kTile - 1) / kTile, tiles_y = tile_y1 - tile_y0;
    std::atomic<int> done{0};
    std::mutex progress_mutex;
    std::atomic<uint64_t> camera_rays{0}, shadow_rays{0}, points{0};
    std::atomic<int64_t> texture_ns{0}, other_ns{0};
    tbb::parallel_for(
        tbb::blocked_range2d<int>(tile_y0, tile_y1, 1, 0, tiles_x, 1),
        [&](const tbb::blocked_range2d<int>& r) {
            DenormalsOff ftz;
            TileTracer tracer(f);
            for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
                for (int tx = r.cols().begin(); tx < r.cols().end() && !(cancel && cancel->load()); ++tx) {
                    const int x0 = tx * kTile, y0 = ty * kTile;
                    tracer.trace(x0, y0, std::min(kTile, o.width - x0), std::min(kTile, row_end - y0), row_begin,
                                 pixels);
                    const int d = ++done;
                    if (progress && progress_mutex.try_lock()) {
                        progress(double(d) / (double(tiles_x) * tiles_y));
                        progress_mutex.unlock();
                    }
                }
            camera_rays += tracer.camera_ray_count, shadow_rays += tracer.shadow_ray_count,
                points += tracer.point_count;
            texture_ns += tracer.texture_ns, other_ns += tracer.other_ns;
        },
        tbb::simple_partitioner());
    if (cancel && cancel->load()) return error = "interrupted", false;
    if (stats) {
        stats->texture_seconds += texture_ns.load() * 1e-9, stats->other_seconds += other_ns.load() * 1e-9;
        stats->camera_rays += camera_rays, stats->shadow_rays += shadow_rays, stats->texture_points += points;
    }
    return true;
}

}  // namespace lrp::trace
