"""The Python package against the command: the same study gives the same
JSON to the last digit; errors name their key; arrays have their documented
shapes and types; simulate_many equals simulate; Ctrl-C stops a run.

Run by `meson test` (suite python) with PYTHONPATH on the build and
SPURDYN the command's path."""
import csv
import json
import os
import re
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import spurdyn

CLI = os.environ["SPURDYN"]
SOURCE = os.environ["SPURDYN_SOURCE"]


def cli_json(*args):
    out = subprocess.run([CLI, *args, "--json", "--quiet"], check=True, capture_output=True,
                         text=True).stdout
    return json.loads(out)


def test_case_a_equals_the_command():
    # the whole JSON object, every number to the last digit
    assert spurdyn.simulate(spurdyn.Study()).to_dict() == cli_json("simulate")


def test_overrides_by_section_equal_the_command():
    study = spurdyn.Study("chaari", relief={"type": "tip", "amount_um": 14},
                          operation={"speed_rpm": 3000})
    want = cli_json("simulate", "--set", "relief.type=tip", "--set", "relief.amount_um=14",
                    "--set", "operation.speed_rpm=3000")
    assert spurdyn.simulate(study).to_dict() == want
    assert study.get("relief.amount_um") == "14"


def test_case_b_and_a_study_file_equal_the_command():
    assert spurdyn.simulate(spurdyn.Study("dias")).to_dict() == cli_json(
        "simulate", "--set", "study.case=dias")
    path = os.path.join(SOURCE, "studies", "fig18-defect-width-b.ini")
    assert spurdyn.simulate(spurdyn.Study(path)).to_dict() == cli_json("simulate", path)


def test_measured_deviations_equal_the_command():
    # the study file names the curves relative to itself; a copy shares them
    study = spurdyn.Study(os.path.join(SOURCE, "studies", "measured-case-a.ini"))
    want = cli_json("simulate", os.path.join(SOURCE, "studies", "measured-case-a.ini"))
    assert spurdyn.simulate(study).to_dict() == want
    assert spurdyn.simulate(study.copy()).to_dict() == want


def test_fe_stiffness_equals_the_command(tmp_path):
    # the study names its table's folder relative to itself; a copy shares
    # the table; a --set folder is taken from the working folder
    path = os.path.join(SOURCE, "studies", "optimise-fe-case-a.ini")
    study = spurdyn.Study(path)
    assert spurdyn.mesh(study).to_dict() == cli_json("mesh", path)
    assert spurdyn.simulate(study.copy()).to_dict() == cli_json("simulate", path)
    cache = os.path.join(SOURCE, "studies", "fe-cache")
    other = spurdyn.Study(**{"mesh.model": "fe", "mesh.fe_cache": cache})
    assert spurdyn.mesh(other).to_dict() == cli_json(
        "mesh", "--set", "mesh.model=fe", "--set", "mesh.fe_cache=" + cache)
    assert spurdyn.mesh(other).stiffness_model == "fe"


def test_fe_stiffness_missing_names_the_key(tmp_path):
    study = spurdyn.Study(**{"mesh.model": "fe", "mesh.fe_cache": str(tmp_path)})
    with pytest.raises(spurdyn.StudyError) as e:
        spurdyn.mesh(study)
    assert e.value.key == "mesh.model" and "7cc0d93674082534" in str(e.value)
    assert "spurdyn mesh" in str(e.value)


def test_dump_reads_back_to_the_same_study():
    study = spurdyn.Study("chaari", relief={"type": "tip", "amount_um": 12.5})
    text = study.dump()
    again = spurdyn.Study()
    again._s.parse(text)
    assert again.dump() == text
    assert "amount_um = 12.5" in text


def test_errors_name_key_value_and_range():
    with pytest.raises(spurdyn.StudyError) as e:
        spurdyn.Study(gear={"z1": 2})
    assert e.value.key == "gear.z1"
    assert "2" in str(e.value) and "5" in str(e.value)  # the value and the lower bound
    with pytest.raises(spurdyn.StudyError) as e:
        spurdyn.Study().set("gear.modul_mm", 3)
    assert e.value.key == "gear.modul_mm" and "module_mm" in str(e.value)  # did you mean
    with pytest.raises(spurdyn.StudyError) as e:
        spurdyn.Study().get("gear.nothing")
    assert e.value.key == "gear.nothing"
    # a study file's error carries its line
    path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "spurdyn-pytest-bad.ini")
    with open(path, "w", encoding="utf-8") as f:
        f.write("[gear]\nz1 = 20\nmodule_mm = -3\n")
    try:
        with pytest.raises(spurdyn.StudyError) as e:
            spurdyn.Study(path)
        assert (e.value.key, e.value.line, e.value.file) == ("gear.module_mm", 3, path)
    finally:
        os.unlink(path)


def test_an_infeasible_geometry_names_its_keys():
    with pytest.raises(spurdyn.StudyError) as e:
        spurdyn.simulate(spurdyn.Study(gear={"x1": -0.6}))  # undercut pinion
    assert "gear.x1" in e.value.key.split(",")
    assert e.value.status == "SPURDYN_ERR_GEOMETRY"


def test_record_arrays_equal_the_command_timeseries(tmp_path):
    r = spurdyn.simulate(spurdyn.Study(), record=True)
    rec = r.record
    n = len(rec["t_s"])
    for name in ("t_s", "accel_pinion_m_s2", "accel_gear_m_s2", "dte_m", "dte_rate_m_s",
                 "force_N"):
        assert rec[name].shape == (n,) and rec[name].dtype == np.float64, name
        assert not rec[name].flags.writeable
    assert rec["contact_pairs"].shape == (n,) and rec["contact_pairs"].dtype == np.intc
    assert np.all(np.diff(rec["t_s"]) > 0)
    subprocess.run([CLI, "simulate", "--quiet", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "timeseries.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == n
    # the CSV's columns: the record in its units, every digit
    assert [float(x["t_s"]) for x in rows] == rec["t_s"].tolist()
    assert [float(x["accel_pinion_m_s2"]) for x in rows] == rec["accel_pinion_m_s2"].tolist()
    assert [float(x["dte_um"]) for x in rows] == (rec["dte_m"] * 1e6).tolist()
    assert [int(float(x["contact_pairs"])) for x in rows] == rec["contact_pairs"].tolist()


def test_arrays_outlive_their_result():
    rec = spurdyn.simulate(spurdyn.Study(), record=True).record
    a = rec["accel_pinion_m_s2"]
    del rec
    assert np.isfinite(a).all() and a.std() > 0


def test_simulate_many_equals_simulate():
    studies = [spurdyn.Study(relief={"type": "tip", "amount_um": a}) for a in
               (0, 4, 8, 12, 16, 20)]
    one = [spurdyn.simulate(s).to_dict() for s in studies]
    for lanes in (0, 1):
        many = [r.to_dict() for r in spurdyn.simulate_many(studies, lanes=lanes)]
        assert many == one, f"lanes={lanes}"


def test_threads_run_beside_each_other():
    # independent studies on Python threads: the same numbers as one by one
    studies = [spurdyn.Study(operation={"speed_rpm": v}) for v in (1500, 2500, 3500, 4500)]
    want = [spurdyn.simulate(s).rms_bearing_accel for s in studies]
    got = [None] * len(studies)

    def run(i):
        got[i] = spurdyn.simulate(studies[i]).rms_bearing_accel

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(studies))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert got == want


def test_ctrl_c_stops_a_run_within_a_second():
    # a run of many seconds: a million periods of transient before the window
    study = spurdyn.Study(solver={"min_periods": 1000000, "max_mesh_periods": 100000000,
                                  "shooting": False})
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        spurdyn.simulate(study)
    stopped = time.monotonic()
    timer.join()
    assert sent and stopped - sent[0] < 1.0


def test_a_signal_during_a_run_reaches_the_python_handler():
    # a run of many seconds; the SIGINT that stops it goes to the handler
    # Python has for it once the run has stopped
    study = spurdyn.Study(solver={"min_periods": 1000000, "max_mesh_periods": 100000000,
                                  "shooting": False})
    seen = []
    old = signal.signal(signal.SIGINT, lambda sig, frame: seen.append(sig))
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    try:
        timer.start()
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):  # the run did not finish: no result
            spurdyn.simulate(study)
        assert time.monotonic() - start < 1.5
    finally:
        timer.join()
        signal.signal(signal.SIGINT, old)
    assert seen == [signal.SIGINT]


def run_example(name):
    path = os.path.join(SOURCE, "python", "examples", name)
    return subprocess.run(["/usr/bin/python3", path], check=True, capture_output=True, text=True,
                          cwd=os.environ.get("TMPDIR", "/tmp")).stdout


@pytest.mark.parametrize("example", ["simulate_case_a.py", "relief_sweep.py"])
def test_examples_run(example):
    assert "RMS" in run_example(example)


def test_minimize_scalar_reproduces_the_optimiser():
    pytest.importorskip("scipy")
    out = run_example("minimize_relief.py")  # "C_a = 14.110 um, RMS 4.8305 m/s^2"
    amount, rms = (float(x) for x in re.search(r"C_a = ([\d.]+) um, RMS ([\d.]+)", out).groups())
    opt = cli_json("optimise", "--set", "optimise.pitted=false", "--set",
                   "optimise.global_evaluations=40", "--set", "optimise.local_evaluations=30")
    best = opt["healthy"]
    # SciPy's tolerance 0.01 um against the optimiser's; the printed digits
    assert abs(amount - best["design"]["relief.amount_um"]) < 0.02
    assert abs(rms - best["objective"]) < 1e-4


def test_the_monte_carlo_loop_equals_the_tolerance_study():
    out = run_example("monte_carlo.py")
    mean, std, q90 = (float(x) for x in re.search(
        r"mean ([\d.]+), std ([\d.]+), 90 % quantile ([\d.]+)", out).groups())
    t = cli_json("tolerance", "--tolerances", "10", "--draws", "100", "--set",
                 "errors.variation=0.8", "--set", "errors.seed=1")
    h = t["levels"][0]["healthy"]["rms_bearing_accel"]
    assert (mean, std, q90) == (round(h["mean"], 4), round(h["std"], 4), round(h["quantile"], 4))


def test_mesh_equals_the_command(tmp_path):
    assert spurdyn.mesh(spurdyn.Study()).to_dict() == cli_json("mesh")
    path = os.path.join(SOURCE, "studies", "fig17-changeover-profile-error.ini")
    m = spurdyn.mesh(spurdyn.Study(path))
    assert m.to_dict() == cli_json("mesh", path)
    points, pairs = m.record["pair_stiffness_N_per_m"].shape
    assert m.record["ste_m"].shape == (points,) and m.record["ste_m"].dtype == np.float64
    # per-tooth errors: the STE over a revolution too
    e = spurdyn.mesh(spurdyn.Study(path, errors={"profile_um": 5, "variation": 0.5}))
    assert e.to_dict() == cli_json("mesh", path, "--set", "errors.profile_um=5", "--set",
                                   "errors.variation=0.5")
    z1 = int(spurdyn.Study(path).get("gear.z1"))
    assert e.record["ste_revolution_m"].shape == (z1 * points,)
    # the mesh cycle as mesh.csv writes it (its last row closes the cycle)
    subprocess.run([CLI, "mesh", path, "--quiet", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "mesh.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["ste_um"]) for r in rows[:points]] == (m.record["ste_m"] * 1e6).tolist()
    assert [float(r["k_pair1"]) for r in rows[:points]] == \
        m.record["pair_stiffness_N_per_m"][:, 0].tolist()
    assert spurdyn.mesh(spurdyn.Study()).record["ste_revolution_m"] is None


def test_modes_equal_the_command():
    m = spurdyn.modes(spurdyn.Study())
    assert m.to_dict() == cli_json("modes")
    n = len(m.frequencies_hz)
    assert m.record["frequency_hz"].tolist() == m.frequencies_hz
    assert m.record["shape"].shape == (n, 6)
    names = ("motor", "pinion", "gear", "load", "y1", "y2")
    assert m.record["shape"].tolist() == [[s[k] for k in names]
                                          for s in m.mode_shapes_mass_normalised]


def test_tolerance_equals_the_command_and_reports_progress():
    keys = {"levels_um": [2, 5, 10], "draws": 20, "pitted": True, "target_rms_accel": 30}
    seen = []
    t = spurdyn.tolerance(spurdyn.Study(tolerance=keys, errors={"variation": 0.8}),
                          progress=lambda done, total, s: seen.append((done, total)))
    want = cli_json("tolerance", "--set", "tolerance.levels_um=2,5,10", "--set",
                    "tolerance.draws=20", "--set", "tolerance.pitted=true", "--set",
                    "tolerance.target_rms_accel=30", "--set", "errors.variation=0.8")
    assert t.to_dict() == want
    # progress: draws done of 2 conditions x 3 levels x 20, ending at all of them
    assert seen and seen[-1] == (120, 120)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))


def test_a_progress_callback_stops_the_study():
    calls = []

    def stop(done, total, elapsed_s):
        calls.append(done)
        return True

    with pytest.raises(KeyboardInterrupt):
        spurdyn.tolerance(spurdyn.Study(tolerance={"levels_um": [5, 10], "draws": 2000}),
                          progress=stop)
    assert len(calls) == 1 and calls[0] < 4000


def test_sweep_equals_the_command():
    path = os.path.join(SOURCE, "studies", "fig18-defect-width-b.ini")
    seen = []
    s = spurdyn.sweep(spurdyn.Study(path), progress=lambda d, n, t: seen.append((d, n)))
    assert s.to_dict() == cli_json("sweep", path)
    assert seen[-1] == (16, 16) and s.points_total == 16
    lhs = os.path.join(SOURCE, "studies", "lhs-relief-case-a.ini")
    assert spurdyn.sweep(spurdyn.Study(lhs, sweep={"samples": 5})).to_dict() == cli_json(
        "sweep", lhs, "--set", "sweep.samples=5")


def test_table_equals_the_command():
    path = os.path.join(SOURCE, "studies", "table-case-a.ini")
    small = {"sweep": {"values1": [50, 100], "values2": 1500},
             "optimise": {"global_evaluations": 20, "local_evaluations": 10}}
    t = spurdyn.table(spurdyn.Study(path, **small))
    assert t.to_dict() == cli_json("table", path, "--set", "sweep.values1=50,100", "--set",
                                   "sweep.values2=1500", "--set",
                                   "optimise.global_evaluations=20", "--set",
                                   "optimise.local_evaluations=10")
    assert [p["status"] for p in t.points] == ["ok", "ok"]


def test_spectrum_equals_the_command(tmp_path):
    s = spurdyn.spectrum(spurdyn.Study())
    assert s.to_dict() == cli_json("spectrum")
    r = s.record
    bins = s.welch["segment"] // 2 + 1
    assert r["freq_hz"].shape == (bins,) and r["psd_accel_pinion_m2_s4_per_hz"].shape == (bins,)
    # the harmonics and sidebands: one row per harmonic, orders -s..+s, the harmonic in the middle
    amp = r["sideband_amplitude_m_s2"]
    side = len(s.sidebands) // len(s.mesh_harmonics) // 2
    assert amp.shape == (len(s.mesh_harmonics), 2 * side + 1)
    assert amp[:, side].tolist() == s.mesh_harmonics
    assert [e["amplitude"] for e in s.sidebands] == np.delete(amp, side, axis=1).ravel().tolist()
    # the window the spectrum is of: signal.revolutions revolutions and the closing sample
    z1, spm = 20, 256  # case A's pinion teeth, steps per mesh
    assert r["window"]["accel_pinion_m_s2"].shape == (s.revolutions * z1 * spm + 1,)
    # psd.csv's columns, every digit; and the DataFrame of them
    subprocess.run([CLI, "spectrum", "--quiet", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "psd.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert [float(x["freq_hz"]) for x in rows] == r["freq_hz"].tolist()
    col = "psd_accel_pinion_m2_s4_per_hz"
    assert [float(x[col]) for x in rows] == r[col].tolist()
    assert s.to_dataframe()[col].tolist() == r[col].tolist()


OPTIMISE_SMALL = {"global_evaluations": 6, "local_evaluations": 4}


def test_optimise_equals_the_command_with_its_history(tmp_path):
    path = os.path.join(SOURCE, "studies", "optimise-case-a.ini")
    seen = []
    o = spurdyn.optimise(spurdyn.Study(path, optimise=OPTIMISE_SMALL),
                         progress=lambda done, total, s: seen.append(done))
    args = [path, "--set", "optimise.global_evaluations=6", "--set",
            "optimise.local_evaluations=4"]
    assert o.to_dict() == cli_json("optimise", *args)
    assert o.outcome == "optimised"
    subprocess.run([CLI, "optimise", *args, "--quiet", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    with open(tmp_path / "history.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == o.total_evaluations == len(o.record["objective"])
    assert [float(x["best_so_far"]) for x in rows] == o.record["best_so_far"].tolist()
    # progress counts the evaluations, up to all of them
    assert seen and seen[-1] == o.total_evaluations
    assert all(a <= b for a, b in zip(seen, seen[1:]))
    # the DataFrame: a row per design with its study keys, as designs.csv
    df = o.to_dataframe()
    with open(tmp_path / "designs.csv", encoding="utf-8") as f:
        designs = list(csv.DictReader(f))
    assert list(df.index) == ["baseline", "classic", "healthy", "pitted", "robust"]
    assert df["relief.amount_um"].tolist() == [float(d["relief_amount_um"]) for d in designs]
    assert df["objective_pitted"].tolist() == [float(d["objective_pitted"]) for d in designs]


def test_a_progress_callback_stops_the_optimiser():
    path = os.path.join(SOURCE, "studies", "optimise-case-a.ini")
    calls = []

    def stop(done, total, elapsed_s):
        calls.append(done)
        return True

    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        spurdyn.optimise(spurdyn.Study(path), progress=stop)
    # stopped at its next evaluation (within ms); the whole search takes about 2 s
    assert len(calls) == 1 and time.monotonic() - start < 1.0


def test_sweep_spectra_and_traces_as_arrays(tmp_path):
    path = os.path.join(SOURCE, "studies", "fig15-psd-relief-shift.ini")
    keys = ["signal.revolutions=2", "sweep.values1=none,tip", "sweep.traces=true"]
    study = spurdyn.Study(path)
    for k in keys:
        study.set(*k.split("="))
    s = spurdyn.sweep(study)
    args = [path, *sum((["--set", k] for k in keys), [])]
    assert s.to_dict() == cli_json("sweep", *args)
    subprocess.run([CLI, "sweep", *args, "--quiet", "--out", str(tmp_path)], check=True,
                   capture_output=True)
    r, n = s.record, s.points_total
    # psd.csv and traces.csv are long tables: point, abscissa, value
    for name, x, y, xcol, ycol in (
            ("psd.csv", r["frequency_hz"], r["psd_accel_pinion_m2_s4_per_hz"], "frequency_hz",
             "psd_accel_pinion_m2_s4_per_hz"),
            ("traces.csv", np.broadcast_to(r["time_mesh_periods"], r["accel_pinion_m_s2"].shape),
             r["accel_pinion_m_s2"], "time_mesh_periods", "accel_pinion_m_s2")):
        with open(tmp_path / name, encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
        assert y.shape[0] == n and x.shape == y.shape, name
        assert [int(q["point"]) for q in rows] == np.repeat(np.arange(n), y.shape[1]).tolist()
        assert [float(q[xcol]) for q in rows] == x.ravel().tolist(), name
        assert [float(q[ycol]) for q in rows] == y.ravel().tolist(), name
    # the traces: two mesh periods of steps_per_mesh samples and the centre
    assert r["accel_pinion_m_s2"].shape[1] == 2 * int(study.get("solver.steps_per_mesh")) + 1
    # the DataFrame: sweep.csv's axes and metrics
    df = s.to_dataframe()
    with open(tmp_path / "sweep.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    assert df["gear.x1"].tolist() == [float(q["gear_x1"]) for q in rows]
    assert df["rms_bearing_accel"].tolist() == [float(q["rms_bearing_accel"]) for q in rows]
    assert df["status"].tolist() == [q["status"] for q in rows]


def test_dataframes_of_a_record_and_a_table(tmp_path):
    r = spurdyn.simulate(spurdyn.Study(), record=True)
    df = r.to_dataframe()
    assert df["dte_um"].tolist() == (r.record["dte_m"] * 1e6).tolist()
    assert len(df) == len(r.record["t_s"])
    path = os.path.join(SOURCE, "studies", "table-case-a.ini")
    t = spurdyn.table(spurdyn.Study(path, sweep={"values1": [50, 100], "values2": 1500},
                                    optimise={"global_evaluations": 20,
                                              "local_evaluations": 10}))
    df = t.to_dataframe()
    assert df["operation.torque_Nm"].tolist() == [50, 100]
    assert df["healthy.objective"].tolist() == [p["healthy"]["objective"] for p in t.points]
    assert df["classic.relief.amount_um"].tolist() == [
        p["classic"]["design"]["relief.amount_um"] for p in t.points]
