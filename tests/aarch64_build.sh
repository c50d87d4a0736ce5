#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# build.aarch64: the core library (core, eval, analysis, engine) cross-built for aarch64
# (cmake/aarch64-linux-gnu.cmake: Debian's cross compiler and the arm64 packages of TBB,
# GoogleTest, kissfft and zlib) and its core, eval and engine tests run under qemu-user: the
# portable path of the ISA table (docs/building.md, "Other CPUs"), and the golden vectors'
# bits on a CPU that is not x86.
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
file "$tmp/src/lrp_core_tests" | grep -q "ARM aarch64" || { echo "aarch64_build: not an aarch64 program"; exit 1; }
run() { qemu-aarch64 -L /usr/aarch64-linux-gnu "$@"; }
run "$tmp/src/lrp_core_tests" --gtest_brief=1
# eval: the golden vectors and the evaluator's properties; engine: its golden vectors, the
# contract against the reference and the ISA table (the portable path only, here).
run "$tmp/src/lrp_eval_tests" --gtest_brief=1
run "$tmp/src/lrp_engine_tests" --gtest_brief=1 --gtest_filter='Golden*:Contract*:Isa*:TileKernels*:FastEngineDeterminism*'
