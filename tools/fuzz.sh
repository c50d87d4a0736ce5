#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The libFuzzer targets of tests/fuzz (clang, ASan + UBSan, LRP_BUILD_FUZZERS).
#   bash tools/fuzz.sh ci                    build, replay the committed corpus, then fuzz each
#                                            target for LRP_FUZZ_SECONDS (default 10) seconds,
#                                            two targets at a time
#   bash tools/fuzz.sh long SECONDS [T...]   fuzz each target (default: all) for SECONDS; new inputs
#                                            are kept in BUILD/corpus/T, crashes in BUILD/crashes
#   bash tools/fuzz.sh replay                run every committed seed once
# Each run prints the executions per target; any crash, leak, sanitizer report, 10-second hang or
# 2 GiB of memory fails the script, and the input that did it is saved and named.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${LRP_BUILD_DIR:-$root/build}-fuzz"
mode="${1:-ci}"
targets=(fuzz_model fuzz_plugin_name fuzz_view_text fuzz_example)

if ! command -v clang++ > /dev/null; then
  echo "fuzz: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev)" >&2
  exit 1
fi
mkdir -p "$build"
[ -f "$build/.gitignore" ] || echo "*" > "$build/.gitignore"  # beside build/, ignored as it is
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLRP_BUILD_FUZZERS=ON -DLRP_BUILD_TESTS=OFF -DLRP_BUILD_OIIO_PLUGIN=OFF \
  -DPython3_EXECUTABLE=/usr/bin/python3 > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log" >&2; exit 1; }
cmake --build "$build" -j2 --target "${targets[@]}"

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
mkdir -p "$build/crashes"
common=(-timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 "-artifact_prefix=$build/crashes/")

# fuzz TARGET SECONDS CORPUS_OUT: prints "TARGET: N executions, ok" or fails.
fuzz() {
  local t="$1" seconds="$2" out="$3" log
  log="$build/$t.log"
  mkdir -p "$out"
  if ! "$build/tests/fuzz/$t" "${common[@]}" -max_total_time="$seconds" "$out" "$root/tests/fuzz/corpus/$t" \
    > "$log" 2>&1; then
    grep -E "ERROR|SUMMARY|Test unit written" "$log" >&2 || tail -20 "$log" >&2
    echo "fuzz: $t FAILED (log $log, inputs in $build/crashes)" >&2
    return 1
  fi
  echo "fuzz: $t: $(sed -n 's/^stat::number_of_executed_units: *//p' "$log") executions in ${seconds} s, no finding"
}

replay() {
  local t
  for t in "${targets[@]}"; do
    "$build/tests/fuzz/$t" "${common[@]}" -runs=0 "$root/tests/fuzz/corpus/$t" > "$build/$t.replay.log" 2>&1 ||
      { tail -20 "$build/$t.replay.log" >&2; echo "fuzz: replay of $t FAILED" >&2; return 1; }
    echo "fuzz: $t: $(ls "$root/tests/fuzz/corpus/$t" | wc -l) committed seeds replayed"
  done
}

case "$mode" in
  ci)
    replay
    scratch="$(mktemp -d)"
    trap 'rm -rf "$scratch"' EXIT
    # Two targets at a time (each libFuzzer process is one thread; the machine has two cores):
    # every target still gets its seconds, in half the wall time.
    pids=()
    for t in "${targets[@]}"; do
      fuzz "$t" "${LRP_FUZZ_SECONDS:-10}" "$scratch/$t" &
      pids+=($!)
      if ((${#pids[@]} == 2)); then
        wait "${pids[0]}" || status=1
        wait "${pids[1]}" || status=1
        pids=()
      fi
    done
    for p in "${pids[@]}"; do wait "$p" || status=1; done
    exit "${status:-0}"
    ;;
  long)
    seconds="${2:?usage: tools/fuzz.sh long SECONDS [TARGET...]}"
    shift 2
    (($#)) && targets=("$@")
    for t in "${targets[@]}"; do fuzz "$t" "$seconds" "$build/corpus/$t"; done
    ;;
  replay) replay ;;
  *)
    echo "usage: $0 ci | long SECONDS [TARGET...] | replay" >&2
    exit 2
    ;;
esac
