// SPDX-License-Identifier: BSD-3-Clause
#include "trace/mesh.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "trace/mesh_limits.h"
#include "trace/shapes.h"

namespace lrp::trace {
namespace {

// The body of a binary little-endian PLY of one triangle (3 float xyz vertices, one face of
// uchar count and int indices) after its header.
void append_binary_triangle(std::string& ply) {
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const int32_t face[3] = {0, 1, 2};
    ply.append(reinterpret_cast<const char*>(xyz), sizeof xyz).append(1, '\3');
    ply.append(reinterpret_cast<const char*>(face), sizeof face);
}

constexpr double kPi = 3.14159265358979323846;
using V = std::array<double, 3>;

V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V cross(const V& a, const V& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V position(const Mesh& m, uint32_t i) { return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]}; }
V normal(const Mesh& m, uint32_t i) { return {m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2]}; }
V face(const Mesh& m, size_t t) {  // twice the area, along the geometric normal
    const uint32_t* i = &m.indices[3 * t];
    const V a = position(m, i[0]);
    return cross(sub(position(m, i[1]), a), sub(position(m, i[2]), a));
}

double area(const Mesh& m) {
    double sum = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) sum += std::sqrt(dot(face(m, t), face(m, t))) / 2;
    return sum;
}
double volume(const Mesh& m) {  // divergence theorem: sum of the signed tetrahedra from the origin
    double sum = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t) sum += dot(position(m, m.indices[3 * t]), face(m, t)) / 6;
    return sum;
}

// What every finished mesh must satisfy: sizes and padding, unit normals, valid indices, the
// winding agreeing with the normals at every corner, UVs (if any) in [0, 1].
void expect_well_formed(const Mesh& m) {
    const size_t n = m.vertex_count;
    ASSERT_GT(m.triangle_count(), 0u);
    ASSERT_EQ(m.positions.size(), 3 * n + 1);
    ASSERT_EQ(m.normals.size(), 3 * n + 1);
    EXPECT_EQ(m.positions.back(), 0.0f);
    EXPECT_EQ(m.normals.back(), 0.0f);
    EXPECT_TRUE(m.uvs.empty() || m.uvs.size() == 2 * n);
    for (uint32_t i = 0; i < n; ++i) EXPECT_NEAR(std::sqrt(dot(normal(m, i), normal(m, i))), 1.0, 1e-6);
    for (uint32_t i : m.indices) ASSERT_LT(i, n);
    size_t wrong = 0;
    for (size_t t = 0; t < m.triangle_count(); ++t)
        for (size_t k = 0; k < 3; ++k) wrong += dot(face(m, t), normal(m, m.indices[3 * t + k])) <= 0;
    EXPECT_EQ(wrong, 0u) << "corners whose normal disagrees with the winding";
    for (float uv : m.uvs) {
        EXPECT_GE(uv, 0.0f);
        EXPECT_LE(uv, 1.0f);
    }
}

// Closed and consistently oriented: every edge (by position, so seams count as joined) is
// used exactly once in each direction.
void expect_watertight(const Mesh& m) {
    std::map<std::pair<V, V>, int> edges;
    for (size_t t = 0; t < m.triangle_count(); ++t)
        for (size_t k = 0; k < 3; ++k)
            ++edges[{position(m, m.indices[3 * t + k]), position(m, m.indices[3 * t + (k + 1) % 3])}];
    size_t bad = 0;
    for (const auto& [edge, count] : edges) bad += count != 1 || edges.count({edge.second, edge.first}) != 1;
    EXPECT_EQ(bad, 0u);
}

TEST(Shapes, ParseShapeKnowsTheFourNames) {
    Shape s = Shape::Box;
    EXPECT_TRUE(parse_shape("sphere", s) && s == Shape::Sphere);
    EXPECT_TRUE(parse_shape("torus", s) && s == Shape::Torus);
    EXPECT_TRUE(parse_shape("plane", s) && s == Shape::Plane);
    EXPECT_TRUE(parse_shape("box", s) && s == Shape::Box);
    for (const char* bad : {"", "Sphere", "cube", "sphere ", "torus\n"}) EXPECT_FALSE(parse_shape(bad, s)) << bad;
}

TEST(Shapes, SphereHasTheAreaVolumeNormalsAndUvsOfTheUnitSphere) {
    const Mesh m = make_shape(Shape::Sphere);
    expect_well_formed(m);
    expect_watertight(m);
    EXPECT_EQ(m.skipped_degenerate + m.skipped_nonfinite, 0u);
    EXPECT_NEAR(area(m), 4 * kPi, 4 * kPi * 1e-3);
    EXPECT_NEAR(volume(m), 4 * kPi / 3, 4 * kPi / 3 * 1e-3);
    for (uint32_t i = 0; i < m.vertex_count; ++i) {
        EXPECT_NEAR(std::sqrt(dot(position(m, i), position(m, i))), 1.0, 1e-6);
        EXPECT_GT(dot(normal(m, i), position(m, i)), 0.999);
        const float v = m.uvs[2 * i + 1];  // v = 0 at the south pole, 1 at the north
        EXPECT_NEAR(m.positions[3 * i + 1], -std::cos(kPi * v), 1e-6);
    }
    for (int c = 0; c < 3; ++c) {
        EXPECT_FLOAT_EQ(m.bounds_min[c], -1.0f);
        EXPECT_FLOAT_EQ(m.bounds_max[c], 1.0f);
    }
    EXPECT_GE(m.triangle_count(), 256u * 128u);
}

TEST(Shapes, SphereSeamIsAtMinusZAndURunsRightSeenFromOutside) {
    const Mesh m = make_shape(Shape::Sphere);
    size_t seam = 0;
    for (uint32_t i = 0; i < m.vertex_count; ++i) {
        const float u = m.uvs[2 * i], y = m.positions[3 * i + 1];
        if (std::abs(y) > 0.999f) continue;  // poles
        if (u == 0.0f || u == 1.0f) {
            ++seam;
            EXPECT_EQ(m.positions[3 * i], 0.0f);
            EXPECT_LT(m.positions[3 * i + 2], 0.0f);
        }
        if (std::abs(u - 0.25f) < 1e-6f) {  // then -X, +Z, +X
            EXPECT_LT(m.positions[3 * i], 0.0f);
        }
        if (std::abs(u - 0.5f) < 1e-6f) {
            EXPECT_GT(m.positions[3 * i + 2], 0.0f);
        }
        if (std::abs(u - 0.75f) < 1e-6f) {
            EXPECT_GT(m.positions[3 * i], 0.0f);
        }
    }
    EXPECT_GT(seam, 0u);
}

TEST(Shapes, TorusHasTheAreaAndVolumeOfItsRadii) {
    const Mesh m = make_shape(Shape::Torus);
    expect_well_formed(m);
    expect_watertight(m);
    const double R = 1.0, r = 0.35;
    EXPECT_NEAR(area(m), 4 * kPi * kPi * R * r, 4 * kPi * kPi * R * r * 5e-3);
    EXPECT_NEAR(volume(m), 2 * kPi * kPi * R * r * r, 2 * kPi * kPi * R * r * r * 5e-3);
    for (uint32_t i = 0; i < m.vertex_count; ++i) {  // the normal points away from the tube's core
        const V p = position(m, i);
        const double rho = std::hypot(p[0], p[2]);
        const V core{p[0] / rho * R, 0, p[2] / rho * R};
        EXPECT_GT(dot(normal(m, i), sub(p, core)), 0.999 * r);
    }
    EXPECT_NEAR(m.bounds_max[0], R + r, 1e-4);
    EXPECT_NEAR(m.bounds_max[1], r, 1e-4);
}

TEST(Shapes, BoxHas24VerticesAndArea24) {
    const Mesh m = make_shape(Shape::Box);
    expect_well_formed(m);
    expect_watertight(m);
    EXPECT_EQ(m.vertex_count, 24u);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_DOUBLE_EQ(area(m), 24.0);
    EXPECT_DOUBLE_EQ(volume(m), 8.0);
    for (uint32_t i = 0; i < m.vertex_count; ++i) {
        const V n = normal(m, i), p = position(m, i);
        EXPECT_DOUBLE_EQ(dot(n, n), 1.0);
        EXPECT_DOUBLE_EQ(dot(n, p), 1.0);  // on the face the normal names, pointing out
        if (n[1] == 0) {                   // sides: v up +Y
            EXPECT_EQ(m.uvs[2 * i + 1], (p[1] + 1) / 2);
        }
    }
}

TEST(Shapes, PlaneUvsAreExactlyTheDocumentedMapping) {
    const Mesh m = make_shape(Shape::Plane);
    expect_well_formed(m);
    EXPECT_DOUBLE_EQ(area(m), 4.0);
    for (uint32_t i = 0; i < m.vertex_count; ++i) {
        const float x = m.positions[3 * i], y = m.positions[3 * i + 1], z = m.positions[3 * i + 2];
        EXPECT_EQ(y, 0.0f);
        EXPECT_EQ(normal(m, i), (V{0, 1, 0}));
        EXPECT_EQ(m.uvs[2 * i], (x + 1.0f) / 2.0f);
        EXPECT_EQ(m.uvs[2 * i + 1], (1.0f - z) / 2.0f);
    }
    const float lo[3] = {-1, 0, -1}, hi[3] = {1, 0, 1};
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(m.bounds_min[c], lo[c]);
        EXPECT_EQ(m.bounds_max[c], hi[c]);
    }
}

TEST(Shapes, UvsAreNotMirroredSeenFromOutside) {
    // With counter-clockwise winding seen from outside, an unmirrored mapping makes every
    // triangle counter-clockwise in (u, v) too.
    for (Shape s : {Shape::Sphere, Shape::Torus, Shape::Box, Shape::Plane}) {
        const Mesh m = make_shape(s);
        size_t wrong = 0;
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const uint32_t* i = &m.indices[3 * t];
            const double du1 = m.uvs[2 * i[1]] - m.uvs[2 * i[0]], dv1 = m.uvs[2 * i[1] + 1] - m.uvs[2 * i[0] + 1];
            const double du2 = m.uvs[2 * i[2]] - m.uvs[2 * i[0]], dv2 = m.uvs[2 * i[2] + 1] - m.uvs[2 * i[0] + 1];
            wrong += du1 * dv2 - dv1 * du2 <= 0;
        }
        EXPECT_EQ(wrong, 0u) << "shape " << int(s);
    }
}

TEST(Shapes, DetailScalesTheTessellationAndIsClamped) {
    const size_t one = make_shape(Shape::Sphere, 1).triangle_count();
    EXPECT_EQ(one, 2u * 256 * 127);  // quads between the rings, one triangle per segment at each cap
    EXPECT_EQ(make_shape(Shape::Sphere, 2).triangle_count(), 2u * 512 * 255);
    EXPECT_EQ(make_shape(Shape::Sphere, 0).triangle_count(), one);
    EXPECT_EQ(make_shape(Shape::Sphere, -5).triangle_count(), one);
    EXPECT_EQ(make_shape(Shape::Box, 3).triangle_count(), 12u);
    const Mesh fine = make_shape(Shape::Plane, 3);
    expect_well_formed(fine);
    for (uint32_t i = 0; i < fine.vertex_count; ++i) EXPECT_EQ(fine.uvs[2 * i], (fine.positions[3 * i] + 1.0f) / 2.0f);
}

// finish_mesh on hand-made input.
Mesh triangles(std::vector<float> p, std::vector<uint32_t> i) {
    Mesh m;
    m.positions = std::move(p);
    m.indices = std::move(i);
    return m;
}

TEST(FinishMesh, CountsDropsCompactsAndPads) {
    const float nan = std::nanf(""), inf = INFINITY;
    Mesh m = triangles({9, 9, 9, 0, 0, 0, 1, 0, 0, 0, 1, 0, nan, 0, 0, 0, inf, 0, 2, 0, 0},
                       {1, 2, 3, 1, 2, 4, 5, 2, 3, 1, 2, 7, 1, 1, 2, 1, 2, 6});
    std::string error;
    ASSERT_TRUE(finish_mesh(m, error)) << error;
    EXPECT_EQ(m.skipped_nonfinite, 2u);   // the NaN and the infinite vertex
    EXPECT_EQ(m.skipped_degenerate, 3u);  // index 7 out of range, a repeated and a collinear vertex
    ASSERT_EQ(m.vertex_count, 3u);        // vertex 0 (unused) and the bad ones are gone
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(m.positions, (std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0, 0}));
    EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0}));
    EXPECT_TRUE(m.uvs.empty());
    const float lo[3] = {0, 0, 0}, hi[3] = {1, 1, 0};
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(m.bounds_min[c], lo[c]);
        EXPECT_EQ(m.bounds_max[c], hi[c]);
    }
    // A second pass changes nothing.
    const Mesh again = m;
    ASSERT_TRUE(finish_mesh(m, error));
    EXPECT_EQ(m.positions, again.positions);
    EXPECT_EQ(m.normals, again.normals);
    EXPECT_EQ(m.indices, again.indices);
    EXPECT_EQ(m.skipped_degenerate, 3u);
}

TEST(FinishMesh, KeepsGivenNormalsNormalisedAndReplacesBadOnes) {
    Mesh m = triangles({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, {0, 1, 2, 1, 3, 2});
    m.normals = {0, 0, 2, 0, 0, 0, std::nanf(""), 0, 0, 3, 0, 4};
    m.uvs = {0, 0, 1, 0, 0, 1, INFINITY, 1};
    std::string error;
    ASSERT_TRUE(finish_mesh(m, error)) << error;
    EXPECT_EQ(m.normals, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0.6f, 0, 0.8f, 0}));
    EXPECT_EQ(m.uvs, (std::vector<float>{0, 0, 1, 0, 0, 1, 0, 1}));
    Mesh wrong = triangles({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 2, 1});  // clockwise: normal -Z
    wrong.normals = {1, 0, 0, 1, 0, 0};                              // two normals for three vertices: absent
    wrong.uvs = {0, 0, 1};                                           // likewise
    ASSERT_TRUE(finish_mesh(wrong, error)) << error;
    EXPECT_EQ(wrong.normals, (std::vector<float>{0, 0, -1, 0, 0, -1, 0, 0, -1, 0}));
    EXPECT_TRUE(wrong.uvs.empty());
}

TEST(FinishMesh, ZeroAreaIsRelativeToTheTriangleNotTheUnits) {
    // Tiny and huge triangles side by side are all kept; a sliver whose height is far below
    // float precision of its edge is not.
    Mesh m = triangles({0, 0, 0, 1e-20f, 0, 0, 0,    1e-20f, 0, 0, 0, 0, 1e20f, 0, 0, 0, 1e20f, 0,  //
                        0, 0, 5, 1,      0, 5, 0.5f, 1e-9f,  5},
                       {0, 1, 2, 3, 4, 5, 6, 7, 8});
    std::string error;
    ASSERT_TRUE(finish_mesh(m, error)) << error;
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.skipped_degenerate, 1u);
}

TEST(FinishMesh, TwoSidedSheetStillGetsUnitNormals) {
    Mesh m = triangles({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 2, 0, 2, 1});
    std::string error;
    ASSERT_TRUE(finish_mesh(m, error)) << error;
    for (uint32_t i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(normal(m, i)[2]), 1.0, 1e-7);
}

TEST(FinishMesh, FailsWhenNoTriangleIsLeft) {
    std::string error;
    Mesh none = triangles({0, 0, 0}, {});
    EXPECT_FALSE(finish_mesh(none, error));
    EXPECT_EQ(error, "no triangles");
    Mesh bad = triangles({0, 0, 0, 1, 0, 0}, {0, 1, 1, 0, 1, 2});
    EXPECT_FALSE(finish_mesh(bad, error));
    EXPECT_EQ(error, "no usable triangle (0 with a non-finite vertex, 2 degenerate)");
    EXPECT_EQ(bad.triangle_count(), 0u);
}

// load_mesh on files written here.
class LoadMesh : public testing::Test {
  protected:
    std::filesystem::path dir;
    void SetUp() override {
        std::random_device seed;
        dir = std::filesystem::temp_directory_path() /
              ("lrp_mesh_test_" + std::to_string(getpid()) + "_" + std::to_string(seed()));
        std::filesystem::create_directories(dir);
    }
    void TearDown() override {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    std::string write(const std::string& name, const std::string& bytes) {
        const std::string path = (dir / name).string();
        std::ofstream(path, std::ios::binary) << bytes;
        return path;
    }
    // load_mesh, checking that it printed nothing and that an error is one line naming the file.
    bool load(const std::string& path, Mesh& m, std::string& error) {
        testing::internal::CaptureStdout();
        testing::internal::CaptureStderr();
        const bool ok = load_mesh(path, m, error);
        EXPECT_EQ(testing::internal::GetCapturedStdout(), "");
        EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
        if (!ok) {
            EXPECT_EQ(error.find('\n'), std::string::npos) << error;
            EXPECT_EQ(error.find('\r'), std::string::npos) << error;
            EXPECT_EQ(error.rfind("\"" + path + "\": ", 0), 0u) << error;
        }
        return ok;
    }
    std::string fails(const std::string& path) {
        Mesh m;
        std::string error;
        EXPECT_FALSE(load(path, m, error)) << path;
        return error;
    }
};

TEST_F(LoadMesh, ObjQuadWithUvs) {
    const std::string path = write("quad.obj",
                                   "v -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\n"
                                   "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.vertex_count, 4u);  // JoinIdenticalVertices merged the split corners
    ASSERT_TRUE(m.has_uvs());
    EXPECT_DOUBLE_EQ(area(m), 4.0);
    for (uint32_t i = 0; i < 4; ++i) {
        EXPECT_EQ(normal(m, i), (V{0, 1, 0}));
        EXPECT_EQ(m.uvs[2 * i], (m.positions[3 * i] + 1) / 2);
        EXPECT_EQ(m.uvs[2 * i + 1], (1 - m.positions[3 * i + 2]) / 2);
    }
}

// The loader in a child process gives what the in-process one gives, errors included, and a
// crash inside assimp (its Collada reader on a non-numeric array count) as an error.
TEST_F(LoadMesh, IsolatedLoadIsTheSameAndSurvivesACrash) {
    const std::string path = write("iso.obj",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 0\nvt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\n"
                                   "f 1/1 2/2 3/3\nf 4/4 2/2 3/3\nf 1/1 1/1 2/2\n");
    Mesh a, b;
    std::string ea, eb;
    ASSERT_TRUE(load(path, a, ea)) << ea;
    ASSERT_TRUE(load_mesh_isolated(path, b, eb)) << eb;
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.uvs, b.uvs);
    EXPECT_EQ(a.indices, b.indices);
    EXPECT_EQ(a.vertex_count, b.vertex_count);
    EXPECT_EQ(a.skipped_nonfinite, b.skipped_nonfinite);
    EXPECT_EQ(a.skipped_degenerate, b.skipped_degenerate);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.bounds_max[c], b.bounds_max[c]);
    const std::string missing = (dir / "missing.obj").string();
    EXPECT_FALSE(load(missing, a, ea));
    EXPECT_FALSE(load_mesh_isolated(missing, b, eb));
    EXPECT_EQ(ea, eb);
    const std::string dae = write(
        "crash.dae",
        "<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">"
        "<library_geometries><geometry id=\"t\"><mesh><source id=\"p\"><float_array id=\"pa\" count=\"x\">0 0 0 1 0 0 "
        "0 1 0</float_array><technique_common><accessor source=\"#pa\" count=\"3\" stride=\"3\"><param name=\"X\" "
        "type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/></accessor>"
        "</technique_common></source><vertices id=\"v\"><input semantic=\"POSITION\" source=\"#p\"/></vertices>"
        "<triangles count=\"1\"><input semantic=\"VERTEX\" source=\"#v\" offset=\"0\"/><p>0 1 2</p></triangles>"
        "</mesh></geometry></library_geometries><library_visual_scenes><visual_scene id=\"s\"><node id=\"n\">"
        "<instance_geometry url=\"#t\"/></node></visual_scene></library_visual_scenes><scene>"
        "<instance_visual_scene url=\"#s\"/></scene></COLLADA>\n");
    Mesh c;
    std::string ec;
    EXPECT_FALSE(load_mesh_isolated(dae, c, ec));
    EXPECT_EQ(ec.find('\n'), std::string::npos);
    EXPECT_EQ(ec.rfind("\"" + dae + "\": ", 0), 0u) << ec;
    std::printf("[mesh] %s\n", ec.c_str());
}

TEST_F(LoadMesh, ObjDegenerateAndNanTrianglesAreCountedAndDropped) {
    const std::string path = write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 0\nf 1 2 3\nf 1 1 2\nf 4 2 3\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.vertex_count, 3u);
    EXPECT_EQ(m.skipped_degenerate, 1u);
    EXPECT_EQ(m.skipped_nonfinite, 1u);
    EXPECT_FALSE(m.has_uvs());
    EXPECT_EQ(m.bounds_max[0], 1.0f);
}

TEST_F(LoadMesh, ObjWithoutUvsAndWithNormals) {
    const std::string path =
        write("normals.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 2\nvn 0 0 2\nvn 3 0 4\nf 1//1 2//2 3//3\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_FALSE(m.has_uvs());
    EXPECT_DOUBLE_EQ(area(m), 0.5);
    std::vector<V> normals;
    for (uint32_t i = 0; i < 3; ++i) normals.push_back(normal(m, i));
    std::sort(normals.begin(), normals.end());
    EXPECT_EQ(normals, (std::vector<V>{{0, 0, 1}, {0, 0, 1}, {0.6f, 0, 0.8f}}));  // the file's, normalised
}

TEST_F(LoadMesh, PlyWithOtherLineEndsAndBinary) {
    // A header in \r\n or \r lines (both read by assimp) passes the header check.
    std::string binary =
        "ply\r\nformat binary_little_endian 1.0\r\nelement vertex 3\r\nproperty float x\r\n"
        "property float y\r\nproperty float z\r\nelement face 1\r\n"
        "property list uchar int vertex_indices\r\nend_header\n";
    append_binary_triangle(binary);
    const std::string cr =
        "ply\rformat ascii 1.0\relement vertex 3\rproperty float x\rproperty float y\r"
        "property float z\relement face 1\rproperty list uchar int vertex_indices\rend_header\r"
        "0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r";
    for (const std::string& bytes : {binary, cr}) {
        Mesh m;
        std::string error;
        ASSERT_TRUE(load(write("other.ply", bytes), m, error)) << error;
        EXPECT_EQ(m.triangle_count(), 1u);
        EXPECT_DOUBLE_EQ(area(m), 0.5);
    }
}

TEST_F(LoadMesh, AsciiPly) {
    const std::string path = write("tri.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                   "end_header\n0 0 0\n2 0 0\n0 2 0\n3 0 1 2\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_DOUBLE_EQ(area(m), 2.0);
    EXPECT_EQ(normal(m, 0), (V{0, 0, 1}));
}

std::string base64(const std::string& bytes) {
    static const char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        uint32_t word = 0;
        for (size_t k = 0; k < 3; ++k) word = word << 8 | (i + k < bytes.size() ? uint8_t(bytes[i + k]) : 0);
        for (size_t k = 0; k < 4; ++k) out += i + k <= bytes.size() ? digits[word >> (18 - 6 * k) & 63] : '=';
    }
    return out;
}

// A glTF 2 file with one triangle (positions (0,0,0), (1,0,0), (0,1,0), TEXCOORD_0, 16-bit
// indices) in an embedded base64 buffer, drawn by the given nodes.
std::string gltf(const std::string& nodes) {
    const float data[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, /* uv */ 0, 0, 1, 0, 0.25f, 0.25f};
    const uint16_t index[3] = {0, 1, 2};
    std::string buffer(reinterpret_cast<const char*>(data), sizeof data);
    buffer.append(reinterpret_cast<const char*>(index), sizeof index);
    std::string list;
    for (long i = 0; i < std::count(nodes.begin(), nodes.end(), '{'); ++i) list += (i ? ", " : "") + std::to_string(i);
    return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [)" + list + R"(]}], "nodes": [)" + nodes +
           R"(],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2}]}],
  "buffers": [{"byteLength": 66, "uri": "data:application/octet-stream;base64,)" +
           base64(buffer) + R"("}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24},
                  {"buffer": 0, "byteOffset": 60, "byteLength": 6}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
                {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}]})";
}

TEST_F(LoadMesh, GltfWithEmbeddedBufferNodeTransformAndUvs) {
    const std::string path = write("tri.gltf", gltf(R"({"mesh": 0, "translation": [0, 0, 5]})"));
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    ASSERT_EQ(m.triangle_count(), 1u);
    ASSERT_TRUE(m.has_uvs());
    EXPECT_EQ(m.bounds_min[2], 5.0f);
    EXPECT_EQ(m.bounds_max[2], 5.0f);
    EXPECT_EQ(normal(m, 0), (V{0, 0, 1}));
    // assimp turns glTF's top-left UV origin into the bottom-left one: v' = 1 - v.
    std::map<std::pair<float, float>, std::pair<float, float>> uv_at;
    for (uint32_t i = 0; i < 3; ++i)
        uv_at[{m.positions[3 * i], m.positions[3 * i + 1]}] = {m.uvs[2 * i], m.uvs[2 * i + 1]};
    EXPECT_EQ(uv_at[std::make_pair(0.0f, 0.0f)], std::make_pair(0.0f, 1.0f));
    EXPECT_EQ(uv_at[std::make_pair(1.0f, 0.0f)], std::make_pair(1.0f, 1.0f));
    EXPECT_EQ(uv_at[std::make_pair(0.0f, 1.0f)], std::make_pair(0.25f, 0.75f));
}

TEST_F(LoadMesh, GltfInstancesAreEachTransformedAndOverflowIsNonFinite) {
    // The same mesh drawn three times: as is, scaled by 2 along X, and moved to where x = 1
    // overflows float (1e38 * 1 + 3e38): that copy is counted, not kept.
    const std::string path = write("instances.gltf", gltf(R"({"mesh": 0}, {"mesh": 0, "scale": [2, 1, 1]},
        {"mesh": 0, "scale": [1e38, 1, 1], "translation": [3e38, 0, 0]})"));
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_EQ(m.skipped_nonfinite, 1u);
    EXPECT_DOUBLE_EQ(area(m), 0.5 + 1.0);
    EXPECT_EQ(m.bounds_max[0], 2.0f);
}

TEST_F(LoadMesh, TruncatedBinaryPlyDoesNotAbort) {
    // Read past its end, assimp makes polygons of garbage indices and an empty face; with the
    // polygons left out, Triangulate would assert (abort) on the mesh's stale POLYGON flag.
    std::string bytes =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
        "property float y\nproperty float z\nelement face 10\nproperty list uchar int vertex_indices\n"
        "end_header\n";
    append_binary_triangle(bytes);
    Mesh m;
    std::string error;
    if (load(write("truncated.ply", bytes), m, error)) {
        EXPECT_EQ(m.triangle_count(), 1u);
    }
}

TEST_F(LoadMesh, GltfMirroredInstanceKeepsItsFrontFace) {
    // A negative determinant flips the winding (glTF 2.0, 3.7.4): the mirrored triangle still
    // faces +Z. PreTransformVertices would keep the winding, making the face (and the normals
    // computed from it) point to -Z.
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(write("mirror.gltf", gltf(R"({"mesh": 0, "scale": [-1, 1, 1]})")), m, error)) << error;
    expect_well_formed(m);
    ASSERT_EQ(m.triangle_count(), 1u);
    EXPECT_GT(face(m, 0)[2], 0.0);
    EXPECT_EQ(normal(m, 0), (V{0, 0, 1}));
    EXPECT_EQ(m.bounds_min[0], -1.0f);
    // A mesh no node draws is not drawn.
    EXPECT_NE(fails(write("orphan.gltf", gltf(R"({"name": "empty"})"))).find("no triangles"), std::string::npos);
}

TEST_F(LoadMesh, PlyEmptyFaceDoesNotCrash) {
    // A face with no index: assimp's Triangulate asserts (aborts) on it and SortByPType reads
    // out of bounds; sanitise drops it first.
    const std::string path = write("empty_face.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                                   "end_header\n0 0 0\n1 0 0\n0 1 0\n0\n3 0 1 2\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 1u);
}

TEST_F(LoadMesh, PlyBadIndexAndNanAreCountedNotMerged) {
    // assimp's JoinIdenticalVertices would merge the NaN vertex into another one, and index 9
    // would write past its table: both are caught before it runs.
    const std::string path = write("bad.ply",
                                   "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                   "property float z\nelement face 3\nproperty list uchar int vertex_indices\n"
                                   "end_header\n0 0 0\n1 0 0\n0 1 0\nnan 1 0\n3 0 1 2\n3 0 1 9\n3 1 3 0\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(m.vertex_count, 3u);
    EXPECT_EQ(m.skipped_degenerate, 1u);
    EXPECT_EQ(m.skipped_nonfinite, 1u);
    const std::string all_nan = write("nan.ply",
                                      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\nnan 1 0\n3 0 1 2\n");
    EXPECT_NE(fails(all_nan).find("no usable triangle (1 with a non-finite vertex, 0 degenerate)"), std::string::npos);
}

TEST_F(LoadMesh, UvsOnlyIfEveryMeshHasThem) {
    const std::string path = write("mixed.obj",
                                   "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 0 1 1\n"
                                   "vt 0 0\nvt 1 0\nvt 0 1\no a\nf 1/1 2/2 3/3\no b\nf 4 5 6\n");
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(path, m, error)) << error;
    expect_well_formed(m);
    EXPECT_EQ(m.triangle_count(), 2u);
    EXPECT_FALSE(m.has_uvs());
}

TEST_F(LoadMesh, ErrorsAreOneLineAndNameTheFile) {
    EXPECT_NE(fails((dir / "missing.obj").string()).find("no such file"), std::string::npos);
    EXPECT_NE(fails(dir.string()).find("not a regular file"), std::string::npos);
    EXPECT_NE(fails(write("empty.obj", "")).find("empty file"), std::string::npos);
    EXPECT_NE(fails(write("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n")).find("no triangles"), std::string::npos);
    EXPECT_NE(fails(write("points.ply",
                          "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                          "property float y\nproperty float z\nend_header\n0 0 0\n"))
                  .find("no triangles"),
              std::string::npos);
    EXPECT_NE(fails(write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n")).find("no usable triangle"),
              std::string::npos);
    EXPECT_NE(fails(write("notes.txt", "hello\n")).find("not a mesh assimp reads"), std::string::npos);
    fails(write("broken.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [{\"primitives\": [{"));
    fails(write("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n"));
    // Each of these would hang assimp 5.2's PLY reader: caught before it.
    for (const char* header : {"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
                               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_heaxer\n0\n0\n0\n",
                               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\v0\n0\n0\n",
                               "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\r\fend_header\r\n0\n0\n0\n",
                               "\nply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_hxader\n0\n0\n0\n",
                               "pLyv\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_hxader\n0\n0\n0\n",
                               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header",
                               "ply\nformat ascii 1.0\nelement vertex 3000000000\nproperty float x\nend_header\n0\n",
                               "ply\nformat ascii 1.0\nelement vertex 1\fcomment\felement face 99999999999999999999\n"
                               "end_header\n0\n"})
        EXPECT_NE(fails(write("truncated.ply", header)).find("corrupt PLY header"), std::string::npos) << header;
    std::mt19937 random(7);  // its output is the same everywhere
    std::string noise(4096, '\0');
    for (char& c : noise) c = char(random() & 0xff);
    for (const char* name : {"noise.obj", "noise.ply", "noise.gltf", "noise.glb", "noise.fbx", "noise.dae"})
        fails(write(name, noise));
}

// ---- Caps and references (mesh_limits.h): refused before assimp reads, or before it opens

// gltf() with node 0 as the only root (gltf() makes every node a root).
std::string gltf_rooted(const std::string& nodes) {
    std::string text = gltf(nodes);
    const size_t from = text.find(R"("scenes": [{"nodes": [)");
    const size_t to = text.find("]}]", from);
    return text.replace(from, to - from, R"("scenes": [{"nodes": [0)");
}

// n nodes, each but the last listing the next one `links` times; the last holds the mesh.
std::string chain(size_t n, int links) {
    std::string nodes;
    for (size_t i = 0; i + 1 < n; ++i) {
        nodes += R"({"children": [)";
        for (int k = 0; k < links; ++k) nodes += (k ? ", " : "") + std::to_string(i + 1);
        nodes += "]}, ";
    }
    return nodes + R"({"mesh": 0})";
}

TEST(MeshContent, DetectedByTheirBytesNotTheirNames) {
    std::string stl(84, '\0');
    stl[80] = 1;
    stl.append(50, '\0');
    EXPECT_EQ(detect_mesh_content(stl, stl.size()), MeshContent::BinaryStl);  // a zero header
    EXPECT_EQ(detect_mesh_content(stl, stl.size() + 1), MeshContent::Other);
    EXPECT_EQ(detect_mesh_content("ply\nformat", 11), MeshContent::Ply);
    EXPECT_EQ(detect_mesh_content("\nPLY\n", 5), MeshContent::Ply);  // as assimp's line reader
    EXPECT_EQ(detect_mesh_content("glTF\2\0\0\0", 8), MeshContent::Glb);
    EXPECT_EQ(detect_mesh_content("\n  {\"asset\": {}}", 17), MeshContent::Gltf);
    EXPECT_EQ(detect_mesh_content("v 0 0 0\n", 8), MeshContent::Other);
}

TEST_F(LoadMesh, NodeGraphsPastTheCapsAreRefused) {
    // Each node lists the next one twice: 2^22 instances from 23 nodes.
    EXPECT_NE(fails(write("doubling.gltf", gltf_rooted(chain(23, 2)))).find("more than 1048576 instances"),
              std::string::npos);
    EXPECT_NE(fails(write("deep.gltf", gltf_rooted(chain(kMaxNodeDepth + 1, 1)))).find("deeper than 4096 levels"),
              std::string::npos);
    EXPECT_NE(fails(write("cycle.gltf", gltf_rooted(R"({"children": [1]}, {"children": [0], "mesh": 0})")))
                  .find("its own ancestor"),
              std::string::npos);
    // At the caps: read, every instance a triangle. (assimp's reader recurses per level: under
    // the sanitizers its frames are several times larger, so the chain there is shorter.)
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    const size_t deepest = 512;
#else
    const size_t deepest = kMaxNodeDepth;
#endif
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(write("at_depth.gltf", gltf_rooted(chain(deepest, 1))), m, error)) << error;
    EXPECT_EQ(m.triangle_count(), 1u);
    ASSERT_TRUE(load(write("tree.gltf", gltf_rooted(chain(11, 2))), m, error)) << error;
    EXPECT_EQ(m.triangle_count(), 1024u);
}

TEST_F(LoadMesh, ObjObjectsPastTheCapAreRefused) {
    std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\n", same = obj;
    for (uint64_t i = 0; i <= kMaxObjObjects; ++i) obj += "o part" + std::to_string(i) + "\nf 1 2 3\n";
    EXPECT_NE(fails(write("objects.obj", obj)).find("more than 20000 OBJ objects"), std::string::npos);
    for (uint64_t i = 0; i <= kMaxObjObjects; ++i) same += "  o\tsame \r\nf 1 2 3\n";  // one object
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(write("same.obj", same), m, error)) << error;
}

TEST_F(LoadMesh, ReferencesAreRegularFilesInTheMeshsFolder) {
    const std::string tri = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
  "buffers": [{"byteLength": 36, "uri": "URI"}], "bufferViews": [{"buffer": 0, "byteLength": 36}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}]})";
    const auto with_uri = [&](const std::string& uri) {
        std::string text = tri;
        return text.replace(text.find("URI"), 3, uri);
    };
    ASSERT_EQ(mkfifo((dir / "fifo.bin").c_str(), 0600), 0);  // opened, it would block for ever
    std::filesystem::create_symlink("/dev/zero", dir / "zero.bin");
    for (const char* uri : {"fifo.bin", "zero.bin"})
        EXPECT_NE(fails(write("r.gltf", with_uri(uri))).find("which is not a regular file"), std::string::npos) << uri;
    for (const char* uri : {"../outside.bin", "sub/../../outside.bin"})
        EXPECT_NE(fails(write("r.gltf", with_uri(uri))).find("outside the mesh's folder"), std::string::npos) << uri;
    // In the folder or below it: read, and its size told to `opened` (the mesh, then the buffer).
    const float xyz[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::filesystem::create_directories(dir / "sub");
    write("sub/tri.bin", std::string(reinterpret_cast<const char*>(xyz), sizeof xyz));
    const std::string path = write("ok.gltf", with_uri("sub/tri.bin"));
    std::vector<uint64_t> sizes;
    Mesh m;
    std::string error;
    ASSERT_TRUE(load_mesh(path, m, error, [&](uint64_t size) { sizes.push_back(size); })) << error;
    EXPECT_EQ(m.triangle_count(), 1u);
    EXPECT_EQ(sizes, (std::vector<uint64_t>{std::filesystem::file_size(path), 36}));
    // An OBJ's material library that is a FIFO is skipped, as a missing one is.
    ASSERT_EQ(mkfifo((dir / "fifo.mtl").c_str(), 0600), 0);
    ASSERT_TRUE(load(write("m.obj", "mtllib fifo.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), m, error)) << error;
}

TEST_F(LoadMesh, BinaryStlWithAZeroHeader) {
    // Its zero bytes are line ends to assimp's PLY line reader: the PLY header check used to
    // refuse it ("corrupt PLY header").
    std::string stl(80, '\0');
    const uint32_t count = 1;
    const float facet[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    stl.append(reinterpret_cast<const char*>(&count), 4).append(reinterpret_cast<const char*>(facet), sizeof facet);
    stl.append(2, '\0');
    Mesh m;
    std::string error;
    ASSERT_TRUE(load(write("zero.stl", stl), m, error)) << error;
    EXPECT_EQ(m.triangle_count(), 1u);
}

}  // namespace
}  // namespace lrp::trace
