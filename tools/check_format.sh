#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The C++ sources against .clang-format (the test layout.clang_format): every tracked .cpp and .h
# but the two shading-language files (osl/lrp_eval.h is OSL, mirror/lrp_shared.h the subset GLSL
# and OSL share), through clang-format 14 (Debian 12's; another version formats otherwise).
#   bash tools/check_format.sh [ROOT [CLANG_FORMAT]]         prints each file that differs, fails
#   bash tools/check_format.sh --fix [ROOT [CLANG_FORMAT]]   formats them in place
set -euo pipefail
fix=0
if [ "${1:-}" = --fix ]; then fix=1; shift; fi
root="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
format="${2:-clang-format}"
cd "$root"
if ! "$format" --version | grep -q "version 14\."; then
  echo "check_format: $format is not clang-format 14 ($("$format" --version))" >&2
  exit 1
fi
# Tracked files, and new ones not ignored; a tree without git: every file under the sources.
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard -- '*.cpp' '*.h' | sort -u)
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.h' \) -print | sed 's|^\./||' | sort)
fi
checked=()
for f in "${files[@]}"; do
  case "$f" in osl/lrp_eval.h | mirror/lrp_shared.h | build*/*) continue ;; esac
  [ -f "$f" ] && checked+=("$f")
done
# One clang-format process for every file (a process per file took 7 s).
if ((fix)); then
  "$format" -i "${checked[@]}"
elif ! report="$("$format" --dry-run --Werror "${checked[@]}" 2>&1)"; then
  # Its findings are FILE:LINE:COLUMN: error: ...; each file once.
  printf '%s\n' "$report" | sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: error: .*/\1/p' | sort -u |
    sed 's/^/check_format: not formatted (bash tools\/check_format.sh --fix): /' >&2
  exit 1
fi
echo "check_format: ${#checked[@]} files $( ((fix)) && echo formatted || echo "as .clang-format says")"
