// SPDX-License-Identifier: BSD-3-Clause
#include "src/core/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

namespace lrp {

namespace {

std::string folder_of(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    return slash == 0 ? "/" : path.substr(0, slash);
}

std::string name_of(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string extension_of(const std::string& name) {
    const size_t dot = name.find_last_of('.');
    return (dot == std::string::npos || dot == 0) ? std::string() : name.substr(dot);
}

std::string host_name() {
    char host[HOST_NAME_MAX + 1] = {};
    if (gethostname(host, sizeof host - 1) != 0 || !host[0]) return "host";
    std::string h;
    for (const char* p = host; *p; ++p) h += (*p == '/' || *p == '.') ? '_' : *p;
    return h;
}

// ---- The registry of live temporary files, read by a signal handler: fixed slots of plain
// bytes, each claimed (1), then published (2) once its path is written; the handler reads only
// published slots, so it never sees a path half-written.
constexpr int kSlots = 16;
constexpr size_t kSlotBytes = 4096;
char g_slot_path[kSlots][kSlotBytes];
std::atomic<int> g_slot_state[kSlots];
static_assert(std::atomic<int>::is_always_lock_free, "the registry is read from a signal handler");

int register_pending(const std::string& path) {
    if (path.size() >= kSlotBytes) return -1;
    for (int s = 0; s < kSlots; ++s) {
        int expected = 0;
        if (!g_slot_state[s].compare_exchange_strong(expected, 1)) continue;
        std::memcpy(g_slot_path[s], path.c_str(), path.size() + 1);
        g_slot_state[s].store(2, std::memory_order_release);
        return s;
    }
    return -1;  // more than kSlots at once: still removed by the destructor, not by a handler
}

void unregister_pending(int slot) {
    if (slot >= 0) g_slot_state[slot].store(0, std::memory_order_release);
}

bool process_is_gone(long pid) { return pid > 0 && kill(pid_t(pid), 0) != 0 && errno == ESRCH; }

// Removes `.NAME.tmp.PID.N.HOST.EXT` siblings of `target` whose process no longer runs here.
void remove_stale(const std::string& target) {
    const std::string folder = folder_of(target), name = name_of(target), host = host_name();
    DIR* dir = opendir(folder.c_str());
    if (!dir) return;
    while (const dirent* e = readdir(dir)) {
        const std::string entry = e->d_name;
        if (!is_pending_name(entry, name)) continue;
        // PID.N.HOST between the prefix and the extension.
        const std::string prefix = "." + name + ".tmp.", ext = extension_of(name);
        const std::string middle = entry.substr(prefix.size(), entry.size() - prefix.size() - ext.size());
        const size_t a = middle.find('.'), b = middle.find('.', a + 1);
        if (middle.substr(b + 1) != host) continue;
        if (process_is_gone(std::stol(middle.substr(0, a)))) unlink((folder + "/" + entry).c_str());
    }
    closedir(dir);
}

std::string make_temp_name(const std::string& target) {
    static std::atomic<unsigned> counter{0};
    const std::string folder = folder_of(target), name = name_of(target);
    return (folder == "." && target.find('/') == std::string::npos ? std::string() : folder + "/") + "." + name +
           ".tmp." + std::to_string(getpid()) + "." + std::to_string(counter.fetch_add(1)) + "." + host_name() +
           extension_of(name);
}

}  // namespace

bool is_pending_name(const std::string& entry, const std::string& final_name) {
    const std::string prefix = "." + final_name + ".tmp.", ext = extension_of(final_name);
    if (entry.size() <= prefix.size() + ext.size() || entry.compare(0, prefix.size(), prefix) != 0 ||
        entry.compare(entry.size() - ext.size(), ext.size(), ext) != 0)
        return false;
    const std::string middle = entry.substr(prefix.size(), entry.size() - prefix.size() - ext.size());
    // PID.N.HOST: digits, a dot, digits, a dot, a non-empty host.
    const size_t a = middle.find('.');
    if (a == 0 || a == std::string::npos || a > 9) return false;
    const size_t b = middle.find('.', a + 1);
    if (b == std::string::npos || b == a + 1 || b + 1 >= middle.size()) return false;
    for (size_t i = 0; i < b; ++i)
        if (i != a && (middle[i] < '0' || middle[i] > '9')) return false;
    return true;
}

std::string resolve_output_path(const std::string& path) {
    std::string p = path;
    for (int hops = 0; hops < 40; ++hops) {  // as the kernel's own limit on symlink chains
        struct stat st;
        if (lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
        char buf[PATH_MAX];
        const ssize_t n = readlink(p.c_str(), buf, sizeof buf - 1);
        if (n <= 0) return p;
        const std::string link(buf, size_t(n));
        p = link[0] == '/' ? link : folder_of(p) + "/" + link;
    }
    return p;
}

bool same_target(const std::string& a, const std::string& b) {
    std::error_code ea, eb;
    const auto pa = std::filesystem::weakly_canonical(resolve_output_path(a), ea);
    const auto pb = std::filesystem::weakly_canonical(resolve_output_path(b), eb);
    return !ea && !eb ? pa == pb : a == b;
}

bool check_output_path(const std::string& path, const std::vector<std::string>& inputs, std::string& error) {
    const std::string& shown = path;
    if (path.empty()) return error = "the output path is empty", false;
    if (path.back() == '/') return error = shown + ": names a folder; give a file name", false;
    const std::string target = resolve_output_path(path);
    struct stat st;
    const std::string folder = folder_of(target);
    if (stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        return error = shown + ": folder " + folder + " does not exist", false;
    if (access(folder.c_str(), W_OK) != 0) return error = shown + ": folder " + folder + " is not writable", false;
    if (stat(target.c_str(), &st) == 0) {
        if (S_ISDIR(st.st_mode)) return error = shown + ": is a folder; give a file name", false;
        if (!S_ISREG(st.st_mode))
            return error = shown +
                           ": exists and is not a regular file (a device, FIFO or socket); "
                           "lrpnoise only replaces regular files",
                   false;
        // A file nobody may write (0444) is protected on purpose: the rename would replace it
        // all the same, even for root, so it is refused here (by its mode, not access(), which
        // root passes).
        if ((st.st_mode & 0222) == 0) {
            char mode[8];
            std::snprintf(mode, sizeof mode, "%04o", unsigned(st.st_mode & 07777));
            return error = shown + ": exists and is read-only (mode " + mode + "); lrpnoise does not replace it", false;
        }
        for (const std::string& input : inputs) {
            struct stat in;
            if (stat(input.c_str(), &in) == 0 && in.st_dev == st.st_dev && in.st_ino == st.st_ino)
                return error = shown + ": is the input " + input + "; writing it would destroy it", false;
        }
    }
    return true;
}

PendingFile::PendingFile(std::string final_path)
    : final_(std::move(final_path)), target_(resolve_output_path(final_)), temp_(make_temp_name(target_)) {
    remove_stale(target_);
    slot_ = register_pending(temp_);
}

PendingFile::~PendingFile() { discard(); }

void PendingFile::discard() {
    if (!done_) {
        std::remove(temp_.c_str());
        unregister_pending(slot_);
        slot_ = -1;
        done_ = true;
    }
}

bool PendingFile::commit(std::string& error) {
    if (done_) {
        error = final_ + ": output was already discarded";
        return false;
    }
    struct stat st;
    const bool exists = stat(target_.c_str(), &st) == 0;
    if (exists && !S_ISREG(st.st_mode)) {
        error = final_ + ": exists and is not a regular file; not replaced";
        discard();
        return false;
    }
    if (exists && (st.st_mode & 0222) == 0) {
        error = final_ + ": became read-only while being written; not replaced";
        discard();
        return false;
    }
    // The file replaced keeps its permissions (a group-writable 0664 stays so), as an editor's
    // save does; a new file gets the umask's.
    if (exists) (void)chmod(temp_.c_str(), st.st_mode & 07777);
    if (std::rename(temp_.c_str(), target_.c_str()) != 0) {
        error = final_ + ": cannot move the finished file into place: " + std::strerror(errno);
        discard();
        return false;
    }
    unregister_pending(slot_);
    slot_ = -1;
    done_ = true;
    return true;
}

void remove_pending_files_now() {
    for (int s = 0; s < kSlots; ++s)
        if (g_slot_state[s].load(std::memory_order_acquire) == 2) unlink(g_slot_path[s]);
}

bool write_file_atomic(const std::string& path, const std::string& bytes, std::string& error) {
    PendingFile pending(path);
    {
        std::ofstream out(pending.temp_path(), std::ios::binary | std::ios::trunc);
        if (!out) {
            error = path + ": cannot create file: " + std::strerror(errno);
            return false;
        }
        out.write(bytes.data(), std::streamsize(bytes.size()));
        out.flush();
        if (!out) {
            error = path + ": write failed: " + std::strerror(errno);
            return false;
        }
    }
    return pending.commit(error);
}

}  // namespace lrp
