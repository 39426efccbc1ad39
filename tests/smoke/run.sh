#!/usr/bin/env bash
# Smoke steps for CI (.ci/run, after the test suite): a scripted `efgsim inspect` session and
# its exit statuses, `efgsim compare` on real renders (0 same, 1 changed, 2 error), studies,
# garbage commands and hostile output paths (output_paths.sh). No pixel goldens: the
# references are rendered here, by the binary under test.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${1:-build}
EFGSIM="$BUILD/tools/efgsim"
OUT=$(mktemp -d)
BEFORE=$(ls -A)  # the smoke steps write nothing into the tree
trap 'rm -rf "$OUT"' EXIT
fail() { echo "smoke: FAILED: $*" >&2; exit 1; }
expect_status() {  # expect_status WANT CMD...
  local want=$1; shift
  set +e; "$@" >"$OUT/stdout" 2>"$OUT/stderr"; local got=$?; set -e
  [ "$got" = "$want" ] || { cat "$OUT/stderr" >&2; fail "exit $got, expected $want: $*"; }
}
SCENE=scenes/translational_joint.toml

# 1. The scripted session: the three printed states (at the contact, after back, after load)
#    are identical to the last digit, and the snapshot and checkpoint exist.
sed "s|OUT/|$OUT/|g" tests/smoke/joint.inspect >"$OUT/joint.inspect"
expect_status 0 "$EFGSIM" inspect "$SCENE" --script "$OUT/joint.inspect"
grep '^{' "$OUT/stdout" >"$OUT/states"
[ "$(wc -l <"$OUT/states")" = 3 ] || fail "expected 3 JSON states, got $(wc -l <"$OUT/states")"
[ "$(sort -u "$OUT/states" | wc -l)" = 1 ] || fail "back/load did not restore the state exactly"
grep -q '"contact"' "$OUT/states" || fail "no joint in the state"
for f in contact.json contact.png after_set.png; do [ -s "$OUT/$f" ] || fail "missing $f"; done
echo "smoke: inspect script ok (state after back and load identical to the checkpoint)"

# 2. Errors in a script stop it with the line number and status 2; piped input works too.
printf 'step 2\nstate\nuntil 99\nstep\n' >"$OUT/bad.inspect"
expect_status 2 "$EFGSIM" inspect "$SCENE" --script "$OUT/bad.inspect"
grep -q "bad.inspect:3: until: T = 99 lies beyond t_end" "$OUT/stderr" || fail "no line number: $(cat "$OUT/stderr")"
printf 'step 3\nfrobnicate\n' >"$OUT/bad2.inspect"
set +e; "$EFGSIM" inspect "$SCENE" <"$OUT/bad2.inspect" >/dev/null 2>"$OUT/stderr"; got=$?; set -e
[ "$got" = 2 ] && grep -q "<stdin>:2: unknown command 'frobnicate'" "$OUT/stderr" || fail "piped error: $got $(cat "$OUT/stderr")"
printf 'load %s/nothing.json\n' "$OUT" >"$OUT/bad3.inspect"
expect_status 2 "$EFGSIM" inspect "$SCENE" --script "$OUT/bad3.inspect"
printf 'snap %s/no/such/dir/x.png\n' "$OUT" >"$OUT/bad4.inspect"
expect_status 1 "$EFGSIM" inspect "$SCENE" --script "$OUT/bad4.inspect"
echo "smoke: inspect errors ok (status 2 with line numbers, 1 for an unwritable snapshot)"

# 3. Image regression: the same frames match, EI + 1 % differs, a missing image is an error.
expect_status 0 "$EFGSIM" render "$SCENE" --at 1.35,2.07 -o "$OUT/ref"
expect_status 0 "$EFGSIM" render "$SCENE" --at 1.35,2.07 -o "$OUT/same"
expect_status 0 "$EFGSIM" render "$SCENE" --at 1.35,2.07 -o "$OUT/stiffer" --set beam.M.EI=50.5 beam.N.EI=50.5
expect_status 0 "$EFGSIM" compare "$OUT/ref" "$OUT/same"
expect_status 1 "$EFGSIM" compare "$OUT/ref" "$OUT/stiffer" --diff "$OUT/diff"
[ -s "$OUT/diff/t_1.35.png" ] || fail "no diff image"
rm "$OUT/same/t_2.07.png"
expect_status 2 "$EFGSIM" compare "$OUT/ref" "$OUT/same"
echo "smoke: compare ok (0 same, 1 for EI + 1 %, 2 for a missing image)"

# 4. Studies: in parallel here, as --plan commands through GNU Parallel, merged by --collect;
#    a bad --vary value is refused before any case runs.
CANT=scenes/cantilever.toml
expect_status 0 "$EFGSIM" study "$CANT" --vary beam.cantilever.discretization.method=efg,fem \
  --vary beam.cantilever.discretization.nodes=11,21,41 --set beam.cantilever.discretization.support=250 \
  --metric cantilever.end.v --metric cantilever.end.phi --jobs 2 -o "$OUT/study"
for f in study.csv study.md study.json; do [ -s "$OUT/study/$f" ] || fail "study: missing $f"; done
# Chart names are numbered by the metric's place (docs/studies.md): the one metric's Pareto chart.
charts=("$OUT"/study/pareto_1_*.png)
[ ${#charts[@]} -eq 1 ] && [ -s "${charts[0]}" ] || fail "study: missing its Pareto chart (pareto_1_*.png)"
grep -q "reference: the scene.s closed form" "$OUT/study/study.md" || fail "study: the closed form was not the reference"
"$EFGSIM" study scenes/flying_spaghetti.toml --vary solver.dt=2e-3,1e-3,5e-4 --metric spaghetti.end.x@2.5 \
  --metric rms:spaghetti.end.y --set solver.t_end=3 -o "$OUT/plan" --plan 2>/dev/null >"$OUT/plan.txt"
[ "$(wc -l <"$OUT/plan.txt")" = 3 ] || fail "study --plan: expected 3 commands"
parallel -j 2 <"$OUT/plan.txt" >/dev/null
expect_status 0 "$EFGSIM" study --collect "$OUT/plan"
conv=("$OUT"/plan/convergence_1_1_*.png)  # the first metric along the first setting
[ ${#conv[@]} -eq 1 ] && [ -s "${conv[0]}" ] || fail "study --collect: no convergence chart"
expect_status 2 "$EFGSIM" study "$CANT" --vary beam.cantilever.EI=1e8,-1 --metric cantilever.end.v -o "$OUT/bad"
[ ! -e "$OUT/bad/cases" ] || fail "study: cases ran despite a bad --vary value"
echo "smoke: study ok (--jobs, --plan | parallel, --collect, a bad value refused first)"

# 4b. Every scene in scenes/ (the paper's and issue 13's pendulum) is checked, and every dynamic
#     one runs a little and renders a frame.
for s in scenes/*.toml; do
  expect_status 0 "$EFGSIM" check "$s"
  if grep -q '^kind = "dynamic"' "$s"; then
    expect_status 0 "$EFGSIM" run "$s" --set solver.t_end=0.05 --out "$OUT/scene_run"
    expect_status 0 "$EFGSIM" render "$s" --set solver.t_end=0.05 --at 0.05 --size 320x180 -o "$OUT/scene_png"
    [ -s "$OUT/scene_png/t_0.05.png" ] || fail "render $s: no frame"
    rm -rf "$OUT/scene_run" "$OUT/scene_png"
  fi
done
echo "smoke: every scene checks; the dynamic ones run and render"

# 5. Garbage commands: 100 random lines (fixed seed) of command words, numbers, paths, quotes
#    and bytes, each its own script, through the Release binary as a user starts it. Every one
#    ends with status 0 to 3 and a located message, never a crash (>= 128), a hang (timeout 20 s
#    each) or an internal error. (300 lines before the inspect language had its libFuzzer
#    target, fuzz/inspect_fuzz_target.cpp, which covers the same lines far more deeply.)
RANDOM=20261215
ROOT=$(pwd)
EFGSIM=$(cd "$(dirname "$EFGSIM")" && pwd)/efgsim
mkdir -p "$OUT/scratch"
words=(step advance until contact state --json snap save load back reset help quit set \
  load.torque.moment beam.M.EI solver.dt '"auto"' 1e308 -1 0 nan inf 1e-300 3 99999999999 \
  x.png "$OUT/w.png" "$OUT/no/dir/x.png" '"' "'" '=' '#' '\t' '..' '[1,2' '{}' $'\xff\xfe' --size 0x0 7x7 99999x99999)
for i in $(seq 1 100); do
  line=""
  for j in $(seq 0 $((RANDOM % 5))); do line+="${words[RANDOM % ${#words[@]}]} "; done
  printf '%s\n' "$line" >"$OUT/garbage.inspect"
  # In a scratch directory: `save step` or `snap =` write files named after the random words.
  set +e; (cd "$OUT/scratch" && timeout 20 "$EFGSIM" inspect "$ROOT/$SCENE" --set solver.t_end=0.05 \
    --script "$OUT/garbage.inspect" >/dev/null 2>"$OUT/stderr"); got=$?; set -e
  case $got in 0|1|2|3) ;; *) fail "inspect crashed or hung (status $got) on: $line";; esac
  if [ "$got" != 0 ] && ! grep -q "garbage.inspect:1:" "$OUT/stderr"; then fail "no located message for: $line"; fi
  if grep -q "internal error" "$OUT/stderr"; then fail "internal error on: $line: $(cat "$OUT/stderr")"; fi
done
echo "smoke: 100 garbage inspect lines ended cleanly"

# 7 (before 6's tree check). efgsim view in headless chromium, driven over the DevTools
#    protocol: a live frame, the panel's Step and torque slider, `until contact` typed into the
#    page; a screenshot in the build tree (tests/browser/view_browser.py).
/usr/bin/python3 "$ROOT/tests/browser/view_browser.py" "$BUILD" || fail "efgsim view in the browser"

# 6. Hostile output paths for every command that writes (names, FIFOs, devices, symlinks).
bash "$ROOT/tests/smoke/output_paths.sh" "$(dirname "$(dirname "$EFGSIM")")"
[ "$(ls -A)" = "$BEFORE" ] || fail "the smoke steps left files in the tree: $(comm -13 <(echo "$BEFORE") <(ls -A) | tr '\n' ' ')"
