// SPDX-License-Identifier: BSD-3-Clause
#include "core/atomic_file.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace lrp {

namespace {

std::string make_temp_name(const std::string& final_path) {
    static std::atomic<unsigned> counter{0};
    size_t slash = final_path.find_last_of('/');
    std::string dir = slash == std::string::npos ? std::string() : final_path.substr(0, slash + 1);
    std::string base = slash == std::string::npos ? final_path : final_path.substr(slash + 1);
    size_t dot = base.find_last_of('.');
    std::string ext = (dot == std::string::npos || dot == 0) ? std::string() : base.substr(dot);
    return dir + "." + base + ".tmp" + std::to_string(getpid()) + "-" +
           std::to_string(counter.fetch_add(1)) + ext;
}

}  // namespace

PendingFile::PendingFile(std::string final_path)
    : final_(std::move(final_path)), temp_(make_temp_name(final_)) {}

PendingFile::~PendingFile() { discard(); }

void PendingFile::discard() {
    if (!done_) {
        std::remove(temp_.c_str());
        done_ = true;
    }
}

bool PendingFile::commit(std::string& error) {
    if (done_) {
        error = final_ + ": output was already discarded";
        return false;
    }
    if (std::rename(temp_.c_str(), final_.c_str()) != 0) {
        error = final_ + ": cannot rename the finished file into place: " + std::strerror(errno);
        discard();
        return false;
    }
    done_ = true;
    return true;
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
