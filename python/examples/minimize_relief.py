"""SciPy's minimize_scalar over the tip-relief amount of case A: the
one-variable search `spurdyn optimise` runs (healthy, linear tip relief of
the classic length, the RMS pinion bearing acceleration), done from
Python with the optimiser's own solver settings for its evaluations.

    PYTHONPATH=build/python:python /usr/bin/python3 python/examples/minimize_relief.py
"""
from scipy.optimize import minimize_scalar

import spurdyn

# the settings spurdyn optimise evaluates designs with (its JSON's design)
SOLVER = {"steady_tol": 1e-4, "max_mesh_periods": 4000}


def rms(amount_um):
    study = spurdyn.Study("chaari", relief={"type": "tip", "amount_um": amount_um},
                          solver=SOLVER)
    return spurdyn.simulate(study).rms_bearing_accel


# the valley around the classic amount (the single-pair deflection, 14 um)
best = minimize_scalar(rms, bounds=(8.0, 20.0), method="bounded",
                       options={"xatol": 0.01})
print(f"minimize_scalar: C_a = {best.x:.3f} um, RMS {best.fun:.4f} m/s^2, "
      f"{best.nfev} simulations")
