// SPDX-License-Identifier: BSD-3-Clause
#include "cli/signals.h"

#include <signal.h>
#include <unistd.h>

#include "src/core/atomic_file.h"

namespace lrp::cli {

namespace {

std::atomic<bool> g_cancellable{false};
std::atomic<bool> g_interrupted{false};

extern "C" void on_signal(int sig) {
    // Only async-signal-safe work here: atomics, unlink (in remove_pending_files_now), signal, raise.
    if (g_cancellable.load() && !g_interrupted.exchange(true)) return;  // the operation stops itself
    remove_pending_files_now();
    static const char message[] = "lrpnoise: error: interrupted; no file written\n";
    ssize_t ignored = write(2, message, sizeof message - 1);
    (void)ignored;
    signal(sig, SIG_DFL);
    raise(sig);
}

}  // namespace

void install_signal_handlers() {
    struct sigaction action = {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&action.sa_mask, sig);
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaction(sig, &action, nullptr);
}

const std::atomic<bool>* begin_cancellable() {
    g_interrupted.store(false);
    g_cancellable.store(true);
    return &g_interrupted;
}

void end_cancellable() { g_cancellable.store(false); }

bool interrupted() { return g_interrupted.load(); }

}  // namespace lrp::cli
