#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# package.find_package: installs BUILD_DIR into a temporary prefix, then configures, builds and
# runs tests/consumer/ against it with find_package(lrpnoise).
#   bash run.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1" source="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
test -f "$tmp/prefix/include/lrp/lrp.h"
test -f "$tmp/prefix/lib/cmake/lrpnoise/lrpnoiseConfig.cmake"
cmake -S "$source/tests/consumer" -B "$tmp/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$tmp/prefix" > "$tmp/configure.log" || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" || { cat "$tmp/build.log"; exit 1; }
"$tmp/build/consumer"
