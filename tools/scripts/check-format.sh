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
bad=()
for f in "${files[@]}"; do
  if ! "$CLANG_FORMAT" --dry-run --Werror -- "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
if ((${#bad[@]})); then
  printf 'check-format: not formatted as .clang-format says: %s\n' "${bad[@]}" >&2
  echo "check-format: run  bash tools/scripts/check-format.sh --fix  and commit" >&2
  exit 1
fi
echo "check-format: ${#files[@]} files formatted"
