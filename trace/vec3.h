// SPDX-License-Identifier: BSD-3-Clause
// The renderer's vector algebra, in double (positions and texture coordinates stay exact), and
// its colours: one header for the meshes, the scene, the camera, the footprints and shading.
#pragma once

#include <cmath>

namespace lrp::trace {

constexpr double kPi = 3.14159265358979323846;

struct V3 {
    double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3 operator/(V3 a, double s) { return {a.x / s, a.y / s, a.z / s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
// a / |a|, or a itself when it is zero.
inline V3 normalize(V3 a) {
    const double l = std::sqrt(dot(a, a));
    return l > 0 ? (1.0 / l) * a : a;
}
inline V3 v3(const double* p) { return {p[0], p[1], p[2]}; }
inline V3 v3(const float* p) { return {p[0], p[1], p[2]}; }
inline void store(V3 a, double* p) { p[0] = a.x, p[1] = a.y, p[2] = a.z; }
inline bool finite(V3 a) { return std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z); }

// Direction of elevation `el` and azimuth `az` (degrees): az 0 is +Z, 90 is +X.
inline V3 direction(double el, double az) {
    const double e = el * kPi / 180, a = az * kPi / 180;
    return {std::cos(e) * std::sin(a), std::sin(e), std::cos(e) * std::cos(a)};
}

// An orthonormal frame (t, b) about unit n (Duff et al.'s branchless construction).
inline void frame_of(V3 n, V3& t, V3& b) {
    const double s = n.z >= 0 ? 1.0 : -1.0, a = -1.0 / (s + n.z), c = n.x * n.y * a;
    t = {1 + s * n.x * n.x * a, s * c, -s * n.x};
    b = {c, s + n.y * n.y * a, -n.y};
}

// Scene-linear colour.
struct Rgb {
    double r = 0, g = 0, b = 0;
};
inline Rgb operator*(double s, Rgb a) { return {s * a.r, s * a.g, s * a.b}; }
inline Rgb operator+(Rgb a, Rgb b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }
inline Rgb operator*(Rgb a, Rgb b) { return {a.r * b.r, a.g * b.g, a.b * b.b}; }

}  // namespace lrp::trace
