#!/usr/bin/env bash
# Reproduces the runs behind docs/results/translational_joint.md (about half a minute).
# Usage: bash docs/results/translational_joint.sh [BUILD_DIR]   (outputs under out/joint/)
set -euo pipefail
build=${1:-build}
efgsim=$build/tools/efgsim
scene=scenes/translational_joint.toml
out=out/joint
run() {  # name, then --set arguments
  local name=$1
  shift
  echo "== $name"
  "$efgsim" run "$scene" --out "$out/$name" --set solver.output_dt=0.005 "$@" | grep -E "contact|E_total"
}
run exact
run constant-mass --set solver.joint_mass=constant
run dt5e-4 --set solver.dt=5e-4
for k in 1e8 1e10 1e11; do run "k$k" --set joint.B.end_stop.stiffness=$k; done
echo
echo "Slider point B (the end of beam M) against the exact run at dt = 5e-4:"
"$build/tools/history_compare" "$out"/{dt5e-4,exact,constant-mass,k1e8,k1e10,k1e11}/history.csv \
  --labels "exact at dt = 5e-4 (reference),exact at dt = 1e-3 (the scene),constant M (the paper),k = 1e8,k = 1e10,k = 1e11" \
  --x M.end.x --y M.end.y --at 1,1.35,2,3
