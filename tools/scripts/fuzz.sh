#!/usr/bin/env bash
# libFuzzer on the scene loader and the --set parser, the view's HTTP request parser, the inspect
# command language, checkpoint loading, the study's --vary/--metric and files, and compare's PNG
# reader (fuzz/, docs/reliability.md, docs/view.md).
#   bash tools/scripts/fuzz.sh [SECONDS] [libFuzzer flags...]     default 60 s in all, shared
#   equally by the targets run (CI: 10 s each for the six); e.g. 3600.
#   EFGSIM_FUZZ_ONLY=scene|http|inspect|checkpoint|study|png runs one, for all of SECONDS.
# Needs build-asan (tools/scripts/sanitize-and-fuzz.sh builds it). The corpus each grows is kept
# in build-asan/fuzz-corpus (scene) and build-asan/fuzz-corpus-NAME between runs; a crash, hang
# or oversized allocation is written to build-asan/fuzz-artifacts/ and the script fails: add the
# file to fuzz/regressions/ (scene) or fuzz/NAME_seeds/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds=${1:-60}
shift $(( $# > 0 ? 1 : 0 ))
only=${EFGSIM_FUZZ_ONLY:-}
targets=(scene http inspect checkpoint study png)
[[ -z $only ]] && seconds=$(( seconds / ${#targets[@]} ))  # the targets share the time
mkdir -p build-asan/fuzz-artifacts
for t in "${targets[@]}"; do mkdir -p "build-asan/fuzz-corpus$([[ $t == scene ]] || echo "-$t")"; done

# run_fuzzer NAME BINARY DICT MAX_LEN CORPUS... : one libFuzzer run, its log in build-asan/.
run_fuzzer() {
  local name=$1 fuzzer=$2 dict=$3 max_len=$4
  shift 4
  [[ -x $fuzzer ]] || { echo "fuzz: $fuzzer not built (bash tools/scripts/sanitize-and-fuzz.sh)" >&2; exit 2; }
  # -malloc_limit_mb: one allocation over 256 MiB is a finding (absurd sizes must be refused
  # before they are allocated; MALLOC_MB=... for a target whose documented maximum is that).
  # -timeout: an input taking over 10 s is a hang.
  local log=build-asan/fuzz-last-$name.log status=0
  "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb="${MALLOC_MB:-256}" \
    -max_len="$max_len" -dict="$dict" -print_final_stats=1 \
    -artifact_prefix=build-asan/fuzz-artifacts/"$name"- "${extra[@]}" "$@" >"$log" 2>&1 || status=$?
  # The progress lines (NEW, REDUCE, pulse) stay in the log; the rest is shown.
  grep -v -E '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse)' "$log" || true
  if [[ $status -ne 0 ]] || compgen -G "build-asan/fuzz-artifacts/$name-*" >/dev/null; then
    echo "fuzz: $name: libFuzzer exited $status; findings (move each to the corpus once fixed):" >&2
    ls -l build-asan/fuzz-artifacts/ >&2
    exit 1
  fi
  echo "fuzz: $name: ${seconds} s, no crash, hang, leak or oversized allocation"
}

extra=("$@")
if [[ -z $only || $only == scene ]]; then
  run_fuzzer scene build-asan/fuzz/efgsim_scene_fuzzer fuzz/scene.dict 16384 \
    build-asan/fuzz-corpus fuzz/seeds fuzz/regressions tests/bad_scenes
fi
if [[ -z $only || $only == http ]]; then
  # 40000 bytes: past the default limits (8 KiB request line, 16 KiB of headers).
  run_fuzzer http build-asan/fuzz/efgsim_http_fuzzer fuzz/http.dict 40000 \
    build-asan/fuzz-corpus-http fuzz/http_seeds
fi
# The inspect command language on a session of the joint scene: 16 lines of 1 KiB at most.
if [[ -z $only || $only == inspect ]]; then
  run_fuzzer inspect build-asan/fuzz/efgsim_inspect_fuzzer fuzz/inspect.dict 4096 \
    build-asan/fuzz-corpus-inspect fuzz/inspect_seeds
fi
# A checkpoint of the joint scene is about 20 KB.
if [[ -z $only || $only == checkpoint ]]; then
  run_fuzzer checkpoint build-asan/fuzz/efgsim_checkpoint_fuzzer fuzz/checkpoint.dict 65536 \
    build-asan/fuzz-corpus-checkpoint fuzz/checkpoint_seeds
fi
if [[ -z $only || $only == study ]]; then
  run_fuzzer study build-asan/fuzz/efgsim_study_fuzzer fuzz/study.dict 8192 \
    build-asan/fuzz-corpus-study fuzz/study_seeds
fi
# The reader's own limit is 8192 x 8192 pixels, 256 MiB of RGBA (render/png_read.hpp), which
# libFuzzer's limit counts as a finding at exactly 256: 16 MiB above it, anything beyond is one.
if [[ -z $only || $only == png ]]; then
  MALLOC_MB=272 run_fuzzer png build-asan/fuzz/efgsim_png_fuzzer fuzz/png.dict 16384 \
    build-asan/fuzz-corpus-png fuzz/png_seeds
fi
