"""A sweep of the tip-relief amount of case A in the vector lanes
(simulate_many), printed as a table: the RMS pinion bearing acceleration
and PPDTE against the amount.

    PYTHONPATH=build/python:python /usr/bin/python3 python/examples/relief_sweep.py
"""
import spurdyn

amounts_um = [2.0 * i for i in range(13)]  # 0 .. 24 um
studies = [spurdyn.Study("chaari", relief={"type": "tip", "amount_um": a}) for a in amounts_um]
results = spurdyn.simulate_many(studies)
print(f"{'C_a [um]':>9} {'RMS [m/s^2]':>12} {'PPDTE [um]':>11}")
for a, r in zip(amounts_um, results):
    print(f"{a:9.1f} {r.rms_bearing_accel:12.4f} {r.ppdte_um:11.3f}")
best = min(zip(amounts_um, results), key=lambda ar: ar[1].rms_bearing_accel)
print(f"lowest RMS at C_a = {best[0]:.1f} um")
