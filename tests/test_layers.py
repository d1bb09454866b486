#!/usr/bin/env python3
"""The modules' layering, checked on every build (TAP).

The modules in the order they may depend on each other: a module may
include the public header of a module before it in LAYERS (or its own),
never one after it. A module's private headers live in its folder and are
included only there, but for those SHARED_PRIVATE lists. Tests and benchmarks include public headers, and a
private header only where they are about that module's internals (listed
in INTERNAL). A header belongs to the module of the same name but for
those in HEADER_MODULE.

usage: test_layers.py SOURCE_ROOT
"""
import os
import re
import sys

LAYERS = [
    "core",       # status codes and diagnostics
    "geometry",   # ISO 21771 pair geometry and design checks
    "mesh",       # tooth-pair and mesh stiffness
    "contact",    # relief, errors, quasi-static contact and STE
    "solver",     # ODE integration (knows nothing about gears)
    "model",      # the six-DOF model: parameters, right-hand side, events
    "sim",        # steady state, measures, lanes, shooting
    "case",       # one case: builder and runner
    "signal",     # spectra and indicators (knows nothing about gears)
    "nonlinear",  # Poincare sections, bifurcation, Lyapunov
    "optim",      # the optimiser
    "tolerance",  # ISO 1328 and the Monte Carlo of profile errors
    "study",      # study files: keys, parsing, resolving every section
    "sweep",      # plans of study points, their runner and evaluation
    "output",     # files, CSV, JSON and figures
    "cli",        # the spurdyn command
]

HEADER_MODULE = {"status": "core", "simulate": "sim", "version": "core"}

# module -> private headers of another module it may include: sim runs the
# model (its run state), and the lane kernels read the model's constants
# and share its mesh force template
SHARED_PRIVATE = {
    "sim": {"model/model_lanes.h", "model/mesh_force_tmpl.h", "model/model_run.h"},
}

# test or benchmark file -> the private headers it may include
INTERNAL = {
    "tests/test_mesh.c": {"mesh_internal.h"},
    "tests/test_model.c": {"model/model_run.h"},
    "tests/test_extended.c": {"model/model_run.h"},
    "bench/bench_sim.c": {"model/model_run.h"},
    "tests/test_optim.c": {"schedule.h", "ipopt_fd.h"},
    "tests/fuzz/fuzz_journal.c": {"journal_record.h"},
    "bench/bench_mesh.c": {"mesh_internal.h"},
}
TEST_HELPERS = {"tap.h", "design.h", "timing.h"}

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def module_of_header(name):
    base = os.path.splitext(os.path.basename(name))[0]
    return HEADER_MODULE.get(base, base)


def main(root):
    failures = []
    checked = 0
    rank = {m: i for i, m in enumerate(LAYERS)}
    src = os.path.join(root, "src")
    pub = os.path.join(root, "include", "spurdyn")
    # every source folder is a known module
    for m in sorted(os.listdir(src)):
        if os.path.isdir(os.path.join(src, m)) and m not in rank:
            failures.append(f"src/{m}/ is not a module of LAYERS")
    files = []
    for m in LAYERS:
        d = os.path.join(src, m)
        if os.path.isdir(d):
            for f in sorted(os.listdir(d)):
                if f.endswith((".c", ".h")):
                    files.append((m, os.path.join(d, f), d))
    for f in sorted(os.listdir(pub)):
        if f.endswith(".h") or f.endswith(".h.in"):
            m = module_of_header(f.replace(".in", ""))
            if m not in rank:
                failures.append(f"include/spurdyn/{f} belongs to no module of LAYERS")
                continue
            files.append((m, os.path.join(pub, f), None))
    for m, path, folder in files:
        rel = os.path.relpath(path, root)
        text = open(path, encoding="utf-8").read()
        for inc in INCLUDE.findall(text):
            checked += 1
            if inc.startswith("spurdyn/"):
                other = module_of_header(inc)
                if other not in rank:
                    failures.append(f"{rel}: includes {inc}, of no module")
                elif rank[other] > rank[m]:
                    failures.append(f"{rel} ({m}) includes {inc} ({other}), a module above it")
            elif inc in SHARED_PRIVATE.get(m, set()):
                if not os.path.exists(os.path.join(src, inc)):
                    failures.append(f"{rel}: includes \"{inc}\", which does not exist")
            elif folder is None or not os.path.exists(os.path.join(folder, inc)):
                failures.append(f"{rel}: includes \"{inc}\", not a header of its own module")
    for top in ("tests", "bench"):
        for dirpath, _, names in os.walk(os.path.join(root, top)):
            for f in sorted(names):
                if not f.endswith((".c", ".h")):
                    continue
                path = os.path.join(dirpath, f)
                rel = os.path.relpath(path, root)
                allowed = INTERNAL.get(rel, set()) | TEST_HELPERS
                for inc in INCLUDE.findall(open(path, encoding="utf-8").read()):
                    checked += 1
                    if not inc.startswith("spurdyn/") and inc not in allowed:
                        failures.append(f"{rel}: includes the private header \"{inc}\"")
    print(f"ok 1 - {checked} includes checked against the layers "
          f"{' -> '.join(LAYERS)}" if not failures else
          f"not ok 1 - {len(failures)} include(s) break the layering")
    for f in failures:
        print(f"#   {f}")
    print("1..1")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
