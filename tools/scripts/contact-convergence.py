#!/usr/bin/env python3
"""Contact start times of the joint scene against dt (docs/results/contact-events.md).

Usage: tools/scripts/contact-convergence.py [EFGSIM] [--set PATH=VALUE ...]
Runs `efgsim run scenes/translational_joint.toml --set solver.dt=DT` for DT = 2e-3 .. 1.25e-4
and a reference at 1.5625e-5, and prints, per engagement (the first ten), the error of its start
time against the reference's and the observed order between successive dt. Then the cost:
sub-steps per engagement and wall time for k = 1e8 .. 1e12 at the scene's dt.
"""
import json
import math
import os
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
args = sys.argv[1:]
efgsim = args.pop(0) if args and not args[0].startswith("--") else os.path.join(root, "build/tools/efgsim")
extra = []
while args:
    flag = args.pop(0)
    extra += [flag, args.pop(0)]
scene = os.path.join(root, "scenes/translational_joint.toml")
work = tempfile.mkdtemp()


def run(sets):
    out = os.path.join(work, str(abs(hash(tuple(sets)))))
    cmd = [efgsim, "run", scene, "--out", out] + extra
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


dts = [2e-3, 1e-3, 5e-4, 2.5e-4, 1.25e-4]
ref = [c["start_time"] for c in run(["solver.dt=1.5625e-5"])["contacts"]]
starts = {dt: [c["start_time"] for c in run([f"solver.dt={dt}"])["contacts"]] for dt in dts}
print("| engagement | reference t_start | " + " | ".join(f"dt = {dt:g}" for dt in dts) + " |")
print("|---|---|" + "---|" * len(dts))
for i in range(min(10, len(ref))):
    cells = []
    prev = None
    for dt in dts:
        s = starts[dt]
        if i >= len(s):
            cells.append("-")
            prev = None
            continue
        e = abs(s[i] - ref[i])
        order = f" ({math.log2(prev / e):.1f})" if prev and e > 0 else ""
        cells.append(f"{e:.2e}{order}")
        prev = e
    print(f"| {i + 1} | {ref[i]:.10f} | " + " | ".join(cells) + " |")
print()
print("| k | contacts | sub-steps | per engagement | wall [s] | E_total / W_ext |")
print("|---|---|---|---|---|---|")
for k in ["1e8", "1e9", "1e10", "1e11", "1e12"]:
    j = run([f"joint.B.end_stop.stiffness={k}"])
    n = len(j["contacts"])
    bal = j["final"]["E_total"] / j["final"]["W_ext"]
    print(f"| {k} | {n} | {j['substeps']} | {j['substeps'] / max(n, 1):.1f} | {j['wall_s']:.3f} | {bal:.2e} |")
