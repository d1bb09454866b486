"""A Monte Carlo loop over per-tooth profile errors of case A, written in
Python: 100 draws of a 10 um tolerance (errors.seed 1 .. 100, variation
0.8) simulated in the vector lanes, their RMS statistics from NumPy; the
same draws as `spurdyn tolerance` makes, so the numbers agree with it.

    PYTHONPATH=build/python:python /usr/bin/python3 python/examples/monte_carlo.py
"""
import numpy as np

import spurdyn

DRAWS, SEED = 100, 1
draws = [spurdyn.Study("chaari", errors={"profile_um": 10, "variation": 0.8, "seed": SEED + i})
         for i in range(DRAWS)]
rms = np.array([r.rms_bearing_accel for r in spurdyn.simulate_many(draws)])
print(f"{DRAWS} draws of 10 um: RMS mean {rms.mean():.4f}, std {rms.std(ddof=1):.4f}, "
      f"90 % quantile {np.quantile(rms, 0.9):.4f} m/s^2")
