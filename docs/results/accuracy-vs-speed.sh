#!/usr/bin/env bash
# The studies behind docs/results/accuracy-vs-speed.md (about 6 minutes on 2 cores). Each
# writes out/studies/NAME/study.md, study.csv and charts.
set -euo pipefail
cd "$(dirname "$0")/../.."
E=./build/tools/efgsim
O=out/studies
J="--jobs 2"

# Cantilever (static): EFG against FEM over node counts, against the closed form.
$E study scenes/cantilever.toml -o $O/cantilever $J \
  --vary beam.cantilever.discretization.method=efg,fem --vary beam.cantilever.discretization.nodes=11,21,41,81,161,321 \
  --set beam.cantilever.discretization.support=2.5h --metric cantilever.end.v --metric cantilever.end.phi
$E study scenes/cantilever.toml -o $O/cantilever_support $J \
  --vary beam.cantilever.discretization.support=2.5h,4h,6h --vary beam.cantilever.discretization.gauss=3,5 \
  --vary beam.cantilever.discretization.nodes=11,21,41,81 --metric cantilever.end.v

# Flying spaghetti: a converged reference (t = 0..5), then space and time together.
SM="--metric spaghetti.end.x@5 --metric rms:spaghetti.end.y"
$E study scenes/flying_spaghetti.toml -o $O/spaghetti_ref $J --no-plots \
  --vary beam.spaghetti.discretization.method=efg,fem --vary beam.spaghetti.discretization.nodes=81,161,321 \
  --set solver.t_end=5 solver.dt=5e-5 $SM
$E study scenes/flying_spaghetti.toml -o $O/spaghetti $J --reference $O/spaghetti_ref/cases/case_0002 \
  --vary beam.spaghetti.discretization.method=efg,fem --vary beam.spaghetti.discretization.nodes=11,21,41,81 \
  --vary solver.dt=4e-3,2e-3,1e-3,5e-4,2.5e-4 --set solver.t_end=5 $SM
# RK4 against Dormand-Prince at the paper's discretization (time error only).
$E study scenes/flying_spaghetti.toml -o $O/spaghetti_time_ref --no-plots --vary solver.dt=6.25e-5 --set solver.t_end=5 $SM
$E study scenes/flying_spaghetti.toml -o $O/spaghetti_rk4 $J --reference $O/spaghetti_time_ref/cases/case_0000 \
  --vary solver.dt=4e-3,2e-3,1e-3,5e-4,2.5e-4 --set solver.t_end=5 $SM
$E study scenes/flying_spaghetti.toml -o $O/spaghetti_dopri5 $J --reference $O/spaghetti_time_ref/cases/case_0000 \
  --vary solver.rtol=1e-4,1e-6,1e-8,1e-10 --set solver.t_end=5 solver.integrator=dopri5 solver.atol=1e-12 $SM

# Translational joint: space (to t = 1.4, before and at the first contact), then time and the
# end-stop integration at the paper's discretization (to t = 1.5, through the first contacts).
JM="--metric contact1 --metric B.xi@1.0 --metric rms:B.xi"
$E study scenes/translational_joint.toml -o $O/joint_space $J \
  --vary beam.M.discretization.nodes=5,9,17 --vary beam.N.discretization.nodes=9,17,33,65 \
  --set solver.t_end=1.4 solver.dt=1.25e-4 $JM
$E study scenes/translational_joint.toml -o $O/joint_slider $J --reference $O/joint_space/cases/case_0011 \
  --vary beam.M.discretization.method=efg,fem --vary beam.M.discretization.nodes=5,9,33 \
  --set solver.t_end=1.4 solver.dt=1.25e-4 beam.N.discretization.nodes=65 $JM
TM="--metric contact1 --metric B.xi@1.45 --metric rms:B.xi"
$E study scenes/translational_joint.toml -o $O/joint_time_ref --no-plots --vary solver.dt=3.125e-5 --set solver.t_end=1.5 $TM
$E study scenes/translational_joint.toml -o $O/joint_time $J --reference $O/joint_time_ref/cases/case_0000 \
  --vary solver.end_stop_integration=substeps,impulse --vary solver.dt=4e-3,2e-3,1e-3,5e-4,2.5e-4,1.25e-4 \
  --set solver.t_end=1.5 $TM
