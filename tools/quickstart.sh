#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Set-up, build and run on Debian 12 (bookworm).
#   bash tools/quickstart.sh demo   install what is missing, build (Release), analyse the bundled
#                                   example and render an EXR into out/
#   bash tools/quickstart.sh test   install what is missing, build, run the whole test suite
#   bash tools/quickstart.sh hardening   after `test`: the sanitizer jobs (tools/sanitize.sh all:
#                                   ASan+UBSan and TSan builds beside the build folder) and
#                                   tools/fuzz.sh ci
set -euo pipefail

mode="${1:-demo}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${LRP_BUILD_DIR:-$root/build}"

packages=(
  cmake ninja-build g++ pkg-config git
  libopenimageio-dev openimageio-tools libopenexr-dev
  libopencolorio-dev opencolorio-tools
  libtbb-dev libembree-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libkissfft-dev zlib1g-dev
  libgtest-dev libbenchmark-dev
  python3 python3-numpy python3-openimageio
  clang libclang-rt-14-dev
)
# The sanitizer runtimes (libasan8, libubsan1, libtsan2) come with g++ (libgcc-12-dev).

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "quickstart: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Debian's python3 carries numpy and OpenImageIO's bindings, which the command tests use.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython3_EXECUTABLE=/usr/bin/python3
cmake --build "$build" -j2

case "$mode" in
  demo)
    mkdir -p "$root/out"
    "$build/cli/lrpnoise" analyze "$root/data/brick.png" -o "$root/out/brick.lrp"
    "$build/cli/lrpnoise" info "$root/out/brick.lrp"
    "$build/cli/lrpnoise" render "$root/out/brick.lrp" -o "$root/out/brick.exr" --size 1024x1024
    echo "quickstart: wrote $root/out/brick.lrp and $root/out/brick.exr"
    ;;
  test)
    ctest --test-dir "$build" --output-on-failure -j2
    # The sanitizer jobs (tools/sanitize.sh all) and the fuzzers (tools/fuzz.sh ci) are not run
    # here yet: together with the suite they exceed its 25-minute budget on 2 cores (issue #12).
    ;;
  hardening)
    # The sanitizer jobs, then the fuzzers (docs/robustness.md); a sanitizer failure is reported
    # once the fuzzers have run.
    sanitize_status=0
    LRP_BUILD_DIR="$build" bash "$root/tools/sanitize.sh" all || sanitize_status=$?
    LRP_BUILD_DIR="$build" bash "$root/tools/fuzz.sh" ci
    exit "$sanitize_status"
    ;;
  *)
    echo "usage: $0 demo|test|hardening" >&2
    exit 2
    ;;
esac
