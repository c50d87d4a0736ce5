// SPDX-License-Identifier: BSD-3-Clause
// Triangle meshes for `lrpnoise trace` (docs/trace.md): read from a file through assimp, or one of
// the built-in shapes (shapes.h). What the renderer needs and nothing else: positions, unit
// normals, optional UVs, triangles. World space is right-handed with +Y up.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace lrp::trace {

struct Mesh {
    // Per vertex: xyz positions, xyz unit normals (always filled), uv pairs (empty when the mesh
    // has none: `--mapping uv` is refused then). Positions and normals carry one extra zeroed
    // float at the end so that Embree may read the last vertex with a 16-byte load.
    std::vector<float> positions, normals, uvs;
    std::vector<uint32_t> indices;  // 3 per triangle; only triangles that passed the checks below
    size_t vertex_count = 0;
    // Triangles left out, counted: a vertex with a NaN or infinite coordinate, or zero area.
    uint64_t skipped_nonfinite = 0, skipped_degenerate = 0;
    float bounds_min[3] = {0, 0, 0}, bounds_max[3] = {0, 0, 0};  // of the kept triangles' vertices

    size_t triangle_count() const { return indices.size() / 3; }
    bool has_uvs() const { return !uvs.empty(); }
};

// Reads every triangle of every mesh in an OBJ, PLY, glTF 2 (.gltf/.glb), FBX or Collada file,
// node transforms applied. Normals the file lacks are computed (area-weighted). UVs are the
// first UV channel, kept only if every mesh of the file has one. False with a one-line `error`
// naming the file and what is wrong: missing or unreadable, not a mesh format assimp reads,
// corrupt, over a cap of mesh_limits.h, referring to a file it may not open (mesh_limits.h:
// regular files in the mesh's folder), or no usable triangle. Prints nothing. `opened`, when
// set, is told the size of each file assimp opens (the mesh, then what it references) before
// it is read.
bool load_mesh(const std::string& path, Mesh& mesh, std::string& error,
               const std::function<void(uint64_t)>& opened = {});

// load_mesh() in a child process (fork), the mesh sent back through a pipe: a crash, an
// assertion or an abort inside assimp's readers (5.2.5's Collada and DirectX readers segfault on
// some damaged files; its assertions abort) becomes a one-line error naming the file and the
// signal, and the calling process goes on. The child runs under the CPU, memory and wall-clock
// limits of mesh_limits.h (reader_limits of the bytes it has opened), and an error says which
// one it passed. It dies with the caller: killed by the kernel when the caller dies, and killed
// here when SIGINT, SIGTERM, SIGHUP or SIGQUIT arrive while it runs (they are blocked meanwhile,
// then raised again once it is gone, so the caller's handlers see them as usual). For programs
// of our own (the CLI), called before they start threads; a host library would not fork.
bool load_mesh_isolated(const std::string& path, Mesh& mesh, std::string& error);

// A 64-bit digest (FNV-1a over 32-bit words) of everything the renderer takes from the mesh:
// positions, normals, UVs, triangles and the skipped counts. `trace --resume` keeps a frame only
// if it matches, so an edit to the mesh or to a file it references that changes what is read
// (one vertex moved) renders the frames again, and one that does not (a comment) keeps them.
uint64_t mesh_digest(const Mesh& mesh);

// Leaves out triangles with a non-finite vertex or zero area (counting them), drops the
// vertices no triangle uses, computes the bounds, fills missing or non-finite normals from the
// faces and pads the arrays (see Mesh). Used by load_mesh and the built-in shapes; false with
// `error` if no triangle is left.
bool finish_mesh(Mesh& mesh, std::string& error);

}  // namespace lrp::trace
