#!/usr/bin/env python3
"""The finite-element reference over a family of gears: case A's pair with
other pinion tooth counts, shifts and bores, each member through
tools/fe_reference.py, and one table of the tooth-stiffness model and ISO
6336-1 against the finite elements.

A member is z1:x1 (pinion teeth and shift; the gear keeps z2 = 40 and
x2 = 0); with --bores scaled the pinion's bore radius grows with its pitch
radius from case A's 12 mm at z1 = 20 (fixed: 12 mm for every member).
Members spurdyn refuses (an undercut pinion, a pointed tip) are listed with
the reason. A member whose folder already holds a summary of the same mesh
size and positions is read, not solved again, so an interrupted family
resumes.

Writes DIR/<member>/ (fe_reference's outputs), DIR/family.csv (a row per
member and torque) and DIR/family.md (the table)."""
import argparse
import csv
import io
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fe_reference  # noqa: E402
from spurdyn_tool import Failure, main_exit, read_study, spurdyn_command  # noqa: E402

BORE_A_MM, Z1_A = 12.0, 20

COLUMNS = ["member", "z1", "x1", "bore1_mm", "torque_Nm", "status", "mesh_stiffness_fe_N_per_m",
           "model_over_fe", "iso_over_fe", "ppste_fe_um", "ppste_model_um",
           "largest_ste_difference", "largest_ste_difference_extended", "contact_start_fe_mm",
           "contact_start_model_extended_mm", "contact_end_fe_mm",
           "contact_end_model_extended_mm"]


def parse_members(text):
    """[(z1, x1)] from "z1:x1,z1:x1,..."."""
    members = []
    for item in text.split(","):
        try:
            z, x = item.split(":")
            members.append((int(z), float(x)))
        except ValueError:
            raise Failure(2, "--members: %r is not z1:x1 (e.g. 25:0.25)" % item)
    if not members:
        raise Failure(2, "--members is empty")
    return members


def member_name(z1, x1, bores):
    return "z%d-x%g-%s" % (z1, x1, bores)


def bore_of(z1, bores):
    """The pinion's bore radius [mm]: case A's, or grown with the pitch radius."""
    return BORE_A_MM * z1 / Z1_A if bores == "scaled" else BORE_A_MM


def summary_rows(name, z1, x1, bore, summary):
    """family.csv rows of one member's fe_summary.json."""
    rows = []
    k_iso = summary["iso_mesh_stiffness_N_per_m"]
    for t in summary["torques"]:
        k_fe = t["mean_mesh_stiffness_fe_N_per_m"]
        rows.append({"member": name, "z1": z1, "x1": x1, "bore1_mm": bore,
                     "torque_Nm": t["torque_Nm"], "status": "solved",
                     "mesh_stiffness_fe_N_per_m": k_fe,
                     "model_over_fe": t["mean_stiffness_model_over_fe"],
                     "iso_over_fe": k_iso / k_fe, "ppste_fe_um": t["ppste_fe_um"],
                     "ppste_model_um": t["ppste_model_um"],
                     "largest_ste_difference": t["largest_ste_difference"],
                     "largest_ste_difference_extended": t["largest_ste_difference_extended"],
                     "contact_start_fe_mm": t["contact_start_mm"],
                     "contact_start_model_extended_mm": t["contact_start_model_extended_mm"],
                     "contact_end_fe_mm": t["contact_end_mm"],
                     "contact_end_model_extended_mm": t["contact_end_model_extended_mm"]})
    return rows


def table(rows):
    """The markdown table of family.csv's rows."""
    out = ["| z1 | x1 | pinion bore [mm] | torque [N·m] | FE mean mesh stiffness [N/m] | "
           "model / FE | ISO / FE | PPSTE FE / model [µm] | largest STE difference "
           "(rigid / extended) | loaded contact FE [mm] | model, extended [mm] |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        head = "| %d | %g | %.1f | " % (r["z1"], r["x1"], r["bore1_mm"])
        if r["status"] != "solved":
            out.append(head + "– | %s | | | | | | |" % r["status"])
            continue
        out.append(head + "%g | %.4g | %.3f | %.3f | %.2f / %.2f | %.0f %% / %.0f %% | "
                   "%.3f .. %.3f | %.3f .. %.3f |" % (
                       r["torque_Nm"], r["mesh_stiffness_fe_N_per_m"], r["model_over_fe"],
                       r["iso_over_fe"], r["ppste_fe_um"], r["ppste_model_um"],
                       100 * r["largest_ste_difference"],
                       100 * r["largest_ste_difference_extended"], r["contact_start_fe_mm"],
                       r["contact_end_fe_mm"], r["contact_start_model_extended_mm"],
                       r["contact_end_model_extended_mm"]))
    return "\n".join(out) + "\n"


def reusable(path, args, torques):
    """The member's summary if it was solved at these torques and positions
    (and mesh size, if given)."""
    try:
        with open(path) as f:
            s = json.load(f)
        solved = sorted(t["torque_Nm"] for t in s["torques"])
    except (OSError, ValueError, KeyError, TypeError):
        return None
    same = solved == torques and s.get("positions") == args.positions and (
        args.mesh_size is None or abs(s.get("mesh_size_mm", 0) - args.mesh_size) < 1e-12)
    return s if same else None


def write_atomic(path, text):
    """path's new content, in place only once it is whole."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="folder for the family (created)")
    ap.add_argument("--members", default=",".join(
        "%d:%g" % (z, x) for z in (17, 20, 25, 30, 40) for x in (-0.15, 0, 0.25, 0.5)),
        help="z1:x1 pairs, comma-separated (default: z1 17, 20, 25, 30, 40 by x1 -0.15, 0, "
        "0.25, 0.5)")
    ap.add_argument("--bores", choices=("fixed", "scaled", "both"), default="both",
                    help="the pinion's bore: case A's 12 mm, grown with the pinion, or both")
    ap.add_argument("--torques", help="pinion torques [N m] (default: case A's 100)",
                    default="100")
    ap.add_argument("--positions", type=int, default=24,
                    help="pinion positions over one mesh cycle per member (default 24)")
    ap.add_argument("--mesh-size", type=float, help="as fe_reference.py's (default module/150)")
    ap.add_argument("--jobs", type=int, help="as fe_reference.py's")
    ap.add_argument("--spurdyn", help="spurdyn executable (default: build/src/spurdyn)")
    ap.add_argument("--quiet", action="store_true")
    args = ap.parse_args(argv)
    members = parse_members(args.members)
    try:
        torques = sorted(set(float(t) for t in args.torques.split(",")))
    except ValueError:
        raise Failure(2, "--torques %r is not a list of numbers" % args.torques)
    bores = ("fixed", "scaled") if args.bores == "both" else (args.bores,)
    exe = spurdyn_command(args.spurdyn)
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for z1, x1 in members:
        for b in bores:
            name, bore = member_name(z1, x1, b), bore_of(z1, b)
            if b == "scaled" and "fixed" in bores and bore == bore_of(z1, "fixed"):
                continue  # z1 = 20: the scaled bore is the fixed one
            folder = os.path.join(args.out, name)
            summary = reusable(os.path.join(folder, "fe_summary.json"), args, torques)
            if summary is None:
                sets = ["gear.z1=%d" % z1, "gear.x1=%.17g" % x1, "gear.bore_radius1_mm=%.17g" % bore]
                try:  # spurdyn refuses a design it cannot cut (status 2: bad input)
                    read_study(exe, None, sets)
                except Failure as e:
                    if e.status != 2:
                        raise
                    reason = re.sub(r"^(spurdyn: error: )?(--set \S+: )*", "", str(e).strip())
                    rows.append({"member": name, "z1": z1, "x1": x1, "bore1_mm": bore,
                                 "status": "refused (%s)" % reason})
                    continue
                sub = ["--out", folder, "--torques", args.torques, "--positions",
                       str(args.positions), "--spurdyn", exe] + sum((["--set", s] for s in sets), [])
                for flag, value in (("--mesh-size", args.mesh_size), ("--jobs", args.jobs)):
                    if value is not None:
                        sub += [flag, str(value)]
                if args.quiet:
                    sub.append("--quiet")
                else:
                    print("fe family: %s" % name, file=sys.stderr, flush=True)
                fe_reference.main(sub)
                summary = reusable(os.path.join(folder, "fe_summary.json"), args, torques)
            rows += summary_rows(name, z1, x1, bore, summary)
    text = io.StringIO()
    w = csv.DictWriter(text, fieldnames=COLUMNS, lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in COLUMNS})
    write_atomic(os.path.join(args.out, "family.csv"), text.getvalue())
    write_atomic(os.path.join(args.out, "family.md"), table(rows))
    if not args.quiet:
        print("fe family: wrote %s" % args.out, file=sys.stderr)
    return 0


if __name__ == "__main__":
    main_exit("fe_family", main)
