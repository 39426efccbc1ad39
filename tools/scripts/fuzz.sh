#!/usr/bin/env bash
# libFuzzer on the scene loader and the --set parser (fuzz/, docs/reliability.md).
#   bash tools/scripts/fuzz.sh [SECONDS] [libFuzzer flags...]     default 60 s; e.g. 3600 for an hour
# Needs build-asan (tools/scripts/sanitize-and-fuzz.sh builds it). The corpus it grows is kept in
# build-asan/fuzz-corpus between runs; a crash, hang or oversized allocation is written to
# build-asan/fuzz-artifacts/ and the script fails: add the file to fuzz/regressions/.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
shift $(( $# > 0 ? 1 : 0 ))
fuzzer=build-asan/fuzz/efgsim_scene_fuzzer
[[ -x $fuzzer ]] || { echo "fuzz: $fuzzer not built (bash tools/scripts/sanitize-and-fuzz.sh)" >&2; exit 2; }
mkdir -p build-asan/fuzz-corpus build-asan/fuzz-artifacts
# -malloc_limit_mb: one allocation over 256 MiB is a finding (absurd sizes must be refused
# before they are allocated). -timeout: an input taking over 10 s is a hang.
log=build-asan/fuzz-last.log
status=0
"$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=256 \
  -max_len=16384 -dict=fuzz/scene.dict -print_final_stats=1 \
  -artifact_prefix=build-asan/fuzz-artifacts/ "$@" \
  build-asan/fuzz-corpus fuzz/seeds fuzz/regressions tests/bad_scenes >"$log" 2>&1 || status=$?
# The progress lines (NEW, REDUCE, pulse) stay in the log; the rest is shown.
grep -v -E '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse)' "$log" || true
if [[ $status -ne 0 ]] || compgen -G "build-asan/fuzz-artifacts/*" >/dev/null; then
  echo "fuzz: libFuzzer exited $status; findings (move each to fuzz/regressions/ once fixed):" >&2
  ls -l build-asan/fuzz-artifacts/ >&2
  exit 1
fi
echo "fuzz: ${seconds} s, no crash, hang, leak or oversized allocation"
