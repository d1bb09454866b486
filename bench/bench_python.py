#!/usr/bin/env python3
"""Benchmark: the Python package's overhead over the C library, in one run.

100 designs of case A (tip relief 0, 0.2, ... 19.8 um): spurdyn.simulate in
a Python loop against spurdyn_case_simulate in a C loop (bench_designs),
and one spurdyn.simulate_many over them (one thread) against
spurdyn_case_run_many in the same groups of 16; best of three each. Targets:
both within 10 % of C. The sums of the RMS values must agree exactly.

usage: PYTHONPATH=build/python:python bench_python.py path/to/bench_designs
"""
import subprocess
import sys
import time

import spurdyn

N = 100
c = dict(line.split() for line in subprocess.run([sys.argv[1]], check=True, capture_output=True,
                                                  text=True).stdout.splitlines())
studies = [spurdyn.Study(relief={"type": "tip", "amount_um": 0.2 * i}) for i in range(N)]
loop = many = float("inf")
for _ in range(3):
    t0 = time.perf_counter()
    rs = [spurdyn.simulate(s) for s in studies]
    t1 = time.perf_counter()
    ms = spurdyn.simulate_many(studies, threads=1)
    t2 = time.perf_counter()
    loop, many = min(loop, t1 - t0), min(many, t2 - t1)
sum_loop = sum(r.rms_bearing_accel for r in rs)
sum_many = sum(r.rms_bearing_accel for r in ms)
py_loop, py_many = 1e3 * loop / N, 1e3 * many / N
c_loop, c_many = float(c["loop_ms_per_design"]), float(c["many_ms_per_design"])
same = sum_loop == float(c["sum_rms_loop"]) and sum_many == float(c["sum_rms_many"])
print(f"{'':44s}{'Python':>10s}{'C':>10s}{'ratio':>8s}  target")
print(f"{'ms per design, simulate in a loop':44s}{py_loop:10.3f}{c_loop:10.3f}"
      f"{py_loop / c_loop:8.3f}  <= 1.10")
print(f"{'ms per design, simulate_many (lanes, 1 thread)':44s}{py_many:10.3f}{c_many:10.3f}"
      f"{py_many / c_many:8.3f}  <= 1.10")
print(f"{'the same RMS values as C':44s}{'yes' if same else 'NO':>10s}")
sys.exit(0 if same else 1)
