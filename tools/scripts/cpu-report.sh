#!/usr/bin/env bash
# The measurements issues 17 and 20 ask for on every kind of CPU this project's machines have,
# in one command, as markdown on stdout (docs/results/performance.md holds them per CPU):
#   bash tools/scripts/cpu-report.sh [build-dir] [runs]
# - the CPU (lscpu's model name) and its core count;
# - issue 20's targets: `efgsim_bench` on the four target benchmarks, `runs` runs of five
#   repetitions each (default 3), the medians of each run;
# - where the EFG and the joint step go: `perf record` on the issue's command (the flying
#   spaghetti to t = 60) and on `BM_JointStepFree`, the top symbols (needs linux-perf; skipped
#   with a note without it);
# - issue 17's pipeline: `efgsim_bench_render 90` alternating --gl egl and --gl osmesa, `runs`
#   times each; each run interleaves three runs of ffmpeg alone with three of the pipeline and
#   gives the medians and the median share (pipeline / alone) of the pairs, with its range.
# Run it on an idle machine from a Release build: nothing else should compete for the cores.
set -euo pipefail

build="${1:-build}"
runs="${2:-3}"
bench="$build/tools/efgsim_bench"
render="$build/tools/efgsim_bench_render"
efgsim="$build/tools/efgsim"
for tool in "$bench" "$render" "$efgsim"; do
  if [[ ! -x "$tool" ]]; then
    echo "cpu-report: $tool not found: build first (cmake -S . -B $build && cmake --build $build -j2)" >&2
    exit 2
  fi
done
if ! [[ "$runs" =~ ^[1-9][0-9]?$ ]]; then
  echo "cpu-report: runs must be 1..99, not '$runs'" >&2
  exit 2
fi
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

model="$(lscpu | sed -n 's/^Model name: *//p' | head -n 1)"
echo "# CPU report: $model, $(nproc) cores, $(date -u +%Y-%m-%d)"
echo
echo "## Issue 20: the RK4 step (steps/s, median of five repetitions per run)"
echo
filter='BM_SpaghettiRk4Step$|BM_SpaghettiRk4StepFem|BM_JointStepFree$|BM_JointStepFreeConstantMass'
echo "Command: \`$bench --benchmark_filter='$filter' --benchmark_repetitions=5 --benchmark_report_aggregates_only=true\`"
echo
echo "| run | EFG spaghetti (200k) | FEM spaghetti (250k) | joint, stop free (120k) | joint, constant mass |"
echo "|---|---:|---:|---:|---:|"
for ((r = 1; r <= runs; ++r)); do
  "$bench" --benchmark_filter="$filter" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true >"$scratch/bench.txt" 2>&1
  rate() {
    sed -n "s/^$1_median .*items_per_second=\([0-9.]*[kM]*\)\/s.*/\1/p" "$scratch/bench.txt"
  }
  echo "| $r | $(rate BM_SpaghettiRk4Step) | $(rate BM_SpaghettiRk4StepFem) | $(rate BM_JointStepFree) | $(rate BM_JointStepFreeConstantMass) |"
done
echo

echo "## Where the steps go (perf, share of samples)"
echo
if command -v perf >/dev/null 2>&1; then
  top() {  # the report whole into a file first: `head` closing a pipe would stop the script
    perf report -i "$1" --stdio --sort symbol >"$1.txt" 2>/dev/null || true
    grep -v '^#' "$1.txt" | grep -v '^$' | head -n 12 |
      sed -E 's/[[:space:]]+-[[:space:]]+-[[:space:]]*$//; s/^ *([0-9.]+%) +\[.\] +(.*)$/| \1 | `\2` |/' || true
  }
  echo "EFG: \`perf record $efgsim run scenes/flying_spaghetti.toml --set solver.t_end=60 --out DIR\`"
  echo
  echo "| share | symbol |"
  echo "|---:|---|"
  perf record -q -o "$scratch/efg.data" "$efgsim" run scenes/flying_spaghetti.toml \
    --set solver.t_end=60 --out "$scratch/run" >/dev/null 2>&1
  top "$scratch/efg.data"
  echo
  echo "Joint: \`perf record $bench --benchmark_filter='BM_JointStepFree\$' --benchmark_min_time=3\`"
  echo
  echo "| share | symbol |"
  echo "|---:|---|"
  perf record -q -o "$scratch/joint.data" "$bench" --benchmark_filter='BM_JointStepFree$' \
    --benchmark_min_time=3 >/dev/null 2>&1
  top "$scratch/joint.data"
else
  echo "perf not found (Debian: apt-get install linux-perf): no profile."
fi
echo

echo "## Issue 17: the movie pipelines at 1280x720 (frames/s; share of ffmpeg alone)"
echo
echo "Command: \`$render 90 --gl egl|osmesa --pairs 3\`, alternating; medians of three pairs"
echo
echo "| run | gl | draw+read | MP4 ffmpeg alone | MP4 pipeline | share (90 %), range | WebM alone | WebM pipeline | share, range |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|"
for ((r = 1; r <= runs; ++r)); do
  for gl in egl osmesa; do
    "$render" 90 --gl "$gl" --pairs 3 >"$scratch/render.txt" 2>&1 || {
      echo "| $r | $gl | failed: $(tail -n 1 "$scratch/render.txt") |"
      continue
    }
    fps() { sed -n "s/^$1 *\([0-9.]*\) frames\/s.*/\1/p" "$scratch/render.txt" | head -n 1; }
    draw="$(fps 'draw+read only')"
    mp4a="$(fps 'MP4  ffmpeg alone')" mp4p="$(fps 'MP4  pipeline')"
    webma="$(fps 'WebM ffmpeg alone')" webmp="$(fps 'WebM pipeline')"
    share() {
      sed -n "s/^$1 *[0-9.]* frames\/s (\([0-9]*\) % of its ffmpeg alone: the median of the pairs' shares, range \([0-9-]*\) %.*/\1 %, \2 %/p" \
        "$scratch/render.txt" | head -n 1
    }
    echo "| $r | $gl | $draw | $mp4a | $mp4p | $(share 'MP4  pipeline') | $webma | $webmp | $(share 'WebM pipeline') |"
  done
done
