#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Sanitizer jobs (issue #12; docs/layout.md, "Sanitizers"). Each configures its own build folder
# with -DLRP_SANITIZE, builds only the targets it runs, runs its part of the suite and prints its
# wall and CPU time; the exit status is non-zero when a build, a test or a sanitizer report fails.
#   bash tools/sanitize.sh asan      ASan + UBSan: the unit tests of the layers' programs, the
#                                    plugin in a C++ host, in OIIO's programs and in Python
#   bash tools/sanitize.sh tsan      TSan: the fast engine's blocks and the plugin's tiles on the
#                                    threads of a host (8 std::threads); the engine's tiles on
#                                    TBB's threads with an instrumented libtbb (LRP_TBB_TSAN_LIB)
#   bash tools/sanitize.sh all       asan, then tsan (what tools/quickstart.sh hardening runs)
#   bash tools/sanitize.sh asan-cli  ASan + UBSan on lrpnoise and its command tests' error paths
#                                    (not in `all`: the CLI's build alone takes minutes)
# Build folders: $LRP_BUILD_DIR-asan and -tsan, LRP_BUILD_DIR as in tools/quickstart.sh (default
# build/). The plugin's Python tests use the Release lrpnoise of $LRP_BUILD_DIR (for the models
# and the reference renders) and its model cache: build it first (tools/quickstart.sh does).
# Options: LRP_SANITIZE_ALL_PLUGIN=1 (plugin_test.py Pixels too), LRP_TBB_TSAN_LIB=DIR|build,
# LRP_SANITIZE_CLI_SUITES (asan-cli, default AnalyzeErrors|RenderErrors), LRP_SANITIZE_JOBS (2).
set -uo pipefail

mode="${1:-all}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
base="${LRP_BUILD_DIR:-$root/build}"
jobs="${LRP_SANITIZE_JOBS:-2}"
failed=()
ctest_prefix=()  # a command that runs ctest (taskset in the TSan job)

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
  "${ctest_prefix[@]}" ctest --test-dir "$dir" --output-on-failure --no-tests=error -j"$jobs" "$@" ||
    failed+=("$job: ctest $*")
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
       lrp_io_tests lrp_texture_system_tests lrp_oiio_plugin lrp_trace_tests; then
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

  # 1. The unit tests of the layers' programs (core, analysis, eval, engine, io: every test of the
  #    gtest programs built here; the placeholders of those not built, the command and plugin
  #    tests, the source checks (layout, mirror), and the mirrors' tests in their real drivers
  #    and hosts (glsl: Mesa, which leaks at exit; osl: Blender) left out), every check, leaks
  #    included.
  #    The model-parameterised tests (golden vectors, the contract, the engines against the
  #    reference) run on six of the ten golden models, which have every feature between them
  #    (grey_r0 plain; structure and turbulence; a skewed value table; colour with tables and
  #    turbulence; the lattice; the shift grid): the four left out (colour_r03, grey_hist_auto,
  #    colour_hist_auto, grey_steep_table) are 45 of the step's 190 test-seconds, the same code
  #    on other data, and run in the Release suite. The golden vectors' tests (Golden*: stored
  #    values) are left out too: the contract's tests run the same engines on the same models.
  ASAN_OPTIONS="detect_leaks=1:check_initialization_order=1:strict_init_order=1:$common" \
    run_tests asan "$dir" \
    -E '^(plugin|cli|layout|mirror|package|build|glsl|osl)\.|_NOT_BUILT$|/(colour_r03|grey_hist_auto|colour_hist_auto|grey_steep_table)( |$)|/Golden'

  # 2. The plugin in an instrumented C++ host (lrp_texture_system_tests), leaks included. OIIO
  #    2.4's TextureSystem::destroy() deletes its TextureSystemImpl through the base class with the
  #    base's size (new-delete-type-mismatch inside libOpenImageIO, with no plugin loaded), so that
  #    one check is off wherever OIIO's TextureSystem is used. ThreadsSeeTheSameTexture is the TSan
  #    job's (50 s here; and in OIIO 2.4 a private TextureSystem used from threads that end before
  #    it is destroyed leaks its whole cache, with a plain .tx file just the same).
  ASAN_OPTIONS="detect_leaks=1:new_delete_type_mismatch=0:$common" \
    run_tests asan "$dir" -R '^plugin\.TextureSystem\.' -E '^plugin\.TextureSystem\.ThreadsSeeTheSameTexture$'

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
  # Two processes at once (about 40 and 25 s here), one per core, after a short test that makes
  # sure the models are in the cache (both would analyse them otherwise).
  local -a groups=("Errors" "TextureLookups Cut Info")
  if [ -n "${LRP_SANITIZE_ALL_PLUGIN:-}" ]; then groups+=("Pixels"); fi
  local -a pids=()
  local i t2=$SECONDS
  local -a plugin_test=(/usr/bin/python3 "$root/plugins/lrp.imageio/test/plugin_test.py" "$lrpnoise" "$dir/plugins"
                        "$root/data")
  LD_PRELOAD="$preload" LRP_TEST_CACHE="$base/tests/model_cache" \
  ASAN_OPTIONS="detect_leaks=0:verify_asan_link_order=0:new_delete_type_mismatch=0:$common" \
    "${plugin_test[@]}" Info.test_procedural_and_known_format > "$dir/plugin-tests-models.log" 2>&1 ||
    { cat "$dir/plugin-tests-models.log"; failed+=("asan: plugin_test.py (models)"); }
  for i in "${!groups[@]}"; do
    # shellcheck disable=SC2086  # the suites are words
    LD_PRELOAD="$preload" LRP_TEST_CACHE="$base/tests/model_cache" \
    ASAN_OPTIONS="detect_leaks=0:verify_asan_link_order=0:new_delete_type_mismatch=0:$common" \
      "${plugin_test[@]}" ${groups[$i]} > "$dir/plugin-tests-$i.log" 2>&1 &
    pids+=($!)
  done
  for i in "${!groups[@]}"; do
    if wait "${pids[$i]}"; then
      echo "sanitize: asan: plugin_test.py ${groups[$i]}: passed ($(grep -Eo '^Ran [0-9]+ tests? in [0-9.]+s' "$dir/plugin-tests-$i.log"))"
    else
      cat "$dir/plugin-tests-$i.log"
      failed+=("asan: plugin_test.py ${groups[$i]}")
    fi
  done
  echo "sanitize: asan: plugin_test.py: $((SECONDS - t2)) s"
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
# reports the code the task runs (tools/tsan.supp). By default the job runs the tests whose
# threads are std::threads, as a host's are: the fast engine's blocks of one view on 8 threads
# (FastEngineThreads), the point evaluator shared by 4 threads that prepare its levels as they
# go (PointEngine.SameBitsWhateverTheBatch) and the plugin under one TextureSystem shared by 8
# threads; and it runs them on one CPU (taskset), where TBB, which sizes its pool by the affinity
# mask, starts no worker: the analyses these tests begin with use TBB, and would otherwise report
# TBB's hand-overs (81 reports in FastEngineThreads alone). TSan orders accesses by
# synchronisation, not by time, so the threads are checked all the same. With LRP_TBB_TSAN_LIB, a
# folder holding a libtbb.so.12 built with -fsanitize=thread (oneTBB's TBB_SANITIZE=thread, the
# version of libtbb-dev), the tests run on every CPU and the TBB ones (FastEngineDeterminism:
# tiles on TBB's workers) run too; LRP_TBB_TSAN_LIB=build builds that library here (tsan_tbb).
# Nothing is downloaded otherwise.
tsan_tbb() {  # DIR: prints the folder of an instrumented libtbb.so.12 built under DIR/_deps
  local deps="$1/_deps" version sha lib src
  version="$(dpkg-query -W -f='${Version}' libtbb-dev 2>/dev/null)"
  version="${version%%-*}"
  lib="$(find "$deps/tbb-build" -name libtbb.so.12 2>/dev/null | head -1)"
  if [ -n "$lib" ] && [ "$(cat "$deps/tbb-build/.version" 2>/dev/null)" = "$version" ]; then
    dirname "$lib"
    return
  fi
  # Debian's upstream tarball of that version (the source of libtbb-dev, checksum pinned).
  case "$version" in
    2021.8.0) sha=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef ;;
    *)
      echo "sanitize: no checksum for oneTBB '$version' (libtbb-dev): add it to tsan_tbb" >&2
      return 1
      ;;
  esac
  mkdir -p "$deps"
  src="$deps/oneTBB-$version"
  if [ ! -f "$src/CMakeLists.txt" ]; then
    /usr/bin/python3 - "http://deb.debian.org/debian/pool/main/o/onetbb/onetbb_$version.orig.tar.xz" \
                       "$sha" "$deps" <<'PY' >&2 || return 1
import hashlib, io, sys, tarfile, urllib.request
url, sha, out = sys.argv[1:]
data = urllib.request.urlopen(url, timeout=120).read()
if hashlib.sha256(data).hexdigest() != sha:
    sys.exit("sanitize: %s: checksum mismatch" % url)
tarfile.open(fileobj=io.BytesIO(data), mode="r:xz").extractall(out)
PY
  fi
  cmake -S "$src" -B "$deps/tbb-build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF \
        -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF > "$deps/tbb-configure.log" 2>&1 ||
    { cat "$deps/tbb-configure.log" >&2; return 1; }
  cmake --build "$deps/tbb-build" --target tbb -j"$jobs" > "$deps/tbb-build.log" 2>&1 ||
    { tail -30 "$deps/tbb-build.log" >&2; return 1; }
  echo "$version" > "$deps/tbb-build/.version"
  lib="$(find "$deps/tbb-build" -name libtbb.so.12 | head -1)"
  [ -n "$lib" ] || return 1
  dirname "$lib"
}

job_tsan() {
  local dir="$base-tsan" t0=$SECONDS c0 t1 c1 tbb="${LRP_TBB_TSAN_LIB:-}"
  c0=$(cpu)
  echo "sanitize: tsan (thread) in $dir"
  configure "$dir" thread || { failed+=("tsan: configure"); return; }
  if ! cmake --build "$dir" -j"$jobs" --target lrp_engine_tests lrp_texture_system_tests; then
    failed+=("tsan: build")
    return
  fi
  if [ "$tbb" = build ]; then
    tbb="$(tsan_tbb "$dir")" || { failed+=("tsan: instrumented libtbb"); return; }
  fi
  # Two groups of about equal time (under TSan on one CPU: the point evaluator's grey batches 18 s
  # and FastEngineThreads 4 s; its colour batches 11 s and the TextureSystem 16 s). The
  # parameterised tests' names end in "  # GetParam() = ...": the patterns do not anchor them.
  local -a groups=('^engine\.FastEngineThreads\.|^engine\.Models/PointEngine\.SameBitsWhateverTheBatch/grey'
                   '^engine\.Models/PointEngine\.SameBitsWhateverTheBatch/colour|^plugin\.TextureSystem\.ThreadsSeeTheSameTexture$')
  local tsan_options="halt_on_error=1:second_deadlock_stack=1:suppressions=$root/tools/tsan.supp:log_path=$dir/sanitizer-logs/tsan"
  if [ -n "$tbb" ]; then
    if ! LD_LIBRARY_PATH="$tbb" ldd "$dir/src/lrp_engine_tests" | grep -q "libtbb.so.12 => $tbb/"; then
      failed+=("tsan: the tests do not load $tbb/libtbb.so.12")
      return
    fi
    t1=$SECONDS c1=$(cpu)
    start_logs "$dir"
    LD_LIBRARY_PATH="$tbb" TSAN_OPTIONS="$tsan_options" \
      run_tests tsan "$dir" -R "${groups[0]}|${groups[1]}|^engine\.FastEngineDeterminism\."
  else
    # Each group pinned to one CPU of its own (TBB then starts no worker), both at once where
    # there are two CPUs, one after the other where there is one.
    local -a cpus pids=("" "") rcs=(0 0)
    read -r -a cpus <<< "$(/usr/bin/python3 -c 'import os; print(*sorted(os.sched_getaffinity(0)))')"
    t1=$SECONDS c1=$(cpu)
    start_logs "$dir"
    local before i
    before="$(ls "$dir/sanitizer-logs" 2>/dev/null | wc -l)"
    for i in 0 1; do
      TSAN_OPTIONS="$tsan_options" taskset -c "${cpus[$((i % ${#cpus[@]}))]}" \
        ctest --test-dir "$dir" --output-on-failure --no-tests=error -R "${groups[$i]}" > "$dir/tsan-group-$i.log" 2>&1 &
      pids[$i]=$!
      if ((${#cpus[@]} < 2)); then
        wait "${pids[$i]}" || rcs[$i]=$?
        pids[$i]=""
      fi
    done
    for i in 0 1; do
      if [ -n "${pids[$i]}" ]; then wait "${pids[$i]}" || rcs[$i]=$?; fi
      cat "$dir/tsan-group-$i.log"
      ((rcs[i] == 0)) || failed+=("tsan: ctest -R ${groups[$i]}")
    done
    if new_logs "$dir" "$before"; then failed+=("tsan: sanitizer reports"); fi
  fi
  show_logs "$dir"
  report tsan "$t0" "$t1" "$c0" "$c1"
}

# The whole script is read before it runs (a checkout or commit that rewrites it mid-run changes
# nothing).
main() {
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
}

main "$@"; exit $?
