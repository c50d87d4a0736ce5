// SPDX-License-Identifier: BSD-3-Clause
#include "cli/progress.h"

#include <unistd.h>

#include <cstdio>

namespace lrp::cli {

Progress::Progress(uint64_t total)
    : total_(total ? total : 1), enabled_(isatty(STDERR_FILENO) != 0), start_(std::chrono::steady_clock::now()) {}

void Progress::update(uint64_t done) {
    if (!enabled_) return;
    int percent = int(100 * done / total_);
    if (percent == last_percent_) return;
    last_percent_ = percent;
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double rate = seconds > 0 ? double(done) / seconds / 1e6 : 0;
    char bar[41];
    int filled = percent * 40 / 100;
    for (int i = 0; i < 40; ++i) bar[i] = i < filled ? '#' : '.';
    bar[40] = 0;
    std::fprintf(stderr, "\r[%s] %3d%%  %.2f Mpix/s", bar, percent, rate);
    std::fflush(stderr);
}

void Progress::finish() {
    if (enabled_) std::fprintf(stderr, "\n");
}

}  // namespace lrp::cli
