// SPDX-License-Identifier: BSD-3-Clause
// load_mesh_isolated: load_mesh() in a child process under limits (mesh.h, mesh_limits.h).
#include "trace/mesh.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <new>
#include <string>
#include <system_error>
#include <vector>

#include <poll.h>
#include <signal.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>
#if defined(__linux__)
#include <sys/prctl.h>
#endif

#include "trace/mesh_limits.h"

// An address-space limit cannot coexist with the sanitizers' shadow memory (terabytes of
// reserved address space): their builds run the reader without it.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define LRP_READER_ADDRESS_LIMIT 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || __has_feature(memory_sanitizer)
#define LRP_READER_ADDRESS_LIMIT 0
#endif
#endif
#ifndef LRP_READER_ADDRESS_LIMIT
#define LRP_READER_ADDRESS_LIMIT 1
#endif

namespace lrp::trace {
namespace {

// ---- What parent and child share

// In memory mapped before the fork: the bytes of mesh files the child has opened. Both derive
// the limits in force from it (reader_limits of the larger of it and the mesh's own size).
struct Shared {
    std::atomic<uint64_t> bytes{0};
};
static_assert(std::atomic<uint64_t>::is_always_lock_free, "the shared counter must be lock-free across processes");

constexpr int kExitSendFailed = 3;
constexpr int kExitMemory = 4;  // operator new failed: the address-space limit
constexpr int kExitOrphan = 5;  // the parent died before the child could ask to die with it

constexpr int kForwarded[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

uint64_t in_force(const Shared* shared, uint64_t mesh_size) { return std::max(shared->bytes.load(), mesh_size); }

// ---- The child

uint64_t g_start_size = 0;  // the child's address space when it started, bytes

uint64_t address_space_now() {
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    unsigned long long pages = 0;
    const bool ok = f && std::fscanf(f, "%llu", &pages) == 1;
    if (f) std::fclose(f);
    return ok ? pages * uint64_t(::sysconf(_SC_PAGESIZE)) : 0;
}

// Raises a soft limit to `value` (never lowers it below what is used, never above the hard one).
void set_soft(int resource, uint64_t value) {
    struct rlimit r = {};
    if (::getrlimit(resource, &r) != 0) return;
    if (r.rlim_max != RLIM_INFINITY && value > r.rlim_max) value = r.rlim_max;
    r.rlim_cur = rlim_t(value);
    ::setrlimit(resource, &r);
}

void apply_limits(uint64_t bytes) {
    const ReaderLimits limits = reader_limits(bytes);
    // SIGXCPU at the soft limit; the hard one is left as it is (it cannot be raised again).
    set_soft(RLIMIT_CPU, uint64_t(std::ceil(limits.cpu_seconds)));
#if LRP_READER_ADDRESS_LIMIT
    if (g_start_size) set_soft(RLIMIT_AS, g_start_size + limits.memory_bytes);
#endif
}

[[noreturn]] void out_of_memory() { ::_exit(kExitMemory); }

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

[[noreturn]] void run_child(const std::string& path, uint64_t mesh_size, Shared* shared, int out, pid_t parent) {
#if defined(__linux__)
    // Dies with the parent (the kernel sends SIGKILL when it ends), unless it is already gone.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
#endif
    if (::getppid() != parent) ::_exit(kExitOrphan);
    // Its own default signal dispositions (the parent's handlers remove the parent's temporary
    // files), unblocked. A crash ends the child plainly: no sanitizer's report of code that is
    // not ours, no core.
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGXCPU}) ::signal(sig, SIG_DFL);
    sigset_t set;
    sigemptyset(&set);
    for (int sig : kForwarded) sigaddset(&set, sig);
    ::sigprocmask(SIG_UNBLOCK, &set, nullptr);
    const struct rlimit no_core = {0, 0};
    ::setrlimit(RLIMIT_CORE, &no_core);

    g_start_size = address_space_now();
    std::set_new_handler(out_of_memory);
    apply_limits(mesh_size);
    const auto opened = [&](uint64_t size) {
        shared->bytes.fetch_add(size);
        apply_limits(in_force(shared, mesh_size));
    };
    Mesh m;
    std::string e;
    const bool ok = load_mesh(path, m, e, opened);
    Wire w{};
    w.ok = ok, w.error_size = e.size(), w.vertex_count = m.vertex_count;
    w.positions = m.positions.size(), w.normals = m.normals.size(), w.uvs = m.uvs.size();
    w.indices = m.indices.size(), w.skipped_nonfinite = m.skipped_nonfinite;
    w.skipped_degenerate = m.skipped_degenerate;
    std::copy_n(m.bounds_min, 3, w.bounds_min), std::copy_n(m.bounds_max, 3, w.bounds_max);
    const bool sent = write_all(out, &w, sizeof w) && write_all(out, e.data(), e.size()) &&
                      write_all(out, m.positions.data(), m.positions.size() * sizeof(float)) &&
                      write_all(out, m.normals.data(), m.normals.size() * sizeof(float)) &&
                      write_all(out, m.uvs.data(), m.uvs.size() * sizeof(float)) &&
                      write_all(out, m.indices.data(), m.indices.size() * sizeof(uint32_t));
    ::_exit(sent ? 0 : kExitSendFailed);
}

// ---- The parent

template <class T>
bool take(const std::string& buffer, size_t& at, size_t count, std::vector<T>& out) {
    if (count > (buffer.size() - at) / sizeof(T)) return false;
    out.resize(count);
    if (count) std::memcpy(out.data(), buffer.data() + at, count * sizeof(T));
    at += count * sizeof(T);
    return true;
}

std::string megabytes(double bytes) {
    char text[32];
    if (bytes < 1e5)
        std::snprintf(text, sizeof text, "%.0f bytes", bytes);
    else
        std::snprintf(text, sizeof text, bytes < 1e7 ? "%.1f MB" : "%.0f MB", bytes / 1e6);
    return text;
}

std::string seconds(double s) {
    char text[32];
    std::snprintf(text, sizeof text, "%.0f s", s);
    return text;
}

// The figures behind a limit, for its message.
std::string of_files(uint64_t bytes) {
    return "for " + megabytes(double(bytes)) + " of mesh files; docs/trace.md, \"Limits\"";
}

// How the child ended, as the error's text; empty when it sent a mesh or an error of its own.
std::string ending(int status, double cpu_used, bool timed_out, uint64_t bytes) {
    const ReaderLimits limits = reader_limits(bytes);
    if (timed_out)
        return "the mesh reader took longer than its wall-clock limit (" + seconds(limits.wall_seconds) + " " +
               of_files(bytes) + ") and was stopped";
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        if (sig == SIGXCPU || (sig == SIGKILL && cpu_used + 0.5 >= limits.cpu_seconds))
            return "the mesh reader passed its CPU-time limit (" + seconds(limits.cpu_seconds) + " " + of_files(bytes) +
                   ") and was stopped";
        const char* what = sig == SIGSEGV   ? "SIGSEGV"
                           : sig == SIGABRT ? "SIGABRT"
                           : sig == SIGBUS  ? "SIGBUS"
                           : sig == SIGFPE  ? "SIGFPE"
                           : sig == SIGKILL ? "SIGKILL"
                                            : "a signal";
        return "the mesh reader (assimp) crashed on it (" + std::string(what) + ", signal " + std::to_string(sig) +
               "): the file is damaged or of a kind it misreads";
    }
    if (WIFEXITED(status) && WEXITSTATUS(status) == kExitMemory)
        return "the mesh reader passed its memory limit (" + megabytes(double(limits.memory_bytes)) +
               " of address space " + of_files(bytes) + ") and was stopped";
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return "the mesh reader failed on it";
    return "";
}

}  // namespace

bool load_mesh_isolated(const std::string& path, Mesh& mesh, std::string& error) {
    const std::string name = "\"" + path + "\": ";
    std::error_code ec;
    const uint64_t mesh_size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
    void* memory = ::mmap(nullptr, sizeof(Shared), PROT_READ | PROT_WRITE, MAP_SHARED | MAP_ANONYMOUS, -1, 0);
    if (memory == MAP_FAILED)
        return error = name + "cannot start the mesh reader (mmap: " + strerror(errno) + ")", false;
    Shared* shared = new (memory) Shared;
    int fds[2];
    if (::pipe(fds) != 0) {
        ::munmap(memory, sizeof(Shared));
        return error = name + "cannot start the mesh reader (pipe: " + strerror(errno) + ")", false;
    }
    // The forwarded signals wait while the child runs: one arriving is read from a signalfd, the
    // child killed and reaped, and the signal raised again once the mask is restored.
    sigset_t forwarded, old_mask;
    sigemptyset(&forwarded);
    for (int sig : kForwarded) sigaddset(&forwarded, sig);
    ::sigprocmask(SIG_BLOCK, &forwarded, &old_mask);
    const auto finish = [&] {
        ::munmap(memory, sizeof(Shared));
        ::sigprocmask(SIG_SETMASK, &old_mask, nullptr);
    };
    std::fflush(nullptr);  // nothing buffered is written twice
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
        ::close(fds[0]), ::close(fds[1]);
        finish();
        return error = name + "cannot start the mesh reader (fork: " + strerror(errno) + ")", false;
    }
    if (pid == 0) {
        ::close(fds[0]);
        run_child(path, mesh_size, shared, fds[1], parent);
    }
    ::close(fds[1]);
    const int signals = ::signalfd(-1, &forwarded, SFD_CLOEXEC | SFD_NONBLOCK);

    // Read until the child closes its end, a signal comes, or the wall clock runs out.
    const auto start = std::chrono::steady_clock::now();
    std::string buffer;
    std::vector<char> chunk(1 << 16);
    bool timed_out = false;
    int interrupted_by = 0;
    for (;;) {
        const double wall = reader_limits(in_force(shared, mesh_size)).wall_seconds;
        const double left = wall - std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (left <= 0) {
            timed_out = true;
            ::kill(pid, SIGKILL);
            break;
        }
        struct pollfd watch[2] = {{fds[0], POLLIN, 0}, {signals, POLLIN, 0}};
        const int ready = ::poll(watch, signals >= 0 ? 2 : 1, int(std::min(left, 1.0) * 1000) + 1);
        if (ready < 0 && errno != EINTR) break;
        if (ready <= 0) continue;
        if (signals >= 0 && (watch[1].revents & POLLIN)) {
            struct signalfd_siginfo info = {};
            if (::read(signals, &info, sizeof info) == ssize_t(sizeof info)) {
                interrupted_by = int(info.ssi_signo);
                ::kill(pid, SIGKILL);
                break;
            }
        }
        if (watch[0].revents & (POLLIN | POLLHUP | POLLERR)) {
            const ssize_t n = ::read(fds[0], chunk.data(), chunk.size());
            if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
            if (n <= 0) break;
            buffer.append(chunk.data(), size_t(n));
        }
    }
    ::close(fds[0]);
    if (signals >= 0) ::close(signals);
    int status = 0;
    struct rusage usage = {};
    while (::wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
    }
    const double cpu_used = double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                            1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
    const uint64_t bytes = in_force(shared, mesh_size);
    finish();
    if (interrupted_by) {
        ::raise(interrupted_by);  // the caller's handler runs now, unblocked; if it returns:
        return error = name + "interrupted while reading the mesh", false;
    }
    const std::string why = ending(status, cpu_used, timed_out, bytes);
    if (!why.empty()) return error = name + why, false;

    Wire w{};
    size_t at = sizeof w;
    if (buffer.size() < sizeof w) return error = name + "the mesh reader failed on it", false;
    std::memcpy(&w, buffer.data(), sizeof w);
    std::string e;
    if (w.error_size > buffer.size() - at) return error = name + "the mesh reader failed on it", false;
    e.assign(buffer.data() + at, size_t(w.error_size));
    at += size_t(w.error_size);
    if (!w.ok) return error = e, false;
    Mesh m;
    if (!take(buffer, at, size_t(w.positions), m.positions) || !take(buffer, at, size_t(w.normals), m.normals) ||
        !take(buffer, at, size_t(w.uvs), m.uvs) || !take(buffer, at, size_t(w.indices), m.indices) ||
        at != buffer.size())
        return error = name + "the mesh reader failed on it", false;
    m.vertex_count = size_t(w.vertex_count);
    m.skipped_nonfinite = w.skipped_nonfinite, m.skipped_degenerate = w.skipped_degenerate;
    std::copy_n(w.bounds_min, 3, m.bounds_min), std::copy_n(w.bounds_max, 3, m.bounds_max);
    mesh = std::move(m);
    return true;
}

}  // namespace lrp::trace
