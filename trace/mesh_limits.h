// SPDX-License-Identifier: BSD-3-Clause
// What reading a mesh file may cost and reach (docs/trace.md, "Limits"). assimp trusts its input:
// a few hundred bytes can claim ten million indices, a node graph can list a child twice at every
// level, a glTF buffer can name a FIFO or /etc/passwd. So before assimp reads, the file's content
// is checked against caps (by its bytes, not its name); while it reads, every file it opens must
// be a regular file in the mesh's folder; and the child process that reads (mesh.h,
// load_mesh_isolated) runs under CPU, memory and wall-clock limits that grow with the bytes read.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace Assimp {
class IOSystem;
}

namespace lrp::trace {

// ---- Caps on a file's content (refused with a one-line error before assimp reads)

// Node hierarchy depth: assimp's glTF reader recurses per level and overflows the stack between
// 10,000 and 20,000 levels (measured); real scenes are tens of levels deep.
constexpr uint64_t kMaxNodeDepth = 4096;
// Node instances: nodes reached from the scene's roots, counting a node once per path to it
// (a graph listing each child twice doubles them per level).
constexpr uint64_t kMaxNodeInstances = uint64_t(1) << 20;
// Triangles after instancing: 64 Mi triangles is about 2.3 GB in Embree and our arrays.
constexpr uint64_t kMaxTriangles = uint64_t(1) << 26;
// Distinct OBJ object names (`o NAME`): assimp 5.2's OBJ reader looks each one up in a list of
// the objects so far (quadratic: 20,000 take 1.0 s, 80,000 take 20 s here).
constexpr uint64_t kMaxObjObjects = 20000;

// The mesh formats recognised by their first bytes, for the checks below; assimp picks its
// reader by the extension first, then by content.
enum class MeshContent { Ply, Gltf, Glb, BinaryStl, Other };
MeshContent detect_mesh_content(const std::string& head, uint64_t size);

// Checks `path` (a regular file of `size` bytes) against the caps and the format's own traps
// for assimp: a PLY header without `end_header` or with a count past the file's end (the reader
// loops forever), a glTF node graph too deep, too instanced or cyclic, an OBJ with too many
// objects. False with a one-line `error` (without the file's name) naming what and the cap.
bool check_mesh_content(const std::string& path, uint64_t size, std::string& error);

// ---- The reading process's limits

// For `bytes` of mesh files read so far (the file and the files it references). The memory is
// address space on top of the process's size when the reader starts.
struct ReaderLimits {
    double cpu_seconds = 0;
    uint64_t memory_bytes = 0;
    double wall_seconds = 0;
};
ReaderLimits reader_limits(uint64_t bytes);

// ---- The files assimp may open

// An assimp IOSystem that opens only regular files (following symbolic links) whose path, made
// absolute and normalised, lies in `folder` or below it: a reference cannot climb out with
// `../` or an absolute path, nor open a FIFO or a device. `opened` is called with each opened
// file's size before it is read; `refused` receives the first refusal as a one-line reason.
struct ReferencePolicy {
    std::string folder;
    std::function<void(uint64_t)> opened;
    std::string refused;
};
std::unique_ptr<Assimp::IOSystem> make_guarded_io(ReferencePolicy& policy);

}  // namespace lrp::trace
