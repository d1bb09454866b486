"""Case A's steady state with a long linear tip relief: the summary, and the
pinion bearing acceleration over the recorded window (matplotlib, if
installed, draws it into case-a-accel.png).

    PYTHONPATH=build/python:python /usr/bin/python3 python/examples/simulate_case_a.py
"""
import spurdyn

study = spurdyn.Study("chaari", relief={"type": "tip", "amount_um": 14})
result = spurdyn.simulate(study, record=True)
print(f"RMS pinion bearing acceleration {result.rms_bearing_accel:.4g} m/s^2, "
      f"PPDTE {result.ppdte_um:.4g} um, dynamic factor {result.dynamic_factor:.4f}")

rec = result.record
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print(f"{len(rec['t_s'])} samples recorded (install python3-matplotlib for the figure)")
else:
    t_ms = (rec["t_s"] - rec["t_s"][0]) * 1e3
    fig, ax = plt.subplots(figsize=(8, 3))
    ax.plot(t_ms, rec["accel_pinion_m_s2"], lw=0.8)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("pinion bearing acceleration [m/s²]")
    ax.set_title("case A, tip relief 14 µm: one revolution at steady state")
    fig.tight_layout()
    fig.savefig("case-a-accel.png", dpi=120)
    print("wrote case-a-accel.png")
