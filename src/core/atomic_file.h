// SPDX-License-Identifier: BSD-3-Clause
// Write-then-rename: an output path holds either nothing new or a complete file, never a partial
// one, whatever fails or interrupts the writer.
#pragma once

#include <string>

namespace lrp {

// A temporary sibling of `final_path` (same folder, so the rename is atomic, and same extension,
// so format-by-extension writers such as OpenImageIO pick the right format). The temporary file is
// removed by the destructor unless commit() succeeded.
class PendingFile {
  public:
    explicit PendingFile(std::string final_path);
    ~PendingFile();
    PendingFile(const PendingFile&) = delete;
    PendingFile& operator=(const PendingFile&) = delete;

    const std::string& temp_path() const { return temp_; }
    const std::string& final_path() const { return final_; }

    // Renames the temporary file onto the final path. False and `error` set on failure.
    bool commit(std::string& error);
    // Removes the temporary file now (also safe from a signal-handling path of the caller).
    void discard();

  private:
    std::string final_;
    std::string temp_;
    bool done_ = false;
};

// Writes `bytes` to `path` through a PendingFile. False and `error` ("PATH: reason") on failure.
bool write_file_atomic(const std::string& path, const std::string& bytes, std::string& error);

}  // namespace lrp
