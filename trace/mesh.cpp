// SPDX-License-Identifier: BSD-3-Clause
#include "trace/mesh.h"

#include "src/core/hash.h"
#include "trace/mesh_limits.h"
#include "trace/vec3.h"

#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <filesystem>
#include <functional>
#include <limits>
#include <string_view>
#include <system_error>
#include <utility>

#include <signal.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace lrp::trace {
namespace {

V3 at(const std::vector<float>& xyz, size_t i) { return v3(&xyz[3 * i]); }

// A library's message as one line: each run of blanks, newlines and control bytes becomes one
// space, so nothing is lost (assimp's messages span lines, the useful part is often the last).
std::string collapse(const std::string& text) {
    std::string out;
    for (const char c : text) {
        if (static_cast<unsigned char>(c) > ' ' && c != '\x7f')
            out += c;
        else if (!out.empty() && out.back() != ' ')
            out += ' ';
    }
    while (!out.empty() && out.back() == ' ') out.pop_back();
    return out.empty() ? "unknown error" : out;
}

// assimp's post-processing trusts its input, and Debian builds assimp with its assertions on (an
// assertion aborts the program). JoinIdenticalVertices marks the used vertices by face index
// with no range check, and takes a NaN difference for "equal", merging a NaN vertex into an
// unrelated one; SortByPType indexes by a face's size - 1 (a truncated binary PLY has empty
// faces); Triangulate asserts on a POLYGON flag with no polygon. So here: faces with an index out
// of range (counted as degenerate) or a non-finite vertex are counted and made points (left out
// later, with the file's own points), empty faces dropped, the primitive flags recomputed, and
// non-finite positions, normals and UVs made finite.
void sanitise(const aiScene* scene, Mesh& out) {
    static const unsigned kinds[] = {0, aiPrimitiveType_POINT, aiPrimitiveType_LINE, aiPrimitiveType_TRIANGLE};
    for (unsigned k = 0; k < scene->mNumMeshes && scene->mMeshes; ++k) {
        aiMesh* m = scene->mMeshes[k];  // the importer's, writable: const is shallow in aiScene
        if (!m) continue;
        if (!m->mFaces || !m->mVertices || m->mNumVertices == 0) m->mNumFaces = 0;
        std::vector<char> bad(m->mNumVertices);
        aiVector3D finite_vertex(0, 0, 0);  // keeps the bounding box, and assimp's epsilons
        for (unsigned i = m->mNumFaces ? m->mNumVertices : 0; i-- > 0;) {
            const aiVector3D& p = m->mVertices[i];
            bad[i] = !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
            if (!bad[i]) finite_vertex = p;
        }
        unsigned kept = 0;
        m->mPrimitiveTypes = 0;
        for (unsigned f = 0; f < m->mNumFaces; ++f) {
            aiFace& face = m->mFaces[f];
            if (face.mNumIndices == 0 || !face.mIndices) continue;
            bool outside = false, nonfinite = false;
            for (unsigned c = 0; c < face.mNumIndices; ++c) {
                outside = outside || face.mIndices[c] >= m->mNumVertices;
                nonfinite = nonfinite || (!outside && bad[face.mIndices[c]]);
            }
            if (outside || nonfinite) {
                if (face.mNumIndices >= 3) ++(outside ? out.skipped_degenerate : out.skipped_nonfinite);
                face.mNumIndices = 1, face.mIndices[0] = 0;
            }
            m->mPrimitiveTypes |= face.mNumIndices < 4 ? kinds[face.mNumIndices] : unsigned(aiPrimitiveType_POLYGON);
            std::swap(face.mNumIndices, m->mFaces[kept].mNumIndices);  // the dropped ones move to the end,
            std::swap(face.mIndices, m->mFaces[kept].mIndices);        // freed there with the array
            ++kept;
        }
        m->mNumFaces = kept;
        if (!m->mPrimitiveTypes) m->mPrimitiveTypes = aiPrimitiveType_POINT;  // no face: SortByPType refuses type 0
        for (unsigned i = 0; i < m->mNumVertices && m->mVertices; ++i) {
            if (bad[i]) m->mVertices[i] = finite_vertex;
            aiVector3D* attributes[] = {m->mNormals,          m->mTextureCoords[0], m->mTextureCoords[1],
                                        m->mTextureCoords[2], m->mTextureCoords[3], m->mTextureCoords[4],
                                        m->mTextureCoords[5], m->mTextureCoords[6], m->mTextureCoords[7]};
            for (aiVector3D* a : attributes)
                if (a && !(std::isfinite(a[i].x) && std::isfinite(a[i].y) && std::isfinite(a[i].z)))
                    a[i] = aiVector3D(0, 0, 0);
        }
    }
}

// Faces of three or more vertices in the scene.
size_t polygons(const aiScene* scene) {
    size_t count = 0;
    for (unsigned k = 0; k < scene->mNumMeshes && scene->mMeshes; ++k)
        for (unsigned f = 0; scene->mMeshes[k] && scene->mMeshes[k]->mFaces && f < scene->mMeshes[k]->mNumFaces; ++f)
            count += scene->mMeshes[k]->mFaces[f].mNumIndices >= 3;
    return count;
}

// Node transforms, applied here rather than by PreTransformVertices, which keeps the winding of a
// mirrored instance (negative determinant) where glTF, FBX and Collada mean it flipped: its
// normals made from the faces would point inward. Positions by the node's matrix, normals by its
// inverse transpose, every reference of a mesh an instance; UVs kept only if every mesh has a
// first channel. A mesh without normals gets zeros, which finish_mesh replaces by face normals.
void add_instances(const aiScene* scene, Mesh& out) {
    bool uvs = true;
    std::vector<std::pair<const aiNode*, aiMatrix4x4>> stack{{scene->mRootNode, aiMatrix4x4()}};
    for (size_t visits = 0; !stack.empty(); ++visits) {
        if (visits > kMaxNodeInstances)
            throw std::length_error("node graph of more than " + std::to_string(kMaxNodeInstances) + " instances");
        const auto [node, parent] = stack.back();
        stack.pop_back();
        if (!node) continue;
        const aiMatrix4x4 t = parent * node->mTransformation;
        const aiMatrix3x3 nt = aiMatrix3x3(t).Inverse().Transpose();
        const bool flip = aiMatrix3x3(t).Determinant() < 0;
        for (unsigned c = 0; c < node->mNumChildren && node->mChildren; ++c) stack.emplace_back(node->mChildren[c], t);
        for (unsigned r = 0; r < node->mNumMeshes && node->mMeshes; ++r) {
            const aiMesh* m = node->mMeshes[r] < scene->mNumMeshes ? scene->mMeshes[node->mMeshes[r]] : nullptr;
            if (!m || !m->mVertices || !m->mFaces || !(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
            const size_t base = out.positions.size() / 3;
            if (base + m->mNumVertices >= std::numeric_limits<uint32_t>::max())
                throw std::length_error("too many vertices");
            if (out.indices.size() / 3 + m->mNumFaces > kMaxTriangles)
                throw std::length_error("more than " + std::to_string(kMaxTriangles) + " triangles after instancing");
            uvs = uvs && m->mTextureCoords[0];
            for (unsigned i = 0; i < m->mNumVertices; ++i) {
                const aiVector3D p = t * m->mVertices[i], q = m->mNormals ? nt * m->mNormals[i] : aiVector3D(0, 0, 0);
                out.positions.insert(out.positions.end(), {p.x, p.y, p.z});
                out.normals.insert(out.normals.end(), {q.x, q.y, q.z});
                if (uvs) out.uvs.insert(out.uvs.end(), {m->mTextureCoords[0][i].x, m->mTextureCoords[0][i].y});
            }
            for (unsigned f = 0; f < m->mNumFaces; ++f) {
                const aiFace& face = m->mFaces[f];
                if (face.mNumIndices != 3 || !face.mIndices) continue;     // points and lines are left out
                for (unsigned c : {0u, flip ? 2u : 1u, flip ? 1u : 2u}) {  // out of range: finish_mesh counts it
                    const unsigned i = face.mIndices[c];
                    out.indices.push_back(i < m->mNumVertices ? uint32_t(base + i)
                                                              : std::numeric_limits<uint32_t>::max());
                }
            }
        }
    }
    if (!uvs) out.uvs.clear();
}

bool finish(Mesh& mesh, std::string& error) {
    const size_t n = mesh.positions.size() / 3;             // ignores the padding float of an earlier call
    const bool has_normals = mesh.normals.size() / 3 == n;  // any other size: absent
    const bool has_uvs = mesh.uvs.size() == 2 * n;
    const size_t given = mesh.indices.size() / 3;  // a trailing partial triple is ignored

    // Triangle checks, in double from the float input. "Zero area" is judged against the
    // triangle's own longest edge: it is flat when its height is under 2^-24 (float's relative
    // precision) of that edge, i.e. its vertices are on a line to within float rounding and
    // Embree's float geometric normal would be noise. Relative to the triangle, not to the
    // mesh's bounding box, the test is unit-free, keeps the small triangles of a large scene and
    // does not keep slivers because some vertex is far away. Repeated vertices give exactly 0,
    // collinear ones about 1e-16 (double rounding): both fall well under it.
    constexpr double kFlat = 0x1p-24;
    std::vector<uint32_t> kept;
    kept.reserve(3 * given);
    constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
    std::vector<uint32_t> remap(n, kUnused);  // then the new index of each used vertex
    for (size_t t = 0; t < given; ++t) {
        const uint32_t* tri = &mesh.indices[3 * t];
        if (tri[0] >= n || tri[1] >= n || tri[2] >= n) {  // no triangle at all
            ++mesh.skipped_degenerate;
            continue;
        }
        const V3 a = at(mesh.positions, tri[0]), b = at(mesh.positions, tri[1]), c = at(mesh.positions, tri[2]);
        if (!finite(a) || !finite(b) || !finite(c)) {
            ++mesh.skipped_nonfinite;
            continue;
        }
        const V3 e1 = b - a, e2 = c - a, e3 = c - b, g = cross(e1, e2);
        const double longest2 = std::max({dot(e1, e1), dot(e2, e2), dot(e3, e3)});
        if (dot(g, g) <= kFlat * kFlat * longest2 * longest2) {
            ++mesh.skipped_degenerate;
            continue;
        }
        kept.insert(kept.end(), tri, tri + 3);
        remap[tri[0]] = remap[tri[1]] = remap[tri[2]] = 0;
    }
    if (kept.empty()) {
        error = mesh.skipped_nonfinite + mesh.skipped_degenerate == 0
                    ? "no triangles"
                    : "no usable triangle (" + std::to_string(mesh.skipped_nonfinite) + " with a non-finite vertex, " +
                          std::to_string(mesh.skipped_degenerate) + " degenerate)";
        mesh.positions.clear(), mesh.normals.clear(), mesh.uvs.clear(), mesh.indices.clear();
        mesh.vertex_count = 0;
        return false;
    }

    // Compaction, in the vertices' order; the arrays get their padding float here.
    size_t m = 0;
    for (uint32_t& r : remap)
        if (r != kUnused) r = static_cast<uint32_t>(m++);
    std::vector<float> positions(3 * m + 1, 0.0f), normals(3 * m + 1, 0.0f), uvs(has_uvs ? 2 * m : 0);
    for (size_t i = 0; i < n; ++i) {
        const uint32_t j = remap[i];
        if (j == kUnused) continue;
        std::copy_n(&mesh.positions[3 * i], 3, &positions[3 * j]);
        if (has_normals) std::copy_n(&mesh.normals[3 * i], 3, &normals[3 * j]);
        for (size_t c = 0; has_uvs && c < 2; ++c)  // a NaN UV would poison every lookup: 0 instead
            uvs[2 * j + c] = std::isfinite(mesh.uvs[2 * i + c]) ? mesh.uvs[2 * i + c] : 0.0f;
    }
    for (uint32_t& i : kept) i = remap[i];

    // Given normals are normalised. Missing, zero or non-finite ones are the area-weighted sum of
    // the faces' normals, or the largest face's where that sum cancels out (a two-sided sheet);
    // every kept vertex has a face of non-zero area.
    std::vector<char> computed(m, 1);
    for (size_t j = 0; j < m && has_normals; ++j) {
        const V3 v = at(normals, j);
        computed[j] = !finite(v) || !(dot(v, v) > 0);
    }
    const bool any = std::find(computed.begin(), computed.end(), 1) != computed.end();
    std::vector<V3> sum(any ? m : 0), largest(any ? m : 0);
    for (size_t t = 0; any && t < kept.size(); t += 3) {
        const V3 a = at(positions, kept[t]);
        const V3 g = cross(at(positions, kept[t + 1]) - a, at(positions, kept[t + 2]) - a);
        for (size_t k = 0; k < 3; ++k) {
            const uint32_t j = kept[t + k];
            if (!computed[j]) continue;
            sum[j] = sum[j] + g;
            if (dot(g, g) > dot(largest[j], largest[j])) largest[j] = g;
        }
    }
    for (size_t j = 0; j < m; ++j) {
        V3 v = at(normals, j);
        if (computed[j]) v = dot(sum[j], sum[j]) > 1e-12 * dot(largest[j], largest[j]) ? sum[j] : largest[j];
        const double length = std::sqrt(dot(v, v));
        const V3 unit = v / length;
        normals[3 * j] = float(unit.x), normals[3 * j + 1] = float(unit.y), normals[3 * j + 2] = float(unit.z);
    }

    // Bounds of what is left.
    for (size_t c = 0; c < 3; ++c) mesh.bounds_min[c] = mesh.bounds_max[c] = positions[c];
    for (size_t j = 1; j < m; ++j)
        for (size_t c = 0; c < 3; ++c) {
            mesh.bounds_min[c] = std::min(mesh.bounds_min[c], positions[3 * j + c]);
            mesh.bounds_max[c] = std::max(mesh.bounds_max[c], positions[3 * j + c]);
        }

    mesh.positions = std::move(positions);
    mesh.normals = std::move(normals);
    mesh.uvs = std::move(uvs);
    mesh.indices = std::move(kept);
    mesh.vertex_count = m;
    return true;
}

}  // namespace

uint64_t mesh_digest(const Mesh& mesh) {
    uint64_t h = kDigestBasis;
    const auto word = [&](uint32_t w) { h = digest_word(h, w); };
    const auto floats = [&](const std::vector<float>& v) {
        word(uint32_t(v.size()));
        for (const float f : v) {
            uint32_t w;
            std::memcpy(&w, &f, 4);
            word(w);
        }
    };
    floats(mesh.positions), floats(mesh.normals), floats(mesh.uvs);
    word(uint32_t(mesh.indices.size()));
    for (const uint32_t i : mesh.indices) word(i);
    for (const uint64_t n : {mesh.skipped_nonfinite, mesh.skipped_degenerate})
        word(uint32_t(n)), word(uint32_t(n >> 32));
    return h;
}

bool finish_mesh(Mesh& mesh, std::string& error) {
    try {
        return finish(mesh, error);
    } catch (const std::exception& e) {  // bad_alloc on a huge mesh
        error = collapse(e.what());
        return false;
    }
}

bool load_mesh(const std::string& path, Mesh& mesh, std::string& error, const std::function<void(uint64_t)>& opened) {
    const std::string name = "\"" + path + "\": ";
    try {
        // Our own checks first: assimp's messages for these are vague ("Unable to open file"), and
        // a FIFO or a directory must not reach it.
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::file_status status = fs::status(path, ec);
        if (status.type() == fs::file_type::not_found) return error = name + "no such file", false;
        if (ec) return error = name + "cannot read (" + collapse(ec.message()) + ")", false;
        if (!fs::is_regular_file(status)) return error = name + "not a regular file", false;
        std::FILE* file = std::fopen(path.c_str(), "rb");
        if (!file)
            return error = name + "cannot read (" + collapse(std::generic_category().message(errno)) + ")", false;
        std::fclose(file);
        const uintmax_t size = fs::file_size(path, ec);
        if (size == 0 && !ec) return error = name + "empty file", false;
        if (ec) return error = name + "cannot read (" + collapse(ec.message()) + ")", false;
        if (!check_mesh_content(path, size, error)) return error = name + error, false;

        // Read, sanitise, post-process. Not FindDegenerates, FindInvalidData, GenNormals,
        // GenUVCoords: finish_mesh counts and drops bad triangles and makes the normals. Every
        // file assimp opens goes through the guard (mesh_limits.h): the mesh's folder, regular
        // files, and each one's size told to `opened` (the reader's limits grow with it).
        Assimp::Importer importer;  // with no DefaultLogger, assimp logs nothing
        ReferencePolicy policy;
        policy.folder = fs::absolute(fs::path(path)).parent_path().string();
        policy.opened = opened;
        importer.SetIOHandler(make_guarded_io(policy).release());  // the importer owns it
        const aiScene* scene = importer.ReadFile(path, 0);
        if (!scene && !policy.refused.empty()) return error = name + policy.refused, false;
        if (!scene) {
            const std::string why = collapse(importer.GetErrorString());
            const std::string ext = fs::path(path).extension().string();
            // assimp also says "no suitable reader" for a broken file of a format it knows.
            const bool unknown =
                why.find("No suitable reader") != std::string::npos && !importer.IsExtensionSupported(ext);
            return error = name + (unknown ? "not a mesh assimp reads (" : "corrupt or unsupported (") + why + ")",
                   false;
        }
        if (polygons(scene) == 0) return error = name + "no triangles", false;
        Mesh out;
        sanitise(scene, out);
        if (polygons(scene) > 0) {  // else finish_mesh says what was left out
            scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                 aiProcess_SortByPType);
            if (!scene)
                return error = name + "corrupt or unsupported (" + collapse(importer.GetErrorString()) + ")", false;
            add_instances(scene, out);
        }
        if (!finish_mesh(out, error)) return error = name + error, false;
        mesh = std::move(out);
        return true;
    } catch (const std::exception& e) {
        error = name + collapse(e.what());
    } catch (...) {
        error = name + "unknown error";
    }
    return false;
}

}  // namespace lrp::trace
