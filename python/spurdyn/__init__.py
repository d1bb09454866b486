"""spurdyn from Python: studies, simulations and their results.

    import spurdyn
    study = spurdyn.Study("chaari", relief={"type": "tip", "amount_um": 14})
    study.set("operation.speed_rpm", 3000)
    result = spurdyn.simulate(study, record=True)
    result.rms_bearing_accel              # m/s^2, as in `spurdyn simulate --json`
    result.record["accel_pinion_m_s2"]    # NumPy array over the window

Every name of a result is the name of the command's JSON; values keep the
JSON's units (named in the key), records are SI NumPy arrays shared with
the library (read-only, no copy). Runs release the interpreter lock, so
Python threads run beside them; Ctrl-C stops a run (KeyboardInterrupt).
A value spurdyn refuses raises StudyError, naming the key, the value and
the allowed range.
"""
import json
import os

import _spurdyn

__all__ = ["Study", "StudyError", "Result", "mesh", "modes", "optimise", "simulate",
           "simulate_many", "spectrum", "sweep", "table", "tolerance"]

StudyError = _spurdyn.StudyError

CASES = ("chaari", "dias")  # the built-in cases: A and B


def _text(value):
    """A Python value as a study value's text."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (list, tuple)):
        return ", ".join(_text(v) for v in value)
    return str(value)


class Study:
    """A study: every key with its value.

    Study() is case A (chaari); Study("dias") case B; Study("path/to.ini")
    a study file. Sections of keyword arguments set keys:
    Study("chaari", relief={"type": "tip", "amount_um": 14}), and so do
    dotted keywords given as a dict: Study(**{"operation.speed_rpm": 3000}).
    """

    def __init__(self, source=None, **sections):
        self._s = _spurdyn.Study()
        self._folder = None  # the study file's folder: its relative paths start there
        self._fe_hash = None  # the geometry whose fe table the study holds
        if source in CASES:
            self._s.set("study.case", source)
        elif source is not None:
            with open(os.fspath(source), encoding="utf-8") as f:
                text = f.read()
            try:
                self._s.parse(text)
            except StudyError as e:
                e.file = os.fspath(source)
                raise
            self._folder = os.path.dirname(os.fspath(source))
            self._load_measured()
        for name, value in sections.items():
            if isinstance(value, dict):
                for key, v in value.items():
                    self.set(f"{name}.{key}", v)
            else:
                self.set(name, value)

    def set(self, key, value):
        """Sets "section.key" to value (a number, word, bool or list)."""
        self._s.set(key, _text(value))
        if key == "errors.measured_file":
            self._load_measured()
        return self

    def _load_measured(self):
        """Reads errors.measured_file (where the program finds it: relative to
        the study file's folder when the file names it) and gives its curves
        to the study."""
        if self.get("errors.measured_file") == "none":
            return
        self._give(self._s.path("errors.measured_file", self._folder),
                   self._s.set_measured)

    @staticmethod
    def _give(path, setter):
        """Gives a file's text to the study's setter; its errors name the file."""
        with open(path, encoding="utf-8") as f:
            text = f.read()
        try:
            setter(text)
        except StudyError as e:
            e.file = path
            raise

    def _load_fe(self):
        """With mesh.model = fe, reads the geometry's stiffness table from
        mesh.fe_cache (as the program does; the program also computes a
        missing one, which the package leaves to it)."""
        if self.get("mesh.model") != "fe":
            return
        h = self._s.geometry_hash()
        if h == self._fe_hash:
            return
        folder = self._s.path("mesh.fe_cache", self._folder)
        path = os.path.join(folder, "fe-stiffness-%s.csv" % h)
        if not os.path.isfile(path):
            e = StudyError("fe: no finite-element stiffness table for this geometry (%s) in "
                           "'%s': `spurdyn mesh` on the study computes and stores it there "
                           "(with gmsh and calculix-ccx)" % (h, folder))
            e.key, e.line, e.status = "mesh.model", 0, "SPURDYN_ERR_RANGE"
            raise e
        self._give(path, self._s.set_fe_stiffness)
        self._fe_hash = h

    def get(self, key):
        """The value of "section.key", as the study text writes it."""
        return self._s.get(key)

    def dump(self):
        """The whole study as INI text (every key, units and ranges in comments)."""
        return self._s.dump()

    def copy(self):
        c = Study.__new__(Study)
        c._s = self._s.copy()
        c._folder, c._fe_hash = self._folder, self._fe_hash
        return c

    def __repr__(self):
        return f"<spurdyn.Study {self.get('study.name')!r}>"


class Result:
    """A command's result: attributes with the names of its JSON."""

    def __init__(self, summary, record=None):
        self._d = summary
        self.record = record  # dict of NumPy arrays, or None

    def __getattr__(self, name):
        try:
            return self._d[name]
        except KeyError:
            raise AttributeError(name) from None

    def __getitem__(self, name):
        return self._d[name]

    def __dir__(self):
        return sorted(set(self._d) | {"record", "to_dict", "to_dataframe"})

    def to_dict(self):
        """The JSON object, as `spurdyn simulate --json` prints it."""
        return json.loads(json.dumps(self._d))

    def to_dataframe(self):
        """A pandas DataFrame (pandas needed) of what the result holds over a
        common index: a simulation's record (the columns of timeseries.csv),
        a spectrum's PSD (those of psd.csv), a sweep's or table's points
        (one row per point: the axes' values, status and every metric, as
        sweep.csv and table.csv), an optimisation's rows (one per design:
        its study keys and objectives, as designs.csv)."""
        import pandas

        command = self._d.get("command")
        if command in ("sweep", "table"):
            return pandas.DataFrame([_flat(p) for p in self._d["points"]])
        if command == "optimise":
            rows = {name: _flat(self._d[name])
                    for name in ("baseline", "classic", "healthy", "pitted", "robust")
                    if name in self._d}
            return pandas.DataFrame.from_dict(rows, orient="index")
        if command == "spectrum":
            r = self.record
            return pandas.DataFrame({
                "freq_hz": r["freq_hz"],
                "psd_accel_pinion_m2_s4_per_hz": r["psd_accel_pinion_m2_s4_per_hz"],
            })
        if self.record is None:
            raise ValueError("no record: simulate(..., record=True)")
        r = self.record
        return pandas.DataFrame({
            "t_s": r["t_s"],
            "accel_pinion_m_s2": r["accel_pinion_m_s2"],
            "accel_gear_m_s2": r["accel_gear_m_s2"],
            "dte_um": r["dte_m"] * 1e6,
            "dte_rate_mm_s": r["dte_rate_m_s"] * 1e3,
            "force_N": r["force_N"],
            "contact_pairs": r["contact_pairs"],
        })

    def __repr__(self):
        return f"<spurdyn.Result {self._d.get('command')} of {self._d.get('study')!r}>"


def _flat(d, prefix=""):
    """A point's or a row's JSON object as one level of "a.b" names: the
    axes' values and a design's study keys keep their own names, a table's
    designs go under the row they belong to; lists are left out."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(_flat(v, prefix if k in ("values", "design") else f"{prefix}{k}."))
        elif not isinstance(v, list):
            out[f"{prefix}{k}"] = v
    return out


def _study(s):
    s = s if isinstance(s, Study) else Study(s)
    s._load_fe()
    return s._s


def mesh(study):
    """The geometry, mesh stiffness and loaded static transmission error of
    a study (`spurdyn mesh`): a Result with the names of its JSON, and
    .record with the STE over a mesh cycle, ste_m (points,), each pair's
    stiffness there, pair_stiffness_N_per_m (points, pairs), and the STE
    over a pinion revolution, ste_revolution_m (z1 x points,), when the
    teeth differ (else None)."""
    summary, arrays = _spurdyn.mesh(_study(study))
    return Result(json.loads(summary), arrays)


def modes(study):
    """The natural frequencies and mode shapes of the model linearised at
    the mean mesh stiffness (`spurdyn modes`): a Result with the names of
    its JSON, and .record with frequency_hz (n,) and shape (n, 6), the
    mass-normalised shapes over motor, pinion, gear, load, y1, y2."""
    summary, arrays = _spurdyn.modes(_study(study))
    return Result(json.loads(summary), arrays)


def simulate(study, record=False):
    """The steady state of a study (`spurdyn simulate`): a Result with the
    names of its JSON; with record=True also .record, the window's time
    series: t_s, accel_pinion_m_s2, accel_gear_m_s2, dte_m, dte_rate_m_s,
    force_N (float64) and contact_pairs (int32)."""
    summary, rec = _spurdyn.simulate(_study(study), bool(record))
    return Result(summary, rec)


def simulate_many(studies, lanes=0, threads=0):
    """simulate() for many studies at once, in the vector lanes (lanes 0:
    as many as pay; 1 the scalar path; 4 or 8) on threads (0: two); each
    Result equals simulate()'s for that study."""
    out = _spurdyn.simulate_many([_study(s) for s in studies], int(lanes), int(threads))
    return [Result(summary) for summary, _ in out]


def tolerance(study, progress=None):
    """The Monte Carlo over per-tooth profile errors of the study's
    [tolerance] section (`spurdyn tolerance`): a Result with the names of its
    JSON (levels, their ISO 1328-1 classes, the statistics healthy and
    pitted, the largest tolerance under the target). The draws run in the
    vector lanes on tolerance.threads threads. progress, if given, is called
    on this thread as progress(done, total, elapsed_s) while the draws run
    (and once at the end); a true return stops the study
    (KeyboardInterrupt, as Ctrl-C)."""
    return Result(json.loads(_spurdyn.tolerance(_study(study), progress)))


def spectrum(study):
    """The spectrum of the pinion bearing acceleration at steady state
    (`spurdyn spectrum`): a Result with the names of its JSON (mesh
    harmonics, sidebands, indicators, Welch settings), and .record with
    freq_hz (bins,) and psd_accel_pinion_m2_s4_per_hz (bins,) as psd.csv,
    sideband_amplitude_m_s2 (harmonics, 2 sidebands + 1), order -s..+s,
    column s the harmonic itself), and window, the recorded window as
    simulate()'s record."""
    summary, arrays = _spurdyn.spectrum(_study(study))
    return Result(json.loads(summary), arrays)


def optimise(study, progress=None):
    """The best relief, shift and tolerance of the study's [optimise]
    section, healthy and (optimise.pitted) with the pit, beside the baseline
    and the classic rule (`spurdyn optimise`): a Result with the names of
    its JSON (each row's design as study keys, objective, objective_pitted,
    status; outcome), and .record with the convergence history, objective
    and best_so_far (evaluations,), in the objective's unit. A search that
    finds no feasible design is a row without numbers (outcome "no feasible
    design"), not an exception. progress(done, total, elapsed_s) as for
    tolerance(): done counts evaluations."""
    summary, arrays = _spurdyn.optimise(_study(study), progress)
    return Result(json.loads(summary), arrays)


def sweep(study, progress=None):
    """The steady-state metrics at every point of the study's [sweep] plan
    (`spurdyn sweep`): a Result with the names of its JSON (axes, points
    with their values, metrics and status). With sweep.spectra, .record
    holds psd_accel_pinion_m2_s4_per_hz and frequency_hz (points, bins);
    with sweep.traces, accel_pinion_m_s2 (points, samples) over
    time_mesh_periods (samples,), two mesh periods centred on each point's
    largest |acceleration|; a point not run or failed is NaN. Without
    either, .record is None. progress(done, total, elapsed_s) as for
    tolerance()."""
    summary, arrays = _spurdyn.sweep(_study(study), False, progress)
    return Result(json.loads(summary), arrays)


def table(study, progress=None):
    """The optimal relief at every point of the study's [sweep] plan, beside
    the baseline and the classic rule (`spurdyn table`): a Result with the
    names of its JSON. progress as for sweep()."""
    summary, _ = _spurdyn.sweep(_study(study), True, progress)
    return Result(json.loads(summary))
