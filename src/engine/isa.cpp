// SPDX-License-Identifier: BSD-3-Clause
#include "src/engine/isa.h"

#include <atomic>
#include <cstdlib>
#include <string>

namespace lrp {

namespace {

Isa detect() {
#if defined(__x86_64__)
    __builtin_cpu_init();
    // By feature level, not by CPU model: what the path's code may use.
    if (__builtin_cpu_supports("x86-64-v4")) return Isa::Avx512;
    if (__builtin_cpu_supports("x86-64-v3")) return Isa::Avx2;
#endif
    return Isa::Sse2;  // the baseline: SSE2 on x86-64, the portable path elsewhere (isa.h)
}

#if defined(__x86_64__)
constexpr const char* kBaseline = "sse2";
#else
constexpr const char* kBaseline = "portable";
#endif

// Resolved at first use, not at load (a plugin's static initialisation must be cheap), then
// changed only by set_kernel_isa(); relaxed atomics: a render reads it once per kernel call.
std::atomic<int>& active() {
    static std::atomic<int> isa{-1};
    return isa;
}

}  // namespace

const char* isa_name(Isa isa) {
    switch (isa) {
        case Isa::Sse2: return kBaseline;
        case Isa::Avx2: return "avx2";
        case Isa::Avx512: return "avx512";
    }
    return kBaseline;
}

Isa best_isa() {
    static const Isa best = detect();
    return best;
}

int active_isa_index() {
    int isa = active().load(std::memory_order_relaxed);
    if (isa < 0) {
        std::string ignored;
        apply_isa_environment(ignored);  // a bad LRP_ISA keeps the best path
        isa = active().load(std::memory_order_relaxed);
    }
    return isa;
}

Isa kernel_isa() { return Isa(active_isa_index()); }

bool set_kernel_isa(Isa isa, std::string& error) {
    if (int(isa) > int(best_isa())) {
        error = std::string("this CPU cannot run the ") + isa_name(isa) + " path (the best it runs is " +
                isa_name(best_isa()) + ")";
        return false;
    }
    active().store(int(isa), std::memory_order_relaxed);
    return true;
}

bool apply_isa_environment(std::string& error) {
    const char* env = std::getenv("LRP_ISA");
    const std::string name = env ? env : "";
    Isa isa = best_isa();
    bool ok = true;
    if (name == "avx512")
        isa = Isa::Avx512;
    else if (name == "avx2")
        isa = Isa::Avx2;
    else if (name == kBaseline)
        isa = Isa::Sse2;
    else if (!name.empty())
        ok = false, error = "LRP_ISA=" + name + " is not one of avx512, avx2, " + kBaseline;
    if (ok && int(isa) > int(best_isa())) {
        ok = false;
        error = "LRP_ISA=" + name + ": this CPU cannot run the " + name + " path (the best it runs is " +
                isa_name(best_isa()) + ")";
    }
    active().store(int(ok ? isa : best_isa()), std::memory_order_relaxed);
    return ok;
}

}  // namespace lrp
