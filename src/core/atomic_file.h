// SPDX-License-Identifier: BSD-3-Clause
// Write-then-rename: an output path holds either nothing new or a complete file, never a partial
// one, whatever fails or interrupts the writer; and what it names is never destroyed by mistake
// (docs/model-format.md, "Writing files").
#pragma once

#include <string>
#include <vector>

namespace lrp {

// Checks, before any work, that `path` may be written: its folder exists; it is not a folder;
// if it exists it is a regular file (a device, FIFO or socket is refused, never replaced: a
// renderer's output is a file) and it is none of `inputs` (the same file also through links).
// A symlink is written through to its target. False and `error` ("PATH: reason", PATH as given).
bool check_output_path(const std::string& path, const std::vector<std::string>& inputs, std::string& error);

// The file `path` stands for: symlinks followed to their final target (which may not exist yet).
std::string resolve_output_path(const std::string& path);
// True if two output paths would write the same file (after symlinks, `.` and `..`).
bool same_target(const std::string& a, const std::string& b);

// A temporary sibling of the final path's target (same folder, so the rename is atomic, and same
// extension, so format-by-extension writers such as OpenImageIO pick the right format), named
// `.NAME.tmp.PID.N.HOST.EXT`. The name says which process made it: creating a PendingFile removes
// the stale ones of the same final path left by processes of this host that no longer run
// (SIGKILL, power loss). The temporary file is removed by the destructor unless commit()
// succeeded, and by remove_pending_files_now() from a signal handler.
class PendingFile {
  public:
    explicit PendingFile(std::string final_path);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    const std::string& temp_path() const { return temp_; }
    const std::string& final_path() const { return final_; }  // as given, for messages

    // Renames the temporary file onto the final path's target (refused if that now exists and
    // is not a regular file). False and `error` set on failure.
    bool commit(std::string& error);
    // Removes the temporary file now.
    void discard();

  private:
    std::string final_;
    std::string target_;
    std::string temp_;
    int slot_ = -1;  // in the registry remove_pending_files_now() reads
    bool done_ = false;
};

// Unlinks the temporary files of every live PendingFile. Async-signal-safe: for a handler that
// ends the process.
void remove_pending_files_now();

// True if `name` (a file name, no folder) is a temporary file of PendingFile for `final_name`.
// Stale-file recognition and the tests use it.
bool is_pending_name(const std::string& name, const std::string& final_name);

// Writes `bytes` to `path` through a PendingFile. False and `error` ("PATH: reason") on failure.
bool write_file_atomic(const std::string& path, const std::string& bytes, std::string& error);

}  // namespace lrp
