#!/usr/bin/env python3
"""Benchmark: the Python package against the C library, in one run.

1. 100 designs of case A (tip relief 0, 0.2, ... 19.8 um): spurdyn.simulate
   in a Python loop against spurdyn_case_simulate in a C loop
   (bench_designs), and one spurdyn.simulate_many over them (one thread)
   against spurdyn_case_run_many in the same groups of 16. Every Python run
   resolves and builds each design from its study, as the C loop does.
2. bench_batch's own family (256 designs, tip relief 0 .. 18.9 um, the
   default settings: shooting and the one-period window): spurdyn.simulate_many
   on one thread against bench_batch's
   designs per second with the same lanes on one thread (bench_batch steps
   models it built beforehand; simulate_many resolves and builds them too).

C and Python alternate, ROUNDS times (each C program takes its best of
three or five inside); every figure is the best over the rounds, so that a
burst of the shared machine's other work does not decide a ratio. Targets:
every ratio within 10 % of C (<= 1.10). The sums of the RMS values must
equal C's exactly.

usage: PYTHONPATH=build/python:python bench_python.py bench_designs bench_batch
"""
import re
import subprocess
import sys
import time

import spurdyn

N, ROUNDS = 100, 3


def run(*args):
    return subprocess.run(args, check=True, capture_output=True, text=True).stdout


def batch_rates(text):
    """bench_batch's designs/s with the library's default settings (shooting
    and the one-period window) on 1 thread, by lanes (the lanes this machine
    runs; lines whose results differ from the scalar path's are left out)."""
    rates = {}
    for m in re.finditer(r"^shooting.*?\s(\d+)\s+(\d+)\s+(\d+)\s+[\d.]+x = scalar$", text, re.M):
        if m[2] == "1":
            rates[int(m[1])] = float(m[3])
    return rates


studies = [spurdyn.Study(relief={"type": "tip", "amount_um": 0.2 * i}) for i in range(N)]
family = [spurdyn.Study(relief={"type": "tip", "amount_um": round(0.3 * (i % 64), 1)})
          for i in range(256)]
best = {"c_loop": 1e9, "c_many": 1e9, "py_loop": 1e9, "py_many": 1e9, "c_batch": 0.0,
        "py_batch": 0.0}
for _ in range(ROUNDS):
    c = dict(line.split() for line in run(sys.argv[1]).splitlines())
    best["c_loop"] = min(best["c_loop"], float(c["loop_ms_per_design"]))
    best["c_many"] = min(best["c_many"], float(c["many_ms_per_design"]))
    for _ in range(3):
        t0 = time.perf_counter()
        rs = [spurdyn.simulate(s) for s in studies]
        t1 = time.perf_counter()
        ms = spurdyn.simulate_many(studies, threads=1)
        t2 = time.perf_counter()
        best["py_loop"] = min(best["py_loop"], 1e3 * (t1 - t0) / N)
        best["py_many"] = min(best["py_many"], 1e3 * (t2 - t1) / N)
    rates = batch_rates(run(sys.argv[2], "shooting"))
    lanes = max(rates)  # the widest lanes this machine has
    best["c_batch"] = max(best["c_batch"], rates[lanes])
    for _ in range(5):
        t0 = time.perf_counter()
        spurdyn.simulate_many(family, lanes=lanes, threads=1)
        best["py_batch"] = max(best["py_batch"], len(family) / (time.perf_counter() - t0))

same = (sum(r.rms_bearing_accel for r in rs) == float(c["sum_rms_loop"]) and
        sum(r.rms_bearing_accel for r in ms) == float(c["sum_rms_many"]))
rows = [("ms per design, simulate in a loop", best["py_loop"], best["c_loop"],
         best["py_loop"] / best["c_loop"]),
        ("ms per design, simulate_many (1 thread)", best["py_many"], best["c_many"],
         best["py_many"] / best["c_many"]),
        (f"designs/s, bench_batch family ({lanes} lanes)", best["py_batch"], best["c_batch"],
         best["c_batch"] / best["py_batch"])]
print(f"Python against C, best of {ROUNDS} alternating rounds")
print(f"{'':46s}{'Python':>10s}{'C':>10s}{'time ratio':>12s}  target")
for name, py, cc, ratio in rows:
    print(f"{name:46s}{py:10.3f}{cc:10.3f}{ratio:12.3f}  <= 1.10")
print(f"{'the same RMS values as C':46s}{'yes' if same else 'NO':>10s}")
sys.exit(0 if same else 1)
