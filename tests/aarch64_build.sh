#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# build.aarch64: the core library (core, eval, analysis, engine) cross-built for aarch64 without
# OpenImageIO (cmake/aarch64-linux-gnu.cmake: Debian's cross compiler and the arm64 packages of TBB,
# GoogleTest, kissfft and zlib) and a chosen set of its engine tests run under qemu-user: the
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
# It is also the build without OpenImageIO (build.without_oiio where there is no cross build): the
# configuration must not have looked for it.
if grep -qE "^(OIIO|OpenImageIO)[A-Za-z_]*:" "$tmp/CMakeCache.txt"; then
  echo "aarch64_build: the configuration looked for OpenImageIO"; exit 1
fi
cmake --build "$tmp" --target lrp_engine_tests -j 2 > "$tmp/build.log" 2>&1 ||
  { grep -E "error|Error" "$tmp/build.log" | head -20; exit 1; }
readelf -h "$tmp/src/lrp_engine_tests" | grep -q "AArch64" || { echo "aarch64_build: not an aarch64 program"; exit 1; }
run() { qemu-aarch64 -L /usr/aarch64-linux-gnu "$@"; }
# Under qemu the tests run about 50 times slower than natively (eval's golden vectors: 220 s for
# the ten), and CI has 25 minutes: one test program (the engine's, which builds the whole core)
# and a chosen set: three golden models through the fast engine and the point evaluator (grey
# with structure and turbulence, grey with a skewed value table, colour with structure: 1, 2 and
# 10 s there; the other seven take 20 to 45 s each), the ISA table's names and the kernels
# against their scalar twins. Run by hand, the core's tests (but for the ones that fork
# and kill a child, which hang in qemu-user) and eval's ten golden models pass there too.
run "$tmp/src/lrp_engine_tests" --gtest_brief=1 \
    --gtest_filter='*Golden*/grey_r03_turbulence:*Golden*/grey_skewed:*Golden*/colour_r03:Isa.NamesAndLimits:TileKernels*'
