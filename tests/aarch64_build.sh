#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# build.aarch64: the core library (core, eval, analysis, engine) cross-built for aarch64
# (cmake/aarch64-linux-gnu.cmake: Debian's cross compiler and the arm64 packages of TBB,
# GoogleTest, kissfft and zlib) and a chosen set of its core, eval and engine tests run under qemu-user: the
# portable path of the ISA table (docs/building.md, "Other CPUs"), and the golden vectors (within
# their tolerances) on a CPU that is not x86.
#   bash aarch64_build.sh SOURCE_DIR
set -euo pipefail
source="$1"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# -O1: this checks that the layers link and their tests pass on aarch64, not their speed; it
# compiles in about half the time of -O3 (the tests' figures do not depend on it: the same
# bits at every level, -ffp-contract=off).
cmake -S "$source" -B "$tmp" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$source/cmake/aarch64-linux-gnu.cmake" \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g0" \
      -DLRP_WITH_OIIO=OFF -DLRP_BUILD_GLSL=OFF -DLRP_BUILD_TRACE=OFF -DLRP_BUILD_OSL=OFF -DLRP_BUILD_PYTHON=OFF \
      > "$tmp/configure.log" 2>&1 || { tail -30 "$tmp/configure.log"; exit 1; }
cmake --build "$tmp" --target lrp_core_tests lrp_eval_tests lrp_engine_tests -j 2 > "$tmp/build.log" 2>&1 ||
  { grep -E "error|Error" "$tmp/build.log" | head -20; exit 1; }
readelf -h "$tmp/src/lrp_core_tests" | grep -q "AArch64" || { echo "aarch64_build: not an aarch64 program"; exit 1; }
run() { qemu-aarch64 -L /usr/aarch64-linux-gnu "$@"; }
# Under qemu the tests run about 50 times slower than here (eval's golden vectors: 220 s for
# the ten), so a chosen set within CI's budget: the core's arithmetic (FFT, hashes, the window,
# text, the model file's round trip; not the tests that fork and kill a child, which hang in
# qemu-user and check the host's processes, not the CPU), two golden models of the reference
# evaluator and of the fast engine (a grey one with structure and turbulence, a colour one with
# value tables and turbulence), the ISA table's names and the kernels against their scalar twins.
golden='*Golden*/grey_r03_turbulence:*Golden*/colour_tables_turbulence'
run "$tmp/src/lrp_core_tests" --gtest_brief=1 --gtest_filter='Fft2d*:Hash*:Window*:Text*:ModelIo.RoundTripIsExact'
run "$tmp/src/lrp_eval_tests" --gtest_brief=1 --gtest_filter="$golden"
run "$tmp/src/lrp_engine_tests" --gtest_brief=1 --gtest_filter="$golden:Isa.NamesAndLimits:TileKernels*"
