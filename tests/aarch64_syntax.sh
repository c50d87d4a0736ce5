#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Usage: aarch64_syntax.sh SOURCE_DIR BUILD_DIR CXX [all|io]
# Every C++ source of the core library (the engine's per-ISA code and FMA roof with it), io/ and the plugin (not their
# tests: GoogleTest's templates would double the time), compiled for aarch64 by Debian's cross compiler (g++-aarch64-linux-gnu) as far as the front end
# goes (-fsyntax-only: no link, no aarch64 libraries needed; the packages' headers are the host's,
# which are the same on every architecture). It fails on x86-only code outside guarded paths
# (intrinsics, target attributes, CPU feature builtins): docs/building.md, "Other CPUs".
set -euo pipefail
src="$1" build="$2" cxx="$3" parts="${4:-all}"
cd "$src"
shopt -s nullglob
# io: only what needs OpenImageIO, where build.aarch64 compiles and links the core for real.
files=(src/io/*.cpp plugins/lrp.imageio/lrpinput.cpp)
[ "$parts" = all ] && files+=(src/core/*.cpp src/eval/*.cpp src/analysis/*.cpp src/engine/*.cpp)
flags=(-std=c++17 -fsyntax-only -Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers
       -ffp-contract=off -Isrc/include -I. -I"$build"
       -idirafter /usr/include -idirafter /usr/include/kissfft
       -DLRP_VERSION='"aarch64"' -DLRP_SOURCE_OCIO_CONFIG='"config.ocio"')
failed=0 checked=0
for f in "${files[@]}"; do
  [[ "$f" == *_test.cpp ]] && continue
  checked=$((checked + 1))
  if ! "$cxx" "${flags[@]}" "$f" 2>"$build/aarch64_syntax.err"; then
    echo "aarch64: $f does not compile:" >&2
    head -20 "$build/aarch64_syntax.err" >&2
    failed=1
  fi
done
echo "aarch64: $checked sources checked"
exit "$failed"
