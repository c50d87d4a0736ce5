#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Sanitizer jobs (issue #12; docs/layout.md, "Sanitizers"). Each configures its own build folder
# with -DLRP_SANITIZE, builds only the targets it runs, runs its part of the suite and prints its
# wall and CPU time; the exit status is non-zero when a build, a test or a sanitizer report fails.
#   bash tools/sanitize.sh asan      ASan + UBSan: the unit tests of the four layers, the plugin in
#                                    a C++ host, in OIIO's programs and in Python
#   bash tools/sanitize.sh tsan      TSan: the fast engine's tiles on TBB's threads, the plugin on
#                                    the threads of one shared TextureSystem
#   bash tools/sanitize.sh all       asan, then tsan (what tools/quickstart.sh test runs)
#   bash tools/sanitize.sh asan-cli  ASan + UBSan on lrpnoise and its command tests' error paths
#                                    (not in `all`: the CLI's build alone takes minutes)
# Build folders: $LRP_BUILD_DIR-asan and -tsan, LRP_BUILD_DIR as in tools/quickstart.sh (default
# build/). The plugin's Python tests use the Release lrpnoise of $LRP_BUILD_DIR (for the models
# and the reference renders) and its model cache: build it first (tools/quickstart.sh does).
set -uo pipefail

mode="${1:-all}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="${LRP_BUILD_DIR:-$root/build}"
jobs="${LRP_SANITIZE_JOBS:-2}"
failed=()

# CPU seconds (user + system) of this script's finished child processes so far.
cpu() { awk -v hz="$(getconf CLK_TCK)" '{ printf "%d", ($16 + $17) / hz }' "/proc/$$/stat"; }

# -O1 -g1: the sanitizers' usual optimisation (frames kept, a fraction of -O3's compile time)
# and line tables, enough for file:line in every report. No benchmarks.
configure() {  # DIR SANITIZERS
  mkdir -p "$1"
  # These folders sit beside build/ (which .gitignore names) and ignore themselves.
  [ -f "$1/.gitignore" ] || echo "*" > "$1/.gitignore"
  cmake -S "$root" -B "$1" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
        -DLRP_SANITIZE="$2" -DLRP_BUILD_BENCHMARKS=OFF -DLRP_BUILD_TESTS=ON \
        -DPython3_EXECUTABLE=/usr/bin/python3 > "$1/configure.log" 2>&1 ||
    { cat "$1/configure.log"; return 1; }
}

# The sanitizers also write their reports to files under DIR/sanitizer-logs (log_path), and any
# new file fails the step: a report from a child process that a test expects to fail (a bad
# argument, a broken file) would otherwise pass as that failure.
new_logs() {  # DIR COUNT-BEFORE
  [ "$(ls "$1/sanitizer-logs" 2>/dev/null | wc -l)" -gt "$2" ]
}

run_tests() {  # JOB DIR CTEST-ARGS...
  local job="$1" dir="$2" before
  shift 2
  before="$(ls "$dir/sanitizer-logs" 2>/dev/null | wc -l)"
  ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" "$@" || failed+=("$job: ctest $*")
  if new_logs "$dir" "$before"; then failed+=("$job: sanitizer reports (ctest $*)"); fi
}

show_logs() {  # DIR
  local f
  for f in "$1"/sanitizer-logs/*; do
    [ -s "$f" ] || continue
    echo "---- $f"
    head -80 "$f"
  done
}

start_logs() {  # DIR
  rm -rf "$1/sanitizer-logs"
  mkdir -p "$1/sanitizer-logs"
}

report() {  # JOB T0 T1 CPU0 CPU1
  echo "sanitize: $1: build $(($3 - $2)) s (CPU $(($5 - $4)) s), tests $((SECONDS - $3)) s (CPU $(($(cpu) - $5)) s)," \
       "wall $((SECONDS - $2)) s"
}

asan_common() {  # DIR: the options every ASan step shares
  echo "halt_on_error=1:abort_on_error=1:log_path=$1/sanitizer-logs/asan"
}

job_asan() {
  local dir="$base-asan" t0=$SECONDS c0 t1 c1
  c0=$(cpu)
  echo "sanitize: asan (address,undefined) in $dir"
  local lrpnoise="$base/cli/lrpnoise"
  if [ ! -x "$lrpnoise" ]; then
    echo "sanitize: asan needs the Release build's lrpnoise ($lrpnoise): run tools/quickstart.sh or" \
         "cmake --build $base --target lrpnoise" >&2
    failed+=("asan: no $lrpnoise")
    return
  fi
  configure "$dir" address,undefined || { failed+=("asan: configure"); return; }
  if ! cmake --build "$dir" -j"$jobs" --target lrp_core_tests lrp_analysis_tests lrp_eval_tests lrp_engine_tests \
       lrp_io_tests lrp_texture_system_tests lrp_oiio_plugin; then
    failed+=("asan: build")
    return
  fi
  t1=$SECONDS c1=$(cpu)
  start_logs "$dir"
  local common
  common="$(asan_common "$dir")"
  # UBSan ignores log_path next to ASan (GCC 12): its reports go to stderr, and abort_on_error
  # makes a finding a SIGABRT, which every test, and every test of a child process, sees as a crash.
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1"

  # 1. The unit tests of the four layers (every test of the gtest programs built here; the
  #    placeholders of those not built, and the command and plugin tests, left out), every check,
  #    leaks included.
  ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:$common" \
    run_tests asan "$dir" -E '^(plugin|cli|layout|package|build)\.|^TextureSystem\.|_NOT_BUILT$'

  # 2. The plugin in an instrumented C++ host (lrp_texture_system_tests), leaks included. OIIO
  #    2.4's TextureSystem::destroy() deletes its TextureSystemImpl through the base class with the
  #    base's size (new-delete-type-mismatch inside libOpenImageIO, with no plugin loaded), so that
  #    one check is off wherever OIIO's TextureSystem is used. ThreadsSeeTheSameTexture is the TSan
  #    job's (50 s here; and in OIIO 2.4 a private TextureSystem used from threads that end before
  #    it is destroyed leaks its whole cache, with a plain .tx file just the same).
  ASAN_OPTIONS="detect_leaks=1:new_delete_type_mismatch=0:$common" \
    run_tests asan "$dir" -R '^TextureSystem\.' -E '^TextureSystem\.ThreadsSeeTheSameTexture$'

  # 3. The plugin in OIIO's programs (iinfo, oiiotool, idiff) and in Python: uninstrumented hosts
  #    that dlopen the instrumented lrp.imageio.so (plugin_test.py, run as its CMake test does but
  #    with the Release lrpnoise, whose models are cached already). The ASan runtime must be the
  #    process's first library: it is preloaded (verify_asan_link_order=0, as the host does not
  #    link it), and so is libstdc++, or ASan's __cxa_throw interceptor finds no __cxa_throw in
  #    Python (libstdc++ comes later, with OIIO's bindings) and aborts at the first C++ exception.
  #    Leaks are not checked (Python and OIIO keep their caches at exit). Not run: Mip and Maketx
  #    (2048^2 to 4096^2 images baked and read level by level: over 10 minutes each under ASan).
  local preload before
  preload="$(gcc -print-file-name=libasan.so) $(gcc -print-file-name=libstdc++.so.6)"
  before="$(ls "$dir/sanitizer-logs" | wc -l)"
  # Pixels (renders compared with idiff) only with LRP_SANITIZE_ALL_PLUGIN=1: the values are the
  # unit tests' (same engine, instrumented above), and the suite's time budget is 25 minutes.
  local -a groups=("Errors TextureLookups Cut Info")
  if [ -n "${LRP_SANITIZE_ALL_PLUGIN:-}" ]; then groups+=("Pixels"); fi
  local -a pids=()
  local i
  for i in "${!groups[@]}"; do
    # shellcheck disable=SC2086  # the suites are words
    LD_PRELOAD="$preload" LRP_TEST_CACHE="$base/tests/model_cache" \
    ASAN_OPTIONS="detect_leaks=0:verify_asan_link_order=0:new_delete_type_mismatch=0:$common" \
      /usr/bin/python3 "$root/plugins/lrp.imageio/test/plugin_test.py" "$lrpnoise" "$dir/plugins" "$root/data" \
      ${groups[$i]} > "$dir/plugin-tests-$i.log" 2>&1 &
    pids+=($!)
  done
  for i in "${!groups[@]}"; do
    if wait "${pids[$i]}"; then
      echo "sanitize: asan: plugin_test.py ${groups[$i]}: passed"
    else
      cat "$dir/plugin-tests-$i.log"
      failed+=("asan: plugin_test.py ${groups[$i]}")
    fi
  done
  if new_logs "$dir" "$before"; then failed+=("asan: sanitizer reports (plugin_test.py)"); fi
  unset UBSAN_OPTIONS
  show_logs "$dir"
  report asan "$t0" "$t1" "$c0" "$c1"
}

# lrpnoise under ASan + UBSan, with the command tests of the error paths (parsing, validation,
# refused and broken files); Python runs the instrumented lrpnoise and loads no plugin.
job_asan_cli() {
  local dir="$base-asan" t0=$SECONDS c0 t1 c1
  c0=$(cpu)
  echo "sanitize: asan-cli (address,undefined) in $dir"
  configure "$dir" address,undefined || { failed+=("asan-cli: configure"); return; }
  cmake --build "$dir" -j"$jobs" --target lrpnoise || { failed+=("asan-cli: build"); return; }
  t1=$SECONDS c1=$(cpu)
  start_logs "$dir"
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:abort_on_error=1" \
  ASAN_OPTIONS="detect_leaks=1:$(asan_common "$dir")" \
    run_tests asan-cli "$dir" -R "^cli\.(${LRP_SANITIZE_CLI_SUITES:-AnalyzeErrors|RenderErrors})\$"
  show_logs "$dir"
  report asan-cli "$t0" "$t1" "$c0" "$c1"
}

# TBB: Debian's libtbb is not instrumented, so TSan cannot see a task handed to a TBB worker and
# would report the tile code itself (tools/tsan.supp). The job therefore runs the tests whose
# threads are std::threads, as a host's are: the fast engine's blocks of one view on 8 threads
# (FastEngineThreads), the plugin under one TextureSystem shared by 8 threads. With
# LRP_TBB_TSAN_LIB, a folder holding a libtbb.so.12 built with -fsanitize=thread (oneTBB's
# TBB_SANITIZE=thread, same version as libtbb-dev), it also runs the TBB tests
# (FastEngineDeterminism). Nothing is downloaded.
job_tsan() {
  local dir="$base-tsan" t0=$SECONDS c0 t1 c1 tbb="${LRP_TBB_TSAN_LIB:-}"
  c0=$(cpu)
  echo "sanitize: tsan (thread) in $dir"
  configure "$dir" thread || { failed+=("tsan: configure"); return; }
  if ! cmake --build "$dir" -j"$jobs" --target lrp_engine_tests lrp_texture_system_tests; then
    failed+=("tsan: build")
    return
  fi
  local tests='^FastEngineThreads\.|^TextureSystem\.ThreadsSeeTheSameTexture$'
  if [ -n "$tbb" ]; then
    if ! LD_LIBRARY_PATH="$tbb" ldd "$dir/src/lrp_engine_tests" | grep -q "libtbb.so.12 => $tbb/"; then
      failed+=("tsan: the tests do not load $tbb/libtbb.so.12")
      return
    fi
    tests="$tests|^FastEngineDeterminism\."
  fi
  t1=$SECONDS c1=$(cpu)
  start_logs "$dir"
  LD_LIBRARY_PATH="$tbb" \
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/tools/tsan.supp:log_path=$dir/sanitizer-logs/tsan" \
    run_tests tsan "$dir" -R "$tests"
  show_logs "$dir"
  report tsan "$t0" "$t1" "$c0" "$c1"
}

t_all=$SECONDS
case "$mode" in
  asan) job_asan ;;
  asan-cli) job_asan_cli ;;
  tsan) job_tsan ;;
  all) job_asan; job_tsan ;;
  *)
    echo "usage: $0 asan|tsan|all|asan-cli" >&2
    exit 2
    ;;
esac
echo "sanitize: $mode: $((SECONDS - t_all)) s (CPU $(cpu) s)"
if ((${#failed[@]})); then
  printf 'sanitize: FAILED: %s\n' "${failed[@]}" >&2
  exit 1
fi
echo "sanitize: $mode: passed"
