// SPDX-License-Identifier: BSD-3-Clause
#include "trace/scene.h"

#include <pmmintrin.h>  // _MM_SET_DENORMALS_ZERO_MODE (SSE3 header; the macro only sets MXCSR bits)

#include <cmath>

#include "trace/vec3.h"

namespace lrp::trace {

namespace {

// Embree reports errors through a callback: keep the first, print nothing.
void record_error(void* user, RTCError code, const char* message) {
    std::string* e = static_cast<std::string*>(user);
    if (e->empty())
        e->assign(message ? message : "unknown error"), e->append(" (code " + std::to_string(int(code)) + ")");
}

}  // namespace

DenormalsOff::DenormalsOff() : saved_(_mm_getcsr()) {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}
DenormalsOff::~DenormalsOff() { _mm_setcsr(saved_); }

Scene::~Scene() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
}

bool Scene::build(const Mesh& mesh, std::string& error) {
    mesh_ = &mesh;
    std::string e;
    device_ = rtcNewDevice("verbose=0");
    if (!device_)
        return error = "Embree: no device (" +
                       std::string(rtcGetDeviceError(nullptr) == RTC_ERROR_UNSUPPORTED_CPU ? "unsupported CPU"
                                                                                           : "rtcNewDevice failed") +
                       ")",
               false;
    rtcSetDeviceErrorFunction(device_, record_error, &e);
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Shared buffers: the mesh's arrays carry the padding Embree's 16-byte loads need.
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, mesh.positions.data(), 0,
                               3 * sizeof(float), mesh.vertex_count);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(), 0,
                               3 * sizeof(uint32_t), mesh.triangle_count());
    rtcSetGeometryVertexAttributeCount(g, mesh.has_uvs() ? 2 : 1);
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 0, RTC_FORMAT_FLOAT3, mesh.normals.data(), 0,
                               3 * sizeof(float), mesh.vertex_count);
    if (mesh.has_uvs()) {
        // UVs have no padding of their own: Embree reads attributes with 16-byte loads.
        uv_padded_.assign(mesh.uvs.begin(), mesh.uvs.end());
        uv_padded_.resize(mesh.uvs.size() + 4, 0.0f);
        rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 1, RTC_FORMAT_FLOAT2, uv_padded_.data(), 0,
                                   2 * sizeof(float), mesh.vertex_count);
    }
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    geometry_ = rtcGetGeometry(scene_, 0);
    rtcCommitScene(scene_);
    rtcSetDeviceErrorFunction(device_, nullptr, nullptr);
    if (!e.empty()) return error = "Embree: " + e, false;
    return true;
}

Surface Scene::surface(unsigned prim, const double o3[3], const double d3[3]) const {
    const Mesh& m = *mesh_;
    const uint32_t* tri = &m.indices[size_t(prim) * 3];
    const V3 o = v3(o3), d = v3(d3);
    V3 v[3];
    for (int i = 0; i < 3; ++i)
        v[i] = {m.positions[size_t(tri[i]) * 3], m.positions[size_t(tri[i]) * 3 + 1],
                m.positions[size_t(tri[i]) * 3 + 2]};
    const V3 e1 = v[1] - v[0], e2 = v[2] - v[0], nn = cross(e1, e2);
    const double n2 = dot(nn, nn);
    // The hit again, in double: the ray against the triangle's plane, then barycentrics.
    const V3 w0 = v[0] - o;
    const double denom = dot(nn, d);
    const double t = denom != 0.0 ? dot(nn, w0) / denom : 0.0;
    Surface s;
    const V3 p = o + t * d;
    store(p, s.p);
    const V3 q = p - v[0], c1 = cross(q, e2), c2 = cross(e1, q);
    const double b1 = dot(c1, nn) / n2, b2 = dot(c2, nn) / n2, b0 = 1.0 - b1 - b2;
    const double len = std::sqrt(n2);
    V3 ng = nn / len;
    const bool flip = dot(ng, d) > 0.0;  // the back of the triangle: shade the side the ray sees
    float nf[3];
    rtcInterpolate1(geometry_, prim, float(b1), float(b2), RTC_BUFFER_TYPE_VERTEX_ATTRIBUTE, 0, nf, nullptr, nullptr,
                    3);
    V3 n = v3(nf);
    if (flip) ng = -1.0 * ng, n = -1.0 * n;
    double nl = std::sqrt(dot(n, n));
    if (!(nl > 0.0) || dot(n, ng) <= 0.0) {
        n = ng;  // a shading normal behind the face: the face's
        nl = 1.0;
    }
    n = n / nl;
    s.ng[0] = float(ng.x), s.ng[1] = float(ng.y), s.ng[2] = float(ng.z);
    s.n[0] = float(n.x), s.n[1] = float(n.y), s.n[2] = float(n.z);
    s.uv[0] = s.uv[1] = 0.0;
    for (int a = 0; a < 3; ++a) s.grad_u[a] = s.grad_v[a] = 0.0;
    if (m.has_uvs()) {
        double u[3], vv[3];
        for (int i = 0; i < 3; ++i) u[i] = m.uvs[size_t(tri[i]) * 2], vv[i] = m.uvs[size_t(tri[i]) * 2 + 1];
        s.uv[0] = b0 * u[0] + b1 * u[1] + b2 * u[2];
        s.uv[1] = b0 * vv[0] + b1 * vv[1] + b2 * vv[2];
        // The gradient of a linear function f over the triangle (f0, f1, f2 at its corners):
        // ((f1 - f0) (e2 x N) + (f2 - f0) (N x e1)) / |N|^2, which has f1 - f0 along e1 and
        // f2 - f0 along e2. Then projected onto the shading tangent plane.
        const V3 a1 = cross(e2, nn), a2 = cross(nn, e1);
        const V3 gu = ((u[1] - u[0]) * a1 + (u[2] - u[0]) * a2) / n2;
        const V3 gv = ((vv[1] - vv[0]) * a1 + (vv[2] - vv[0]) * a2) / n2;
        const double pu = dot(gu, n), pv = dot(gv, n);
        store(gu - pu * n, s.grad_u), store(gv - pv * n, s.grad_v);
    }
    return s;
}

}  // namespace lrp::trace
