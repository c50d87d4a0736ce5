// SPDX-License-Identifier: BSD-3-Clause
#include "trace/render.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>

#include "core/hash.h"

namespace lrp::trace {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kTile = 16;
constexpr int kChunkSamples = 4096;  // samples traced and textured together, at most (one pixel at least)

// ---- Small vector algebra (double: positions and texture coordinates stay exact)

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 normalize(V3 a) {
    const double l = std::sqrt(dot(a, a));
    return l > 0 ? (1.0 / l) * a : a;
}
V3 v3(const double* p) { return {p[0], p[1], p[2]}; }
V3 v3(const float* p) { return {p[0], p[1], p[2]}; }
// Direction of elevation `el` and azimuth `az` (degrees): az 0 is +Z, 90 is +X.
V3 direction(double el, double az) {
    const double e = el * kPi / 180, a = az * kPi / 180;
    return {std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)};
}
// An orthonormal frame about unit n (Duff et al.'s branchless construction).
void frame_of(V3 n, V3& t, V3& b) {
    const double s = n.z >= 0 ? 1.0 : -1.0, a = -1.0 / (s + n.z), c = n.x * n.y * a;
    t = {1 + s * n.x * n.x * a, s * c, -s * n.x};
    b = {c, s + n.y * n.y * a, -n.y};
}

// ---- Random numbers: a pure function of (frame, pixel, sample, dimension)

double uniform(uint32_t frame, int x, int y, int sample, uint32_t dim) {
    uint32_t h = hash_u32(frame * 0x9E3779B9u ^ hash_u32(uint32_t(x) * 0x85EBCA6Bu ^ hash_u32(uint32_t(y) + 0x27D4EB2Fu)));
    h = hash_u32(h ^ hash_u32(uint32_t(sample) * 0xC2B2AE35u + dim));
    return (h >> 8) * (1.0 / 16777216.0);
}

// ---- Camera

struct Camera {
    V3 position, forward, right, up;
    double half_w = 0, half_h = 0;  // tan of the half angles, or half sizes (orthographic)
    bool ortho = false;
    V3 light;  // towards the key light
};

struct Bounds {
    V3 centre;
    double radius = 1;
};
Bounds bounds_of(const Mesh& m) {
    Bounds b;
    b.centre = {0.5 * (double(m.bounds_min[0]) + m.bounds_max[0]), 0.5 * (double(m.bounds_min[1]) + m.bounds_max[1]),
                0.5 * (double(m.bounds_min[2]) + m.bounds_max[2])};
    // The bounding sphere about the box's centre through the farthest vertex: a sphere frames
    // as a sphere, not as its box's corners.
    double r2 = 0;
    for (size_t i = 0; i < m.vertex_count; ++i) {
        const V3 p = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
        r2 = std::max(r2, dot(p - b.centre, p - b.centre));
    }
    b.radius = std::max(std::sqrt(r2), 1e-30);
    return b;
}

Camera make_camera(const Mesh& mesh, const TraceOptions& o) {
    const Bounds b = bounds_of(mesh);
    const double turn = 360.0 * double(o.frame - 1) / double(std::max(o.frames, 1));
    Camera c;
    const double aspect = double(o.width) / o.height;
    c.ortho = o.projection == Projection::Orthographic;
    const double half_v = std::tan(0.5 * o.fov * kPi / 180);
    // Framed: the bounding sphere fits the narrower side of the view, with a 10% margin.
    const double fit = std::min(half_v, half_v * aspect);
    const double distance = o.distance > 0 ? o.distance : 1.05 * b.radius / std::sin(std::atan(fit));
    const V3 back = direction(o.elevation, o.azimuth + turn);
    c.position = b.centre + distance * back;
    c.forward = -1.0 * back;
    const V3 world_up = {0, 1, 0};
    V3 r = cross(c.forward, world_up);
    if (dot(r, r) < 1e-12) {
        // Looking straight down or up: the image's up is the horizontal direction of the view.
        const V3 h = direction(0, o.azimuth + turn);
        r = cross(c.forward, o.elevation > 0 ? -1.0 * h : h);
    }
    c.right = normalize(r);
    c.up = cross(c.right, c.forward);
    if (c.ortho) {
        const double height = o.ortho_height > 0 ? o.ortho_height : 2.2 * b.radius / std::min(1.0, aspect);
        c.half_h = 0.5 * height, c.half_w = c.half_h * aspect;
    } else {
        c.half_h = half_v, c.half_w = half_v * aspect;
    }
    c.light = direction(o.light_elevation, o.light_azimuth + (o.orbit_object ? turn : 0.0));
    return c;
}

// The ray through image position (px, py) (pixels, y down), and its offsets for one pixel
// right and one down (ray differentials): origin o, direction d (not normalised: the
// differentials are the directions' differences).
struct Ray {
    V3 o, d, ox, dx, oy, dy;
};
Ray camera_ray(const Camera& c, const TraceOptions& opt, double px, double py, double differential) {
    const double sx = 2.0 / opt.width, sy = 2.0 / opt.height;
    const double u = px * sx - 1.0, v = 1.0 - py * sy;
    Ray r;
    if (c.ortho) {
        r.o = c.position + (u * c.half_w) * c.right + (v * c.half_h) * c.up;
        r.d = c.forward;
        r.ox = r.o + (differential * sx * c.half_w) * c.right, r.dx = r.d;
        r.oy = r.o - (differential * sy * c.half_h) * c.up, r.dy = r.d;
    } else {
        r.o = r.ox = r.oy = c.position;
        r.d = c.forward + (u * c.half_w) * c.right + (v * c.half_h) * c.up;
        r.dx = r.d + (differential * sx * c.half_w) * c.right;
        r.dy = r.d - (differential * sy * c.half_h) * c.up;
    }
    return r;
}

// ---- Texture placement (mapping): up to three planar reads per hit, each a texture position,
// the surface gradients of its two coordinates and a blend weight.

struct TextureRead {
    double x = 0, y = 0;
    V3 gx, gy;  // world-space surface gradients of x and y (texture units per world unit)
    double weight = 1;
};

V3 tangential(V3 g, V3 n) { return g - dot(g, n) * n; }

int texture_reads(const Surface& s, const TraceOptions& o, double scale, TextureRead out[3]) {
    const V3 n = v3(s.n), p = v3(s.p);
    const double S = scale;
    switch (o.mapping) {
        case Mapping::Uv:
            // Texture x along u, y down the image as v rises (an upright image for v up).
            out[0].x = S * s.uv[0], out[0].y = S * (1.0 - s.uv[1]);
            out[0].gx = S * v3(s.grad_u), out[0].gy = -S * v3(s.grad_v);
            return 1;
        case Mapping::Object:
            // Planar along the object's Z: x right, y down.
            out[0].x = S * p.x, out[0].y = -S * p.y;
            out[0].gx = tangential({S, 0, 0}, n), out[0].gy = tangential({0, -S, 0}, n);
            return 1;
        case Mapping::Triplanar: {
            // Three planar projections blended by |n_axis|^4, weights under 2% dropped; each
            // projection reads its own region of the texture (offsets), so they do not repeat
            // one another on a box's edges.
            double w[3] = {std::pow(std::fabs(n.x), 4.0), std::pow(std::fabs(n.y), 4.0), std::pow(std::fabs(n.z), 4.0)};
            double total = w[0] + w[1] + w[2];
            for (double& x : w) x = x / total < 0.02 ? 0.0 : x;
            total = w[0] + w[1] + w[2];
            int k = 0;
            for (int axis = 0; axis < 3; ++axis) {
                if (w[axis] == 0.0) continue;
                TextureRead& r = out[k++];
                r.weight = w[axis] / total;
                const double off = 4096.0 * axis;
                if (axis == 0) {
                    r.x = S * p.z + off, r.y = -S * p.y;
                    r.gx = tangential({0, 0, S}, n), r.gy = tangential({0, -S, 0}, n);
                } else if (axis == 1) {
                    r.x = S * p.x + off, r.y = S * p.z;
                    r.gx = tangential({S, 0, 0}, n), r.gy = tangential({0, 0, S}, n);
                } else {
                    r.x = S * p.x, r.y = -S * p.y;
                    r.gx = tangential({S, 0, 0}, n), r.gy = tangential({0, -S, 0}, n);
                }
            }
            return k;
        }
    }
    return 0;
}

// ---- Shading (scene-linear; radiance per unit irradiance of the key light)

struct Rgb {
    double r = 0, g = 0, b = 0;
};
Rgb operator*(double s, Rgb a) { return {s * a.r, s * a.g, s * a.b}; }
Rgb operator+(Rgb a, Rgb b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
Rgb operator*(Rgb a, Rgb b) { return {a.r * b.r, a.g * b.g, a.b * b.b}; }

Rgb environment(const TraceOptions& o, V3 w) {
    const double k = o.environment_intensity;
    if (o.environment == Environment::Constant) return {k, k, k};
    // Sky: a warm horizon to a blue zenith; a dim neutral ground below.
    if (w.y < 0) return k * Rgb{0.22, 0.2, 0.18};
    const double t = std::sqrt(w.y);
    return k * Rgb{1.0 + t * (0.32 - 1.0), 0.97 + t * (0.5 - 0.97), 0.92 + t * (1.0 - 0.92)};
}

// BRDF value f(wo, wi) for unit n, wo, wi; cos terms excluded.
Rgb brdf(const TraceOptions& o, Rgb albedo, V3 n, V3 wo, V3 wi) {
    if (o.material == Material::Lambert) return (1.0 / kPi) * albedo;
    // Where the bump tilts the normal away from the viewer the coat is not seen (its Smith
    // term would divide by a vanishing cosine: fireflies on the silhouette).
    if (dot(n, wo) <= 1e-4 || dot(n, wi) <= 0) return (1.0 / kPi) * albedo;
    // A dielectric coat over the albedo: GGX (Trowbridge-Reitz) with the height-correlated
    // Smith visibility, Schlick's Fresnel at F0 = 0.04, the diffuse scaled by 1 - F.
    const double nl = std::max(dot(n, wi), 1e-8), nv = std::max(dot(n, wo), 1e-8);
    const V3 h = normalize(wo + wi);
    const double nh = std::max(dot(n, h), 0.0), vh = std::max(dot(wo, h), 0.0);
    const double a = std::max(o.roughness * o.roughness, 1e-4), a2 = a * a;
    const double dd = nh * nh * (a2 - 1.0) + 1.0;
    const double D = a2 / (kPi * dd * dd);
    const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
    const double F = 0.04 + 0.96 * std::pow(1.0 - vh, 5.0);
    const double spec = D * vis * F;
    return Rgb{spec, spec, spec} + ((1.0 - F) / kPi) * albedo;
}

// ---- Tiles

struct Sample {
    int pixel = 0;  // index within the tile
    bool hit = false;
    Ray ray;
    Surface s;
    int first_read = 0, reads = 0;
    V3 normal;  // bumped
    Rgb albedo;
    double height = 0, depth = 0;
    double uv[2] = {0, 0};
};

}  // namespace

std::vector<std::string> trace_channel_names(const TraceOptions& o) {
    std::vector<std::string> n = {"R", "G", "B", "A"};
    if (o.aov_albedo) n.insert(n.end(), {"albedo.R", "albedo.G", "albedo.B"});
    if (o.aov_normal) n.insert(n.end(), {"N.X", "N.Y", "N.Z"});
    if (o.aov_depth) n.push_back("Z");
    if (o.aov_uv) n.insert(n.end(), {"uv.U", "uv.V"});
    if (o.aov_height) n.push_back("height");
    return n;
}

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

bool trace_frame(const Scene& scene, const PointEvaluator& texture, const TraceOptions& o, int row_begin, int row_end,
                 std::vector<float>& pixels, TraceStats* stats, const std::atomic<bool>* cancel,
                 const std::function<void(double)>& progress, std::string& error) {
    row_end = std::min(row_end, o.height);
    if (row_begin < 0 || row_begin % kTile != 0 || row_end <= row_begin)
        return error = "trace_frame: rows [" + std::to_string(row_begin) + ", " + std::to_string(row_end) +
                       ") do not start on a tile row",
               false;
    const Model& model = texture.model();
    const Camera cam = make_camera(scene.mesh(), o);
    const Bounds bounds = bounds_of(scene.mesh());
    const double scale = o.texture_scale > 0 ? o.texture_scale : texture_scale_for(scene.mesh(), model, o.mapping);
    const int channels = int(trace_channel_names(o).size());
    const uint32_t colours = model.output_channels();
    const bool need_height = o.bump > 0 || o.aov_height;
    pixels.assign(size_t(o.width) * size_t(row_end - row_begin) * size_t(channels), 0.0f);
    // pbrt-v4's scale of the differentials: a sample of spp filters 1 / sqrt(spp) of a pixel.
    const double differential = std::max(0.125, 1.0 / std::sqrt(double(o.spp)));
    const double eps = 1e-4 * bounds.radius;
    const double cos_max = std::cos(0.5 * o.light_angle * kPi / 180);
    V3 lt, lb;  // the key light's cone frame
    frame_of(cam.light, lt, lb);
    const uint32_t frame = uint32_t(o.frame);
    // Tiles of the band (the band starts on a tile row; the frame's last row ends the last tile).
    const int tiles_x = (o.width + kTile - 1) / kTile;
    const int tile_y0 = row_begin / kTile, tile_y1 = (row_end + kTile - 1) / kTile, tiles_y = tile_y1 - tile_y0;
    std::atomic<int> done{0};
    std::mutex progress_mutex;
    std::atomic<uint64_t> camera_rays{0}, shadow_rays{0}, points{0};
    std::atomic<int64_t> texture_ns{0}, other_ns{0};
    RTCScene handle = scene.handle();

    tbb::parallel_for(tbb::blocked_range2d<int>(tile_y0, tile_y1, 1, 0, tiles_x, 1), [&](const tbb::blocked_range2d<int>& r) {
        DenormalsOff ftz;
        std::vector<Sample> samples;
        std::vector<RTCRayHit> hits;
        std::vector<RTCRay> shadows;
        std::vector<double> xy;
        std::vector<Footprint> fps;
        std::vector<float> values;
        std::vector<HeightSample> heights;
        std::vector<TextureRead> reads;
        for (int ty = r.rows().begin(); ty < r.rows().end(); ++ty)
            for (int tx = r.cols().begin(); tx < r.cols().end(); ++tx) {
                if (cancel && cancel->load()) return;
                const int x0 = tx * kTile, y0 = ty * kTile;
                const int tw = std::min(kTile, o.width - x0), th = std::min(kTile, row_end - y0);
                std::vector<double> acc(size_t(tw) * th * size_t(channels), 0.0);
                std::vector<int> count(size_t(tw) * th, 0);
                // The tile's pixels in runs of at most kChunkSamples samples (one pixel at least),
                // so memory stays bounded at any spp; each pixel's samples stay together and in
                // order, so the runs do not change a bit.
                const int run = std::max(1, kChunkSamples / o.spp);
                for (int p0 = 0; p0 < tw * th; p0 += run) {
                    const auto t0 = std::chrono::steady_clock::now();
                    // Camera rays: the run's samples, traced as one coherent stream.
                    samples.clear(), hits.clear();
                    for (int pi = p0; pi < std::min(tw * th, p0 + run); ++pi) {
                        const int i = pi % tw, j = pi / tw;
                        const int px = x0 + i, py = y0 + j;
                        // Samples: the pixel centre at 1 spp, else the R2 sequence rotated per pixel.
                        const double rx = uniform(frame, px, py, -1, 0), ry = uniform(frame, px, py, -1, 1);
                        for (int k = 0; k < o.spp; ++k) {
                            double sx = 0.5, sy = 0.5;
                            if (o.spp > 1) {
                                sx = rx + 0.7548776662466927 * k, sy = ry + 0.5698402909980532 * k;
                                sx -= std::floor(sx), sy -= std::floor(sy);
                            }
                            Sample s;
                            s.pixel = j * tw + i;
                            s.ray = camera_ray(cam, o, px + sx, py + sy, differential);
                            samples.push_back(s);
                            RTCRayHit h{};
                            h.ray.org_x = float(s.ray.o.x), h.ray.org_y = float(s.ray.o.y), h.ray.org_z = float(s.ray.o.z);
                            h.ray.dir_x = float(s.ray.d.x), h.ray.dir_y = float(s.ray.d.y), h.ray.dir_z = float(s.ray.d.z);
                            h.ray.tnear = 0.0f, h.ray.tfar = INFINITY, h.ray.mask = ~0u;
                            h.hit.geomID = h.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                            hits.push_back(h);
                        }
                    }
                    RTCIntersectContext ctx;
                    rtcInitIntersectContext(&ctx);
                    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
                    rtcIntersect1M(handle, &ctx, hits.data(), unsigned(hits.size()), sizeof(RTCRayHit));
                    // Hits: the surface (refined in double), its texture reads and their footprints.
                    xy.clear(), fps.clear(), reads.clear();
                    for (size_t k = 0; k < samples.size(); ++k) {
                        Sample& s = samples[k];
                        if (hits[k].hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
                        const double o3[3] = {s.ray.o.x, s.ray.o.y, s.ray.o.z}, d3[3] = {s.ray.d.x, s.ray.d.y, s.ray.d.z};
                        s.s = scene.surface(hits[k].hit.primID, o3, d3);
                        s.hit = true;
                        const V3 p = v3(s.s.p), ng = v3(s.s.ng);
                        s.depth = dot(p - cam.position, cam.forward);
                        // pbrt-v4's differentials: the offset rays against the tangent plane at p.
                        V3 dpdx, dpdy;
                        const double ddx = dot(ng, s.ray.dx), ddy = dot(ng, s.ray.dy);
                        if (std::fabs(ddx) > 1e-12 && std::fabs(ddy) > 1e-12) {
                            dpdx = (s.ray.ox + (dot(ng, p - s.ray.ox) / ddx) * s.ray.dx) - p;
                            dpdy = (s.ray.oy + (dot(ng, p - s.ray.oy) / ddy) * s.ray.dy) - p;
                        }
                        TextureRead tr[3];
                        const int n = texture_reads(s.s, o, scale, tr);
                        s.first_read = int(reads.size()), s.reads = n;
                        for (int q = 0; q < n; ++q) {
                            reads.push_back(tr[q]);
                            xy.push_back(tr[q].x), xy.push_back(tr[q].y);
                            Footprint f;
                            if (o.filter) {
                                // The pixel's parallelogram in texture space; per axis the box of its
                                // variance (M20 then subtracts the example's own pixel).
                                const double xdx = dot(tr[q].gx, dpdx), xdy = dot(tr[q].gx, dpdy);
                                const double ydx = dot(tr[q].gy, dpdx), ydy = dot(tr[q].gy, dpdy);
                                f = pixel_footprint(std::sqrt(xdx * xdx + xdy * xdy), std::sqrt(ydx * ydx + ydy * ydy));
                            }
                            fps.push_back(f);
                        }
                        if (o.aov_uv) {
                            if (o.mapping == Mapping::Uv)
                                s.uv[0] = s.s.uv[0], s.uv[1] = s.s.uv[1];
                            else
                                s.uv[0] = tr[0].x / scale, s.uv[1] = -tr[0].y / scale;
                        }
                    }
                    const auto t1 = std::chrono::steady_clock::now();
                    // The texture: every read of the tile in one batch.
                    const size_t nq = fps.size();
                    values.resize(nq * colours);
                    heights.resize(need_height ? nq : 0);
                    texture.evaluate(nq, xy.data(), fps.data(), values.data(), need_height ? heights.data() : nullptr);
                    const auto t2 = std::chrono::steady_clock::now();
                    // Shading: the texture blended, the bump, then the key light's and the
                    // environment's shadow rays.
                    shadows.clear();
                    for (size_t k = 0; k < samples.size(); ++k) {
                        Sample& s = samples[k];
                        if (!s.hit) continue;
                        Rgb c;
                        V3 grad;
                        double height = 0;
                        for (int q = 0; q < s.reads; ++q) {
                            const size_t at = size_t(s.first_read + q);
                            const TextureRead& tr = reads[at];
                            const float* v = &values[at * colours];
                            c = c + tr.weight * (colours == 3 ? Rgb{v[0], v[1], v[2]} : Rgb{v[0], v[0], v[0]});
                            if (need_height) {
                                const HeightSample& h = heights[at];
                                height += tr.weight * h.height;
                                // The surface gradient of the displacement bump h (texture units),
                                // in world units: the texture's gradient through the mapping, scaled
                                // by the world length of a texture unit (Mikkelsen's surface gradient).
                                const double area = std::sqrt(dot(cross(tr.gx, tr.gy), cross(tr.gx, tr.gy)));
                                if (area > 0)
                                    grad = grad + (tr.weight / std::sqrt(area)) * (double(h.dx) * tr.gx + double(h.dy) * tr.gy);
                            }
                        }
                        s.albedo = {std::clamp(c.r, 0.0, 1.0), std::clamp(c.g, 0.0, 1.0), std::clamp(c.b, 0.0, 1.0)};
                        s.height = height;
                        s.normal = v3(s.s.n);
                        if (o.bump > 0) s.normal = normalize(s.normal - o.bump * grad);
                        const V3 p = v3(s.s.p), ng = v3(s.s.ng), origin = p + eps * ng;
                        const int px = x0 + s.pixel % tw, py = y0 + s.pixel / tw, si = int(k % size_t(o.spp));
                        // The key light: a direction in its cone.
                        const double u1 = uniform(frame, px, py, si, 2), u2 = uniform(frame, px, py, si, 3);
                        const double ct = 1.0 - u1 * (1.0 - cos_max), st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
                        const V3 wl = normalize(ct * cam.light + (st * std::cos(2 * kPi * u2)) * lt + (st * std::sin(2 * kPi * u2)) * lb);
                        // The environment: cosine-weighted about the bumped normal.
                        V3 nt, nb;
                        frame_of(s.normal, nt, nb);
                        const double u3 = uniform(frame, px, py, si, 4), u4 = uniform(frame, px, py, si, 5);
                        const double rr = std::sqrt(u3), phi = 2 * kPi * u4;
                        const V3 we = normalize((rr * std::cos(phi)) * nt + (rr * std::sin(phi)) * nb +
                                                std::sqrt(std::max(0.0, 1.0 - u3)) * s.normal);
                        for (const V3& w : {wl, we}) {
                            RTCRay ray{};
                            ray.org_x = float(origin.x), ray.org_y = float(origin.y), ray.org_z = float(origin.z);
                            ray.dir_x = float(w.x), ray.dir_y = float(w.y), ray.dir_z = float(w.z);
                            ray.tnear = 0.0f, ray.mask = ~0u;
                            // Below the geometric surface: blocked without tracing.
                            ray.tfar = dot(w, ng) > 0 ? INFINITY : -INFINITY;
                            shadows.push_back(ray);
                        }
                    }
                    RTCIntersectContext sctx;
                    rtcInitIntersectContext(&sctx);
                    size_t traced = 0;
                    for (const RTCRay& ray : shadows) traced += ray.tfar > 0;
                    rtcOccluded1M(handle, &sctx, shadows.data(), unsigned(shadows.size()), sizeof(RTCRay));
                    // Accumulation, in sample order (the same sums whatever the thread).
                    size_t shadow = 0;
                    for (size_t k = 0; k < samples.size(); ++k) {
                        const Sample& s = samples[k];
                        if (!s.hit) continue;
                        double* a = &acc[size_t(s.pixel) * channels];
                        const V3 wo = normalize(-1.0 * s.ray.d);
                        const RTCRay& sun = shadows[shadow++];
                        const RTCRay& env = shadows[shadow++];
                        Rgb L;
                        const V3 wl = {sun.dir_x, sun.dir_y, sun.dir_z}, we = {env.dir_x, env.dir_y, env.dir_z};
                        const double nl = dot(s.normal, wl);
                        if (sun.tfar > 0 && nl > 0) L = L + (o.light_intensity * nl) * brdf(o, s.albedo, s.normal, wo, wl);
                        if (env.tfar > 0 && dot(s.normal, we) > 0)
                            L = L + kPi * (environment(o, we) * brdf(o, s.albedo, s.normal, wo, we));
                        a[0] += L.r, a[1] += L.g, a[2] += L.b, a[3] += 1.0;
                        int c = 4;
                        if (o.aov_albedo) a[c] += s.albedo.r, a[c + 1] += s.albedo.g, a[c + 2] += s.albedo.b, c += 3;
                        if (o.aov_normal) a[c] += s.normal.x, a[c + 1] += s.normal.y, a[c + 2] += s.normal.z, c += 3;
                        if (o.aov_depth) a[c++] += s.depth;
                        if (o.aov_uv) a[c] += s.uv[0], a[c + 1] += s.uv[1], c += 2;
                        if (o.aov_height) a[c++] += s.height;
                        ++count[size_t(s.pixel)];
                    }
                    const auto t3 = std::chrono::steady_clock::now();
                    texture_ns += std::chrono::duration_cast<std::chrono::nanoseconds>(t2 - t1).count();
                    other_ns += std::chrono::duration_cast<std::chrono::nanoseconds>((t1 - t0) + (t3 - t2)).count();
                    camera_rays += samples.size(), shadow_rays += traced, points += nq;
                }
                for (int j = 0; j < th; ++j)
                    for (int i = 0; i < tw; ++i) {
                        const size_t pi = size_t(j) * tw + i;
                        const double* a = &acc[pi * channels];
                        float* out = &pixels[((size_t(y0 - row_begin + j) * o.width) + size_t(x0 + i)) * channels];
                        for (int c = 0; c < 4; ++c) out[c] = float(a[c] / o.spp);
                        for (int c = 4; c < channels; ++c) out[c] = count[pi] ? float(a[c] / count[pi]) : 0.0f;
                    }
                const int d = ++done;
                if (progress && progress_mutex.try_lock()) {
                    progress(double(d) / (double(tiles_x) * tiles_y));
                    progress_mutex.unlock();
                }
            }
    }, tbb::simple_partitioner());
    if (cancel && cancel->load()) return error = "interrupted", false;
    if (stats) {
        stats->texture_seconds += texture_ns.load() * 1e-9, stats->other_seconds += other_ns.load() * 1e-9;
        stats->camera_rays += camera_rays, stats->shadow_rays += shadow_rays, stats->texture_points += points;
    }
    return true;
}

}  // namespace lrp::trace
