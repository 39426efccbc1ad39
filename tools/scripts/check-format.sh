#!/usr/bin/env bash
# The project's C++ layout (.clang-format: Google style, 100 columns), checked over every tracked
# source file: lists each file that clang-format would change and exits 1. Part of the README's
# test command (CI). To reformat: bash tools/scripts/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/../.."
CLANG_FORMAT=${CLANG_FORMAT:-clang-format-14}
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files -- '*.cpp' '*.hpp' '*.h')
else  # a copy without git: the project's own folders
  mapfile -t files < <(find engine io render tools tests fuzz -name '*.cpp' -o -name '*.hpp' -o -name '*.h' | sort)
fi
if [[ ${1:-} == --fix ]]; then
  "$CLANG_FORMAT" -i -- "${files[@]}"
  exit 0
fi
command -v "$CLANG_FORMAT" >/dev/null || { echo "check-format: $CLANG_FORMAT not found" >&2; exit 2; }
# 32 files per clang-format, two at a time; each file it would change is named in a
# "FILE:LINE:COL: error: code should be clang-formatted" line.
report=$(mktemp)
trap 'rm -f "$report"' EXIT
status=0
printf '%s\0' "${files[@]}" |
  xargs -0 -n 32 -P 2 "$CLANG_FORMAT" --dry-run --Werror -- >/dev/null 2>"$report" || status=$?
mapfile -t bad < <(sed -n 's/^\(.*\):[0-9]*:[0-9]*: error: code should be clang-formatted.*/\1/p' \
  "$report" | sort -u)
if ((status != 0 && ${#bad[@]} == 0)); then  # failed for another reason: say it
  cat "$report" >&2
  echo "check-format: $CLANG_FORMAT failed (status $status)" >&2
  exit 2
fi
if ((${#bad[@]})); then
  printf 'check-format: not formatted as .clang-format says: %s\n' "${bad[@]}" >&2
  echo "check-format: run  bash tools/scripts/check-format.sh --fix  and commit" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted"
