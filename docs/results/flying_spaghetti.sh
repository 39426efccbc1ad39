#!/usr/bin/env bash
# Reproduces the runs behind docs/results/flying_spaghetti.md (about a minute on one core).
# Usage: bash docs/results/flying_spaghetti.sh [BUILD_DIR]   (outputs under out/spaghetti/)
set -euo pipefail
build=${1:-build}
efgsim=$build/tools/efgsim
scene=scenes/flying_spaghetti.toml
out=out/spaghetti
d=beam.spaghetti.discretization
run() {  # name method nodes support gauss dt
  "$efgsim" run "$scene" --out "$out/$1" --shapes 0,2.5,5,7.5,10,12.5,15 \
    --set solver.output_dt=0.01 --set "$d.method=$2" --set "$d.nodes=$3" \
    --set "$d.cells=$(($3 - 1))" --set "$d.support=$4" --set "$d.gauss=$5" --set "solver.dt=$6"
}
run efg11-g3 efg 11 5 3 1e-3        # the paper's EFG run
run efg11-g7 efg 11 5 7 1e-3        # the paper's 7-point variant
run fem11 fem 11 1 3 1e-3           # FEM at the paper's resolution (10 elements)
run efg21 efg 21 2.5 3 5e-4
run efg41 efg 41 1.25 3 2.5e-4
run efg81 efg 81 0.625 3 1.25e-4
run fem21 fem 21 1 3 5e-4
run fem41 fem 41 1 3 2.5e-4
run fem81 fem 81 1 3 1.25e-4
run fem161 fem 161 1 3 6.25e-5      # the converged reference
"$build/tools/history_compare" "$out"/{fem161,efg81,efg41,efg21,efg11-g3,efg11-g7,fem81,fem41,fem21,fem11}/history.csv \
  --labels "FEM 161 (reference),EFG 81,EFG 41,EFG 21,EFG 11 3-pt (paper),EFG 11 7-pt (paper),FEM 81,FEM 41,FEM 21,FEM 11 (paper)" \
  --x spaghetti.end.x --y spaghetti.end.y --at 2.5,5,10,15
