// SPDX-License-Identifier: BSD-3-Clause
// LRP_ASSERT(condition, what): a documented precondition (a header's "must"), checked where
// assertions are on: a Debug build and the sanitizer builds (tools/sanitize.sh builds at -O1
// without NDEBUG); compiled out of a Release build, its condition not even evaluated, so a check
// may cost what it needs. A failure prints one line (the condition, what it means, where) and
// aborts: a broken precondition is a bug of the caller, never an input error.
#pragma once

namespace lrp {

[[noreturn]] void assertion_failed(const char* condition, const char* what, const char* file, int line);

}  // namespace lrp

#if defined(NDEBUG) && !defined(LRP_ASSERTIONS)
#define LRP_ASSERT(condition, what) ((void)0)
#else
#define LRP_ASSERT(condition, what) \
    ((condition) ? (void)0 : ::lrp::assertion_failed(#condition, what, __FILE__, __LINE__))
#endif
