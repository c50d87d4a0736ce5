#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Set-up, build and run on Debian 12 (bookworm).
#   bash tools/quickstart.sh demo   install what is missing, build (Release), analyse the bundled
#                                   example and render an EXR into out/
#   bash tools/quickstart.sh test   install what is missing (and Blender's Cycles, the bpy wheel, with
#                                   MaterialX's Python package, into a venv of the build folder for
#                                   the OSL, add-on and MaterialX tests), build, run the
#                                   whole test suite: the
#                                   tests (ctest), the sanitizer jobs (tools/sanitize.sh all: ASan +
#                                   UBSan and TSan builds beside the build folder) and the fuzzers
#                                   (tools/fuzz.sh ci); each job prints its time
#   bash tools/quickstart.sh hardening   the sanitizer jobs and the fuzzers only (after a build)
set -euo pipefail

mode="${1:-demo}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${LRP_BUILD_DIR:-$root/build}"

packages=(
  cmake ninja-build g++ pkg-config git
  libopenimageio-dev openimageio-tools libopenexr-dev
  libopencolorio-dev opencolorio-tools
  libtbb-dev libembree-dev libassimp-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev libkissfft-dev zlib1g-dev
  libgtest-dev libbenchmark-dev
  python3 python3-numpy python3-openimageio
  python3-dev pybind11-dev python3-pip python3-setuptools python3-wheel
  clang libclang-rt-14-dev clang-format
  fonts-dejavu-core
  python3-venv libx11-6 libxrender1 libxfixes3 libxi6 libxkbcommon0 libxext6 libsm6 libice6 libgl1
  libepoxy-dev libegl-dev libopengl-dev libgl1-mesa-dri glslang-tools
  g++-aarch64-linux-gnu qemu-user libtbb-dev:arm64 libgtest-dev:arm64 libkissfft-dev:arm64 zlib1g-dev:arm64
)
# The sixth line: the Python module's headers and binding library (pybind11), and what
# `pip install --no-build-isolation --no-index .` installs and builds with (pip, setuptools, wheel;
# python/).
# The second last line: a venv, and the X and GL client libraries the bpy wheel (Blender as a
# Python module, for the OSL tests in Cycles) loads. The last: the GPU engine's EGL and OpenGL
# (libepoxy opens them), Mesa's drivers (llvmpipe: OpenGL 4.5 on the CPU, where the GPU tests run
# without a GPU) and glslangValidator; then the aarch64 cross compiler (build.aarch64_syntax), and
# for the aarch64 build of the core and its tests under qemu (build.aarch64) qemu-user and the
# arm64 packages of the core's libraries (multiarch: the arm64 architecture is added for them).
# clang and its runtimes: the fuzzers (tools/fuzz.sh); clang-format: the format check
# (tools/check_format.sh). The sanitizer runtimes (libasan8, libubsan1, libtsan2) come with g++
# (libgcc-12-dev).

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "quickstart: installing ${missing[*]}"
  sudo_cmd=()
  if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
  export DEBIAN_FRONTEND=noninteractive
  if [[ " ${missing[*]}" == *":arm64"* ]] && ! dpkg --print-foreign-architectures | grep -qx arm64; then
    "${sudo_cmd[@]}" dpkg --add-architecture arm64
  fi
  "${sudo_cmd[@]}" apt-get update -qq
  "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The OSL tests render in Cycles, from PyPI's bpy wheel (docs/osl.md): a venv of the build folder,
# pinned, pip's cache reused; CMake registers the tests when it finds it.
bpy_version=4.5.15
if [ "$mode" = test ]; then
  venv="$build/bpy-venv"
  if ! "$venv/bin/python" -c "import bpy, sys; sys.exit(bpy.app.version_string.split()[0] != '$bpy_version')" \
      >/dev/null 2>&1; then
    echo "quickstart: installing bpy==$bpy_version (Blender's Cycles and OSL) into $venv"
    t0=$SECONDS
    mkdir -p "$build"
    /usr/bin/python3 -m venv "$venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "bpy==$bpy_version"
    echo "quickstart: bpy install: $((SECONDS - t0)) s"
  fi
  # MaterialX's Python package (its validator and OSL generator) for the MaterialX test
  # (docs/materialx.md), pinned, into the same venv.
  materialx_version=1.39.5
  if ! "$venv/bin/python" -c "import MaterialX, sys; sys.exit(MaterialX.getVersionString() != '$materialx_version')" \
      >/dev/null 2>&1; then
    echo "quickstart: installing materialx==$materialx_version into $venv"
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "materialx==$materialx_version"
  fi
  # pyoutline (OpenCue's job writer) for lrpnoise.farm's test, pinned (python/farm-requirements.txt),
  # into a venv that also sees Debian's numpy and OpenImageIO.
  farm_venv="$build/farm-venv"
  if ! "$farm_venv/bin/python" -c "import importlib.metadata as m, sys; sys.exit(m.version('opencue-pyoutline') != '1.37.0')" \
      >/dev/null 2>&1; then
    echo "quickstart: installing pyoutline (python/farm-requirements.txt) into $farm_venv"
    mkdir -p "$build"
    /usr/bin/python3 -m venv --system-site-packages "$farm_venv"
    "$farm_venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$root/python/farm-requirements.txt"
  fi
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
  test | hardening)
    # Every job runs, whatever an earlier one gave; the status is the first failure's. The
    # sanitizer jobs and the fuzzers: docs/robustness.md.
    status=0
    job() {  # NAME COMMAND...: runs it, prints its wall time, remembers a failure
      local name="$1" t0=$SECONDS rc=0
      shift
      "$@" || rc=$?
      echo "quickstart: $name: $((SECONDS - t0)) s, $([ "$rc" -eq 0 ] && echo passed || echo "FAILED ($rc)")"
      if [ "$rc" -ne 0 ] && [ "$status" -eq 0 ]; then status=$rc; fi
    }
    if [ "$mode" = test ]; then job "tests (ctest -j2)" ctest --test-dir "$build" --output-on-failure -j2; fi
    job "sanitizers (tools/sanitize.sh all)" env LRP_BUILD_DIR="$build" bash "$root/tools/sanitize.sh" all
    job "fuzzers (tools/fuzz.sh ci)" env LRP_BUILD_DIR="$build" bash "$root/tools/fuzz.sh" ci
    exit "$status"
    ;;
  *)
    echo "usage: $0 demo|test|hardening" >&2
    exit 2
    ;;
esac
