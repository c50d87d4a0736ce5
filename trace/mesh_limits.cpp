// SPDX-License-Identifier: BSD-3-Clause
#include "trace/mesh_limits.h"

#include <assimp/DefaultIOSystem.h>
#include <assimp/IOStream.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <vector>

#include <nlohmann/json.hpp>

namespace lrp::trace {
namespace fs = std::filesystem;

// ---- Content detection

MeshContent detect_mesh_content(const std::string& head, uint64_t size) {
    // A binary STL is an 80-byte header (anything, zeros included), a triangle count, and 50
    // bytes per triangle: the size is the test, as in assimp's own STL reader.
    if (size >= 84 && head.size() >= 84) {
        uint32_t count = 0;
        std::memcpy(&count, head.data() + 80, 4);  // little-endian, as x86 and aarch64 are
        if (size == 84 + 50 * uint64_t(count)) return MeshContent::BinaryStl;
    }
    // PLY: assimp's line reader skips a leading line end up to the next \n, then wants "ply" in
    // any case.
    size_t at = 0;
    if (!head.empty() && (head[0] == '\n' || head[0] == '\r' || head[0] == '\0' || head[0] == '\f')) {
        at = head.find('\n');
        at = at == std::string::npos ? head.size() : at + 1;
    }
    const auto lower = [&](size_t i) { return char(head[at + i] | 0x20); };
    if (head.size() >= at + 3 && lower(0) == 'p' && lower(1) == 'l' && lower(2) == 'y') return MeshContent::Ply;
    if (head.compare(0, 4, "glTF") == 0) return MeshContent::Glb;
    const size_t first = head.find_first_not_of(" \t\r\n");
    if (first != std::string::npos && head[first] == '{') return MeshContent::Gltf;
    return MeshContent::Other;
}

namespace {

// ---- PLY

// assimp 5.2's PLY reader loops forever when its header loop never sees an "end_header" line (a
// truncated file), and loops and allocates as many times as an element count says. So the
// header is read here the way assimp's line reader does (a line ends at \r \n \0 \f; one such
// byte is consumed; a line starting at a line end is skipped up to the next \n): it must have
// that line, ended, and no element more instances than the file has bytes. Only the first MiB
// is read: no real header is longer.
bool ply_header_ok(const std::string& head, uint64_t size) {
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

// ---- glTF

// Saturating: counts stop just past the cap.
uint64_t add_capped(uint64_t a, uint64_t b) { return std::min(a + b, kMaxNodeInstances + 1); }

// The node graph from the default scene's roots (or every parentless node when there is no
// scene), walked without recursion: its depth, its instances (a node once per path to it), and
// whether a node is its own ancestor. Malformed parts (a child index out of range, a child that
// is not a number) are left for assimp to report.
bool gltf_nodes_ok(const nlohmann::json& gltf, std::string& error) {
    if (!gltf.is_object() || !gltf.contains("nodes") || !gltf["nodes"].is_array()) return true;
    const nlohmann::json& nodes = gltf["nodes"];
    const size_t n = nodes.size();
    std::vector<std::vector<size_t>> children(n);
    std::vector<char> has_parent(n, 0);
    for (size_t i = 0; i < n; ++i) {
        if (!nodes[i].is_object() || !nodes[i].contains("children") || !nodes[i]["children"].is_array()) continue;
        for (const auto& c : nodes[i]["children"])
            if (c.is_number_unsigned() && c.get<uint64_t>() < n) {
                children[i].push_back(size_t(c.get<uint64_t>()));
                has_parent[children[i].back()] = 1;
            }
    }
    std::vector<size_t> roots;
    if (gltf.contains("scenes") && gltf["scenes"].is_array() && !gltf["scenes"].empty()) {
        size_t s = 0;
        if (gltf.contains("scene") && gltf["scene"].is_number_unsigned()) s = size_t(gltf["scene"].get<uint64_t>());
        if (s >= gltf["scenes"].size()) s = 0;
        const nlohmann::json& scene = gltf["scenes"][s];
        if (scene.is_object() && scene.contains("nodes") && scene["nodes"].is_array())
            for (const auto& r : scene["nodes"])
                if (r.is_number_unsigned() && r.get<uint64_t>() < n) roots.push_back(size_t(r.get<uint64_t>()));
    } else {
        for (size_t i = 0; i < n; ++i)
            if (!has_parent[i]) roots.push_back(i);
    }
    // Post-order walk: height and instances of each node's subtree, memoised.
    enum : char { kNew, kOpen, kDone };
    std::vector<char> state(n, kNew);
    std::vector<uint64_t> height(n, 0), instances(n, 0);
    uint64_t total = 0, deepest = 0;
    for (const size_t root : roots) {
        std::vector<std::pair<size_t, size_t>> stack;  // node, next child
        if (state[root] == kNew) stack.emplace_back(root, 0), state[root] = kOpen;
        while (!stack.empty()) {
            auto& [node, next] = stack.back();
            if (stack.size() > kMaxNodeDepth)
                return error = "node hierarchy deeper than " + std::to_string(kMaxNodeDepth) +
                               " levels (assimp's reader overflows its stack on deep ones)",
                       false;
            if (next < children[node].size()) {
                const size_t c = children[node][next++];
                if (state[c] == kOpen)
                    return error = "node " + std::to_string(c) + " is its own ancestor (a cycle in the node graph)",
                           false;
                if (state[c] == kNew) stack.emplace_back(c, 0), state[c] = kOpen;
                continue;
            }
            uint64_t h = 0, count = 1;
            for (const size_t c : children[node]) h = std::max(h, height[c]), count = add_capped(count, instances[c]);
            height[node] = h + 1, instances[node] = count, state[node] = kDone;
            stack.pop_back();
        }
        total = add_capped(total, instances[root]);
        deepest = std::max(deepest, height[root]);
    }
    if (deepest > kMaxNodeDepth)
        return error = "node hierarchy deeper than " + std::to_string(kMaxNodeDepth) + " levels", false;
    if (total > kMaxNodeInstances)
        return error = "node graph of more than " + std::to_string(kMaxNodeInstances) +
                       " instances (nodes counted once per path from the scene's roots)",
               false;
    return true;
}

bool read_bytes(const std::string& path, uint64_t offset, uint64_t count, std::string& out) {
    std::ifstream in(path, std::ios::binary);
    if (!in.seekg(std::streamoff(offset))) return false;
    out.assign(size_t(count), '\0');
    in.read(out.data(), std::streamsize(count));
    out.resize(size_t(in.gcount()));
    return true;
}

// ---- OBJ

// Distinct names of `o` statements, counted until past the cap. Lines are read as assimp reads
// them: blanks before the keyword are skipped.
bool obj_objects_ok(const std::string& path, std::string& error) {
    std::ifstream in(path, std::ios::binary);
    std::unordered_set<std::string> names;
    std::string line;
    while (std::getline(in, line)) {
        const size_t at = line.find_first_not_of(" \t");
        if (at == std::string::npos || line[at] != 'o' || at + 1 >= line.size() ||
            (line[at + 1] != ' ' && line[at + 1] != '\t'))
            continue;
        const size_t name = line.find_first_not_of(" \t", at + 1);
        if (name == std::string::npos) continue;
        const size_t end = line.find_last_not_of(" \t\r");
        names.insert(line.substr(name, end + 1 - name));
        if (names.size() > kMaxObjObjects)
            return error = "more than " + std::to_string(kMaxObjObjects) +
                           " OBJ objects ('o' names; assimp's OBJ reader is quadratic in them)",
                   false;
    }
    return true;
}

}  // namespace

bool check_mesh_content(const std::string& path, uint64_t size, std::string& error) {
    std::string head;
    if (!read_bytes(path, 0, std::min<uint64_t>(size, 1u << 20), head)) return error = "cannot read", false;
    switch (detect_mesh_content(head, size)) {
        case MeshContent::Ply:
            if (!ply_header_ok(head, size))
                return error = "corrupt PLY header (no end_header, or a count past the file's end)", false;
            return true;
        case MeshContent::Gltf: {
            std::string text;
            if (!read_bytes(path, 0, size, text)) return error = "cannot read", false;
            const nlohmann::json gltf = nlohmann::json::parse(text, nullptr, false);
            return gltf.is_discarded() || gltf_nodes_ok(gltf, error);  // bad JSON: assimp says where
        }
        case MeshContent::Glb: {
            // 12-byte header, then the first chunk: its length, its type "JSON", the text.
            uint32_t length = 0;
            if (head.size() < 20 || head.compare(16, 4, "JSON") != 0) return true;
            std::memcpy(&length, head.data() + 12, 4);
            std::string text;
            if (20 + uint64_t(length) > size || !read_bytes(path, 20, length, text)) return true;
            const nlohmann::json gltf = nlohmann::json::parse(text, nullptr, false);
            return gltf.is_discarded() || gltf_nodes_ok(gltf, error);
        }
        case MeshContent::BinaryStl: return true;
        case MeshContent::Other: return obj_objects_ok(path, error);
    }
    return true;
}

// ---- Limits

ReaderLimits reader_limits(uint64_t bytes) {
    // Measured here (Release): a 66 MB OBJ of 1 M triangles reads in 3.0 s of CPU at 650 MB, a
    // 38 MB binary PLY of 2 M triangles in 1.8 s at 790 MB: about 0.05 s and 20 bytes per byte.
    // The limits leave ten times the time and half again the memory, over a floor that any
    // small file stays far under.
    const double mb = double(bytes) / 1e6;
    ReaderLimits limits;
    limits.cpu_seconds = 5.0 + 0.5 * mb;
    limits.memory_bytes = (uint64_t(1) << 30) + 32 * bytes;
    limits.wall_seconds = 30.0 + 2.0 * limits.cpu_seconds;
    return limits;
}

// ---- The files assimp may open

namespace {

class GuardedIo final : public Assimp::DefaultIOSystem {
  public:
    explicit GuardedIo(ReferencePolicy& policy)
        : policy_(policy), folder_(fs::absolute(fs::path(policy.folder)).lexically_normal()) {}

    bool Exists(const char* file) const override { return allowed(file, false) && DefaultIOSystem::Exists(file); }

    Assimp::IOStream* Open(const char* file, const char* mode) override {
        if (!allowed(file, true)) return nullptr;
        if (!mode || std::strchr(mode, 'w') || std::strchr(mode, 'a') || std::strchr(mode, '+')) {
            refuse(file, "which the reader wanted to write");
            return nullptr;
        }
        std::error_code ec;
        const fs::path p = absolute(file);
        const uintmax_t size = fs::file_size(p, ec);
        if (!ec && counted_.insert(p.string()).second && policy_.opened) policy_.opened(uint64_t(size));
        return DefaultIOSystem::Open(file, mode);
    }

  private:
    static fs::path absolute(const char* file) {
        std::error_code ec;
        fs::path p = fs::absolute(fs::path(file), ec);
        return ec ? fs::path(file) : p.lexically_normal();
    }

    void refuse(const char* file, const std::string& why) const {
        if (policy_.refused.empty()) policy_.refused = "refers to \"" + std::string(file) + "\", " + why;
    }

    // In the folder (lexically: a symbolic link inside it may point elsewhere, as asset
    // libraries use them) and, following links, a regular file.
    bool allowed(const char* file, bool record) const {
        if (!file || !*file) return false;
        const fs::path p = absolute(file);
        const auto [f, q] = std::mismatch(folder_.begin(), folder_.end(), p.begin(), p.end());
        if (f != folder_.end() && !(std::next(f) == folder_.end() && f->empty())) {
            if (record) refuse(file, "outside the mesh's folder \"" + folder_.string() + "\"");
            return false;
        }
        std::error_code ec;
        const fs::file_status st = fs::status(p, ec);
        if (st.type() == fs::file_type::not_found) {
            if (record) refuse(file, "which does not exist");
            return false;
        }
        if (ec || st.type() != fs::file_type::regular) {
            if (record) refuse(file, "which is not a regular file (a FIFO, a device or a folder)");
            return false;
        }
        return true;
    }

    ReferencePolicy& policy_;
    fs::path folder_;
    std::set<std::string> counted_;
};

}  // namespace

std::unique_ptr<Assimp::IOSystem> make_guarded_io(ReferencePolicy& policy) {
    return std::make_unique<GuardedIo>(policy);
}

}  // namespace lrp::trace
