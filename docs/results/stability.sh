#!/usr/bin/env bash
# Reproduces the measured stability limits of docs/stability.md: for each paper scene, the
# limit estimated at t = 0 (summary.json: stable_dt_at_start) against the largest fixed dt
# whose whole run completes (no blow-up, no energy created), found by bisection (relative
# width 1e-3). About a minute; the joint with sub-steps is the slow one (large base steps
# sub-step more). Bisection assumes monotone stability: docs/stability.md says where it is not.
# Usage: bash docs/results/stability.sh [BUILD_DIR]   (outputs under out/stability/)
set -euo pipefail
build=${1:-build}
efgsim=$build/tools/efgsim
out=out/stability
cantilever=(--set solver.kind=dynamic --set solver.t_end=500 --set beam.cantilever.rhoA=12
            --set beam.cantilever.rhoI=100)
runs() {  # scene, dt, extra --set arguments: exit status of the whole run
  local scene=$1 dt=$2
  shift 2
  "$efgsim" run "scenes/$scene.toml" --out "$out/probe" --set "solver.dt=$dt" "$@" >/dev/null 2>&1
}
bisect() {  # name, scene, extra arguments
  local name=$1 scene=$2
  shift 2
  "$efgsim" run "scenes/$scene.toml" --out "$out/$name" --set solver.t_end=1e-9 "$@" >/dev/null 2>&1 || true
  local est
  est=$(grep -o '"stable_dt_at_start": [0-9.e+-]*' "$out/$name/summary.json" | awk '{print $2}')
  local lo hi mid
  lo=$(awk -v e="$est" 'BEGIN{printf "%.10g", 0.5 * e}')
  hi=$(awk -v e="$est" 'BEGIN{printf "%.10g", 2.0 * e}')
  runs "$scene" "$lo" "$@" || { echo "$name: unstable at half the estimate"; return; }
  while awk -v l="$lo" -v h="$hi" 'BEGIN{exit !(h / l - 1 > 1e-3)}'; do
    mid=$(awk -v l="$lo" -v h="$hi" 'BEGIN{printf "%.10g", sqrt(l * h)}')
    if runs "$scene" "$mid" "$@"; then lo=$mid; else hi=$mid; fi
  done
  awk -v n="$name" -v e="$est" -v l="$lo" -v h="$hi" \
    'BEGIN{printf "%-28s estimate %.5g  measured %.5g .. %.5g  (measured / estimate %.4f)\n", n, e, l, h, l / e}'
}
mkdir -p "$out"
bisect cantilever-dynamic cantilever "${cantilever[@]}"
bisect flying-spaghetti flying_spaghetti
bisect joint-substeps translational_joint
bisect joint-impulse translational_joint --set solver.end_stop_integration=impulse
