#!/usr/bin/env bash
# Are the paper scenes' outputs bit-identical between two efgsim binaries?
#
# Usage: tools/scripts/same-histories.sh REFERENCE [CURRENT]
#   REFERENCE  an efgsim binary, or a git ref (commit, branch, tag) that is built in a
#              temporary worktree (cmake + ccache, target efgsim only) and removed afterwards
#   CURRENT    the efgsim binary to check (default: ./build/tools/efgsim)
# Runs `efgsim run SCENE --out DIR` with both for every case below and compares every output
# file byte for byte (cmp). summary.json is compared without its two wall-clock entries
# ("wall_s", "steps_per_s"), which differ from run to run; everything else in it must match.
# Prints each case and what differs; exit 0 if all are identical, 1 if any differ, 2 on usage.
set -euo pipefail

if [[ $# -lt 1 || $# -gt 2 ]]; then
  sed -n '2,11p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
root=$(cd "$(dirname "$0")/../.." && pwd)
current=${2:-$root/build/tools/efgsim}
work=$(mktemp -d)
tree=""
cleanup() {
  if [[ -n $tree ]]; then git -C "$root" worktree remove --force "$tree" >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

reference=$1
if [[ ! -x $reference || -d $reference ]]; then
  # A git ref: build it in a temporary worktree.
  tree=$work/tree
  git -C "$root" worktree add --detach "$tree" "$reference" >/dev/null
  cmake -S "$tree" -B "$tree/build" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache >"$work/cmake.log" 2>&1 ||
    { cat "$work/cmake.log"; exit 2; }
  cmake --build "$tree/build" -j2 --target efgsim >"$work/build.log" 2>&1 ||
    { tail -30 "$work/build.log"; exit 2; }
  reference=$tree/build/tools/efgsim
fi
[[ -x $current ]] || { echo "not an executable: $current" >&2; exit 2; }

# Every case: a scene and its --set overrides. Paths are relative to the repository root.
cases=(
  "scenes/cantilever.toml"
  "scenes/cantilever.toml --set solver.linear=false"
  "scenes/flying_spaghetti.toml"
  "scenes/flying_spaghetti.toml --set solver.integrator=dopri5"
  "scenes/translational_joint.toml"
  "scenes/translational_joint.toml --set solver.dt=auto"
  "scenes/translational_joint.toml --set solver.integrator=dopri5"
  "scenes/translational_joint.toml --set solver.end_stop_integration=impulse"
  "scenes/translational_joint.toml --set solver.joint_mass=constant"
)

# summary.json without the wall-clock entries.
strip_clock() { grep -v -E '^ *"(wall_s|steps_per_s)":' "$1" || true; }

differ=0
n=0
cd "$root"
for c in "${cases[@]}"; do
  n=$((n + 1))
  read -r -a args <<<"$c"
  status=()
  for side in ref cur; do
    bin=$reference
    [[ $side == cur ]] && bin=$current
    out=$work/$n.$side
    set +e
    "$bin" run "${args[@]}" --out "$out" >"$out.log" 2>&1
    status+=("$?")
    set -e
  done
  problems=()
  [[ ${status[0]} == "${status[1]}" ]] || problems+=("exit status ${status[0]} vs ${status[1]}")
  ref_files=$(cd "$work/$n.ref" 2>/dev/null && ls) || ref_files=""
  cur_files=$(cd "$work/$n.cur" 2>/dev/null && ls) || cur_files=""
  [[ $ref_files == "$cur_files" ]] ||
    problems+=("files: [$(echo $ref_files)] vs [$(echo $cur_files)]")
  for f in $ref_files; do
    [[ -f $work/$n.cur/$f ]] || continue
    if [[ $f == summary.json ]]; then
      if ! cmp -s <(strip_clock "$work/$n.ref/$f") <(strip_clock "$work/$n.cur/$f"); then
        problems+=("$f: $(diff <(strip_clock "$work/$n.ref/$f") <(strip_clock "$work/$n.cur/$f") |
          grep '^[<>]' | head -4 | tr '\n' ' ' || true)")
      fi
    elif ! cmp -s "$work/$n.ref/$f" "$work/$n.cur/$f"; then
      # (cmp exits 1 when the files differ: not a failure of this script.)
      problems+=("$f: $(cmp "$work/$n.ref/$f" "$work/$n.cur/$f" 2>&1 | head -1 || true)")
    fi
  done
  if [[ ${#problems[@]} -eq 0 ]]; then
    echo "same    $c (exit ${status[0]}; $(echo $ref_files))"
  else
    differ=1
    echo "DIFFERS $c"
    for p in "${problems[@]}"; do echo "        $p"; done
  fi
done
if [[ $differ -eq 0 ]]; then echo "all $n cases bit-identical"; else echo "some cases differ"; fi
exit $differ
