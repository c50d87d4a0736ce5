// SPDX-License-Identifier: BSD-3-Clause
// The machine's roof for the kernels: its peak single-precision FMA rate in the ISA path they
// run, which `lrpnoise bench` reports its cosine terms against (roof_fraction).
#pragma once

namespace lrp {

// GFLOP/s (2 flops an FMA) of `threads` threads, each running many independent FMA chains in
// the kernels' ISA path (kernel_isa()) for about 1e9 FMAs; takes about a second.
double fma_peak_gflops(int threads);

}  // namespace lrp
