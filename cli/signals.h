// SPDX-License-Identifier: BSD-3-Clause
// Interrupting lrpnoise: SIGINT, SIGTERM, SIGHUP and SIGQUIT all stop it without leaving a
// temporary file behind. While a cancellable operation runs (a render), the first signal asks it
// to stop and lets it clean up; any other signal, or a signal when nothing can be cancelled,
// removes the live temporary files at once (core/atomic_file.h) and ends the process with that
// signal. SIGKILL cannot be caught: its leftovers are removed by the next write to the same path.
#pragma once

#include <atomic>

namespace lrp::cli {

// Installs the handlers (once, from main).
void install_signal_handlers();

// The flag a cancellable operation polls; non-null only between begin_cancellable() and
// end_cancellable().
const std::atomic<bool>* begin_cancellable();
void end_cancellable();
bool interrupted();

}  // namespace lrp::cli
