// SPDX-License-Identifier: BSD-3-Clause
#include "trace/mesh.h"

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
#include <fstream>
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

using Vec = std::array<double, 3>;

Vec sub(const Vec& a, const Vec& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
bool finite(const Vec& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }
Vec at(const std::vector<float>& xyz, size_t i) { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }

// A library's message as one line: each run of blanks, newlines and control bytes becomes one
// space, so nothing is lost (assimp's messages span lines, the useful part is often the last).
std::string collapse(const std::string& text) {
    std::string out;
    for (const char c : text) {
        if (static_cast<unsigned char>(c) > ' ' && c != '\x7f') out += c;
        else if (!out.empty() && out.back() != ' ') out += ' ';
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
            aiVector3D* attributes[] = {m->mNormals, m->mTextureCoords[0], m->mTextureCoords[1], m->mTextureCoords[2],
                                        m->mTextureCoords[3], m->mTextureCoords[4], m->mTextureCoords[5],
                                        m->mTextureCoords[6], m->mTextureCoords[7]};
            for (aiVector3D* a : attributes)
                if (a && !(std::isfinite(a[i].x) && std::isfinite(a[i].y) && std::isfinite(a[i].z))) a[i] = aiVector3D(0, 0, 0);
        }
    }
}

// assimp 5.2's PLY reader loops forever when its header loop never sees an "end_header" line (a
// truncated file), and loops and allocates as many times as an element count says. So the
// header of a file whose first line starts with "ply" is read here the way assimp's line reader does
// (a line ends at \r \n \0 \f; one such byte is consumed; a line starting at a line end is
// skipped up to the next \n): it must have that line, ended, and no element more instances
// than the file has bytes. Only the first MiB is read: no real header is longer.
bool ply_header_ok(const std::string& path, uintmax_t size) {
    std::ifstream in(path, std::ios::binary);
    std::string head(size_t(std::min<uintmax_t>(size, 1u << 20)), '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(size_t(in.gcount()));
    const auto line_end = [](char c) { return c == '\n' || c == '\r' || c == '\0' || c == '\f'; };
    const auto blank = [](char c) { return c == ' ' || c == '\t'; };
    for (size_t pos = 0, number = 0; pos < head.size(); ++number) {
        if (line_end(head[pos])) {
            pos = head.find('\n', pos);
            if (pos == std::string::npos || ++pos == head.size()) return false;
        }
        const size_t begin = pos;
        while (pos < head.size() && !line_end(head[pos])) ++pos;
        if (pos == head.size()) return number == 0;  // never read by assimp: no end_header
        const std::string_view line(head.data() + begin, pos++ - begin);
        const auto token = [&](std::string_view word) {
            return line.substr(0, word.size()) == word && (line.size() == word.size() || blank(line[word.size()]));
        };
        const auto lower = [&](size_t i) { return char(line[i] | 0x20); };  // assimp's magic: "ply", any case
        if (number == 0 && !(line.size() >= 3 && lower(0) == 'p' && lower(1) == 'l' && lower(2) == 'y')) return true;
        if (token("end_header")) return true;
        const size_t at = std::min(line.find_first_not_of(" \t"), line.size());
        if (line.substr(at, 8) == "element " || line.substr(at, 8) == "element\t") {  // "element NAME COUNT"
            size_t i = at + 7;
            while (i < line.size() && blank(line[i])) ++i;
            while (i < line.size() && !blank(line[i])) ++i;
            while (i < line.size() && blank(line[i])) ++i;
            size_t digits = 0;  // assimp reads COUNT's leading digits
            while (i + digits < line.size() && line[i + digits] >= '0' && line[i + digits] <= '9') ++digits;
            if (digits > 15 || (digits && std::stoull(std::string(line.substr(i, digits))) > size)) return false;
        }
    }
    return false;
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
        if (visits > (1u << 24)) throw std::length_error("too many node instances");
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
            if (base + m->mNumVertices >= std::numeric_limits<uint32_t>::max()) throw std::length_error("too many vertices");
            uvs = uvs && m->mTextureCoords[0];
            for (unsigned i = 0; i < m->mNumVertices; ++i) {
                const aiVector3D p = t * m->mVertices[i], q = m->mNormals ? nt * m->mNormals[i] : aiVector3D(0, 0, 0);
                out.positions.insert(out.positions.end(), {p.x, p.y, p.z});
                out.normals.insert(out.normals.end(), {q.x, q.y, q.z});
                if (uvs) out.uvs.insert(out.uvs.end(), {m->mTextureCoords[0][i].x, m->mTextureCoords[0][i].y});
            }
            for (unsigned f = 0; f < m->mNumFaces; ++f) {
                const aiFace& face = m->mFaces[f];
                if (face.mNumIndices != 3 || !face.mIndices) continue;  // points and lines are left out
                for (unsigned c : {0u, flip ? 2u : 1u, flip ? 1u : 2u}) {  // out of range: finish_mesh counts it
                    const unsigned i = face.mIndices[c];
                    out.indices.push_back(i < m->mNumVertices ? uint32_t(base + i) : std::numeric_limits<uint32_t>::max());
                }
            }
        }
    }
    if (!uvs) out.uvs.clear();
}

bool finish(Mesh& mesh, std::string& error) {
    const size_t n = mesh.positions.size() / 3;  // ignores the padding float of an earlier call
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
        const Vec a = at(mesh.positions, tri[0]), b = at(mesh.positions, tri[1]), c = at(mesh.positions, tri[2]);
        if (!finite(a) || !finite(b) || !finite(c)) {
            ++mesh.skipped_nonfinite;
            continue;
        }
        const Vec e1 = sub(b, a), e2 = sub(c, a), e3 = sub(c, b), g = cross(e1, e2);
        const double longest2 = std::max({dot(e1, e1), dot(e2, e2), dot(e3, e3)});
        if (dot(g, g) <= kFlat * kFlat * longest2 * longest2) {
            ++mesh.skipped_degenerate;
            continue;
        }
        kept.insert(kept.end(), tri, tri + 3);
        remap[tri[0]] = remap[tri[1]] = remap[tri[2]] = 0;
    }
    if (kept.empty()) {
        error = mesh.skipped_nonfinite + mesh.skipped_degenerate == 0 ? "no triangles"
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
        const Vec v = at(normals, j);
        computed[j] = !finite(v) || !(dot(v, v) > 0);
    }
    const bool any = std::find(computed.begin(), computed.end(), 1) != computed.end();
    std::vector<Vec> sum(any ? m : 0), largest(any ? m : 0);
    for (size_t t = 0; any && t < kept.size(); t += 3) {
        const Vec a = at(positions, kept[t]);
        const Vec g = cross(sub(at(positions, kept[t + 1]), a), sub(at(positions, kept[t + 2]), a));
        for (size_t k = 0; k < 3; ++k) {
            const uint32_t j = kept[t + k];
            if (!computed[j]) continue;
            for (size_t c = 0; c < 3; ++c) sum[j][c] += g[c];
            if (dot(g, g) > dot(largest[j], largest[j])) largest[j] = g;
        }
    }
    for (size_t j = 0; j < m; ++j) {
        Vec v = at(normals, j);
        if (computed[j]) v = dot(sum[j], sum[j]) > 1e-12 * dot(largest[j], largest[j]) ? sum[j] : largest[j];
        const double length = std::sqrt(dot(v, v));
        for (size_t c = 0; c < 3; ++c) normals[3 * j + c] = static_cast<float>(v[c] / length);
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

bool finish_mesh(Mesh& mesh, std::string& error) {
    try {
        return finish(mesh, error);
    } catch (const std::exception& e) {  // bad_alloc on a huge mesh
        error = collapse(e.what());
        return false;
    }
}

bool load_mesh(const std::string& path, Mesh& mesh, std::string& error) {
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
        if (!file) return error = name + "cannot read (" + collapse(std::generic_category().message(errno)) + ")", false;
        std::fclose(file);
        const uintmax_t size = fs::file_size(path, ec);
        if (size == 0 && !ec) return error = name + "empty file", false;
        if (!ply_header_ok(path, size)) return error = name + "corrupt PLY header (no end_header, or a count past the file's end)", false;

        // Read, sanitise, post-process. Not FindDegenerates, FindInvalidData, GenNormals,
        // GenUVCoords: finish_mesh counts and drops bad triangles and makes the normals.
        Assimp::Importer importer;  // with no DefaultLogger, assimp logs nothing
        const aiScene* scene = importer.ReadFile(path, 0);
        if (!scene) {
            const std::string why = collapse(importer.GetErrorString());
            const std::string ext = fs::path(path).extension().string();
            // assimp also says "no suitable reader" for a broken file of a format it knows.
            const bool unknown = why.find("No suitable reader") != std::string::npos && !importer.IsExtensionSupported(ext);
            return error = name + (unknown ? "not a mesh assimp reads (" : "corrupt or unsupported (") + why + ")", false;
        }
        if (polygons(scene) == 0) return error = name + "no triangles", false;
        Mesh out;
        sanitise(scene, out);
        if (polygons(scene) > 0) {  // else finish_mesh says what was left out
            scene = importer.ApplyPostProcessing(aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
            if (!scene) return error = name + "corrupt or unsupported (" + collapse(importer.GetErrorString()) + ")", false;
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

// ---- The loader in a child process

namespace {

bool write_all(int fd, const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
        const ssize_t n = ::write(fd, p, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return false;
        p += n, size -= size_t(n);
    }
    return true;
}

// The child's message: a header, then the error text or the arrays.
struct Wire {
    uint64_t ok, error_size, vertex_count, positions, normals, uvs, indices, skipped_nonfinite, skipped_degenerate;
    float bounds_min[3], bounds_max[3];
};

template <class T>
bool take(const std::string& buffer, size_t& at, size_t count, std::vector<T>& out) {
    if (count > (buffer.size() - at) / sizeof(T)) return false;
    out.resize(count);
    if (count) std::memcpy(out.data(), buffer.data() + at, count * sizeof(T));
    at += count * sizeof(T);
    return true;
}

}  // namespace

bool load_mesh_isolated(const std::string& path, Mesh& mesh, std::string& error) {
    const std::string name = "\"" + path + "\": ";
    int fds[2];
    if (::pipe(fds) != 0) return error = name + "cannot start the mesh reader (pipe: " + strerror(errno) + ")", false;
    std::fflush(nullptr);  // nothing buffered is written twice
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]), ::close(fds[1]);
        return error = name + "cannot start the mesh reader (fork: " + strerror(errno) + ")", false;
    }
    if (pid == 0) {
        // The child: its own default signal dispositions (the parent's handlers remove the
        // parent's temporary files), load, send, and leave without the parent's exit handlers.
        // A crash ends the child plainly: no sanitizer's report of code that is not ours, no core.
        for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGSEGV, SIGBUS, SIGFPE, SIGILL}) ::signal(sig, SIG_DFL);
        const struct rlimit no_core = {0, 0};
        ::setrlimit(RLIMIT_CORE, &no_core);
        ::close(fds[0]);
        Mesh m;
        std::string e;
        const bool ok = load_mesh(path, m, e);
        Wire w{};
        w.ok = ok, w.error_size = e.size(), w.vertex_count = m.vertex_count;
        w.positions = m.positions.size(), w.normals = m.normals.size(), w.uvs = m.uvs.size();
        w.indices = m.indices.size(), w.skipped_nonfinite = m.skipped_nonfinite;
        w.skipped_degenerate = m.skipped_degenerate;
        std::copy_n(m.bounds_min, 3, w.bounds_min), std::copy_n(m.bounds_max, 3, w.bounds_max);
        const bool sent = write_all(fds[1], &w, sizeof w) && write_all(fds[1], e.data(), e.size()) &&
                          write_all(fds[1], m.positions.data(), m.positions.size() * sizeof(float)) &&
                          write_all(fds[1], m.normals.data(), m.normals.size() * sizeof(float)) &&
                          write_all(fds[1], m.uvs.data(), m.uvs.size() * sizeof(float)) &&
                          write_all(fds[1], m.indices.data(), m.indices.size() * sizeof(uint32_t));
        ::_exit(sent ? 0 : 3);
    }
    ::close(fds[1]);
    std::string buffer;
    char chunk[1 << 16];
    for (;;) {
        const ssize_t n = ::read(fds[0], chunk, sizeof chunk);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        buffer.append(chunk, size_t(n));
    }
    ::close(fds[0]);
    int status = 0;
    while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        const char* what = sig == SIGSEGV ? "SIGSEGV" : sig == SIGABRT ? "SIGABRT" : sig == SIGBUS ? "SIGBUS"
                           : sig == SIGFPE ? "SIGFPE" : sig == SIGKILL ? "SIGKILL" : "a signal";
        return error = name + "the mesh reader (assimp) crashed on it (" + what + ", signal " + std::to_string(sig) +
                       "): the file is damaged or of a kind it misreads",
               false;
    }
    Wire w{};
    size_t at = sizeof w;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || buffer.size() < sizeof w)
        return error = name + "the mesh reader failed on it", false;
    std::memcpy(&w, buffer.data(), sizeof w);
    std::string e;
    if (w.error_size > buffer.size() - at) return error = name + "the mesh reader failed on it", false;
    e.assign(buffer.data() + at, size_t(w.error_size));
    at += size_t(w.error_size);
    if (!w.ok) return error = e, false;
    Mesh m;
    if (!take(buffer, at, size_t(w.positions), m.positions) || !take(buffer, at, size_t(w.normals), m.normals) ||
        !take(buffer, at, size_t(w.uvs), m.uvs) || !take(buffer, at, size_t(w.indices), m.indices) || at != buffer.size())
        return error = name + "the mesh reader failed on it", false;
    m.vertex_count = size_t(w.vertex_count);
    m.skipped_nonfinite = w.skipped_nonfinite, m.skipped_degenerate = w.skipped_degenerate;
    std::copy_n(w.bounds_min, 3, m.bounds_min), std::copy_n(w.bounds_max, 3, m.bounds_max);
    mesh = std::move(m);
    return true;
}

}  // namespace lrp::trace
