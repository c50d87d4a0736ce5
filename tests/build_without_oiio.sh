#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# build.without_oiio: the core library (core, eval, analysis, engine) configured without
# OpenImageIO, io, the CLI or the plugin, and the eval layer's tests built and run there.
#   bash build_without_oiio.sh SOURCE_DIR PYTHON
set -euo pipefail
source="$1" python="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# -O1: this checks that the layers build and their tests pass without OpenImageIO, not their
# speed, and compiles in about half the time of -O3.
cmake -S "$source" -B "$tmp" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g0" \
      -DLRP_WITH_OIIO=OFF \
      -DPython3_EXECUTABLE="$python" > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
if grep -qE "^(OIIO|OpenImageIO)[A-Za-z_]*:" "$tmp/CMakeCache.txt"; then
  echo "build_without_oiio: the configuration looked for OpenImageIO"; exit 1
fi
cmake --build "$tmp" --target lrp_core lrp_eval lrp_analysis lrp_engine lrp_eval_tests -j 2 > "$tmp/build.log" ||
  { tail -30 "$tmp/build.log"; exit 1; }
"$tmp/src/lrp_eval_tests" --gtest_brief=1
