#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Compares two lrpnoise binaries on models, as docs/engine.md's speed tables were measured:
#   bash tools/bench_compare.sh BEFORE AFTER MODEL.lrp... [-- extra bench options]
# A model given as OLD.lrp=NEW.lrp is read by BEFORE from OLD and by AFTER from NEW: the same
# example analysed by each build at its defaults, where the model format or the analysis changed.
# For each model, one markdown row: 2 threads (the binaries alternately, best of 3 runs of 1.5 s)
# and 1 thread (both binaries at the same time, one per core, median of 3 rounds: on a VM whose
# speed drifts, runs side by side see the same machine). Run it on an otherwise idle machine.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 BEFORE AFTER MODEL.lrp... [-- bench options]" >&2
  exit 2
fi
before=$1 after=$2
shift 2
models=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do models+=("$1"); shift; done
[ $# -gt 0 ] && shift
extra=("$@")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mpix() { python3 -c 'import json,sys; print(json.loads(sys.stdin.read().splitlines()[-1])["mpix_per_s"])'; }
echo "| model | 2 threads before | after | x | 1 thread before | after | x |"
echo "|---|---|---|---|---|---|---|"
for pair in "${models[@]}"; do
  m=${pair%%=*} n=${pair#*=}
  a2=(); b2=(); a1=(); b1=()
  for _ in 1 2 3; do
    a2+=("$("$before" bench "$m" --threads 2 --seconds 1.5 "${extra[@]}" | mpix)")
    b2+=("$("$after" bench "$n" --threads 2 --seconds 1.5 "${extra[@]}" | mpix)")
    "$before" bench "$m" --threads 1 --seconds 1.5 "${extra[@]}" > "$tmp/a" &
    pa=$!
    "$after" bench "$n" --threads 1 --seconds 1.5 "${extra[@]}" > "$tmp/b" &
    pb=$!
    wait "$pa" "$pb"
    a1+=("$(mpix < "$tmp/a")") b1+=("$(mpix < "$tmp/b")")
  done
  python3 - "$(basename "$m" .lrp)" "${a2[*]}" "${b2[*]}" "${a1[*]}" "${b1[*]}" <<'PY'
import statistics as st, sys
name = sys.argv[1]
a2, b2, a1, b1 = ([float(x) for x in arg.split()] for arg in sys.argv[2:6])
ratio1 = st.median([b / a for a, b in zip(a1, b1)])
print("| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |" % (name, max(a2), max(b2), max(b2) / max(a2),
                                                          st.median(a1), st.median(b1), ratio1))
PY
done
