#!/usr/bin/env python3
"""Benchmark: a 10 x 10 torque x speed design table of case A (torque 20 ..
200 N m, speed 1000 .. 10000 rpm; tip relief amount and length, linear,
healthy) with the settings before the fast defaults (the transient alone,
a revolution's window, every cell searched on its own) and with today's
defaults (shooting, the one-period window, cells warm-started along the
torque axis with their simulations pooled in the lanes), in one run.
Prints each cell's objective under both and the wall times. Targets: 4x
faster, every cell's objective within 1 % of the old one's or lower.

usage: bench_table.py path/to/spurdyn
"""
import csv
import os
import subprocess
import sys
import tempfile
import time

STUDY = """[study]
name = bench-table
case = chaari
kind = table
[sweep]
axis1 = operation.torque_Nm
values1 = 20:20:200
axis2 = operation.speed_rpm
values2 = 1000:1000:10000
[optimise]
objective = rms
vary_amount = true
amount_min_um = 0
amount_max_um = 40
vary_length = true
length_min_mm = 1
length_max_mm = 5.6
relief_types = tip
relief_shapes = linear
global_evaluations = 120
local_evaluations = 60
pitted = false
"""
BEFORE = ["--set", "solver.shooting=false", "--set", "solver.window=revolution", "--set",
          "sweep.warm_start=false"]


def run(spurdyn, study, out, extra):
    t0 = time.perf_counter()
    subprocess.run([spurdyn, "run", study, "--out", out, "--quiet", *extra], check=True,
                   stdout=subprocess.DEVNULL)
    seconds = time.perf_counter() - t0
    with open(os.path.join(out, "table.csv"), encoding="utf-8") as f:
        return seconds, list(csv.DictReader(f))


def main():
    spurdyn = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        study = os.path.join(tmp, "bench-table.ini")
        with open(study, "w", encoding="utf-8") as f:
            f.write(STUDY)
        t_old, old = run(spurdyn, study, os.path.join(tmp, "before"), BEFORE)
        t_new, new = run(spurdyn, study, os.path.join(tmp, "now"), [])
    print(f"{'torque N m':>10} {'speed rpm':>10} {'before':>10} {'now':>10} {'change %':>9}"
          f" {'evals before':>12} {'evals now':>10}")
    worst, evals = -1e9, [0, 0]
    for a, b in zip(old, new):
        oa, ob = float(a["healthy_objective"]), float(b["healthy_objective"])
        change = 100 * (ob - oa) / oa
        worst = max(worst, change)
        evals[0] += int(float(a["healthy_evaluations"]))
        evals[1] += int(float(b["healthy_evaluations"]))
        print(f"{a['operation_torque_Nm']:>10} {a['operation_speed_rpm']:>10} {oa:10.5g} "
              f"{ob:10.5g} {change:+9.3f} {a['healthy_evaluations']:>12} "
              f"{b['healthy_evaluations']:>10}")
    print(f"\n{len(old)} cells: before {t_old:.1f} s, now {t_new:.1f} s: {t_old / t_new:.2f}x "
          f"faster (target 4x); evaluations {evals[0]} -> {evals[1]}; the worst cell "
          f"{worst:+.3f} % (target <= +1 %)")
    return 0 if t_old / t_new >= 4 and worst <= 1.0 else 1


sys.exit(main())
