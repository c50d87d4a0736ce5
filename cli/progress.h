// SPDX-License-Identifier: BSD-3-Clause
// A one-line progress bar on stderr, shown only when stderr is a terminal.
#pragma once

#include <chrono>
#include <cstdint>

namespace lrp::cli {

class Progress {
  public:
    explicit Progress(uint64_t total_pixels);
    void update(uint64_t done_pixels);
    void finish();  // ends the line

  private:
    uint64_t total_;
    bool enabled_;
    int last_percent_ = -1;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace lrp::cli
