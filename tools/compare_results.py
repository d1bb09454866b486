#!/usr/bin/env python3
"""How far two results folders' numbers are apart.

usage: tools/compare_results.py OLD NEW [--all]

For every CSV and JSON file both folders hold (results/<study>/...), the
largest relative differences of its quantities (the four largest, by
column or key), |new - old| / max(|old|, floor)
(floor: 1e-9 of the column's or key's largest magnitude, so that a value
that is zero in one and 1e-17 in the other does not count), and where it
is. A CSV file whose shape differs (header, rows) is said to; a JSON file's
new and missing keys are named. Only files
that differ are listed, unless --all.
"""
import csv
import json
import math
import os
import re
import sys


def numbers_csv(path):
    with open(path, encoding="utf-8") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def flat_json(v, prefix=""):
    if isinstance(v, dict):
        for k, x in v.items():
            yield from flat_json(x, f"{prefix}.{k}" if prefix else k)
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from flat_json(x, f"{prefix}[{i}]")
    else:
        yield prefix, v


def as_float(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return None


def compare(pairs, scale_of, name_of):
    """pairs: (where, old, new); scale_of(where): the largest magnitude
    of that column or key; name_of(where): the quantity (column, or key
    without its indices). Returns ({quantity: worst relative difference},
    words that differ)."""
    worst, words = {}, []
    for where, a, b in pairs:
        fa, fb = as_float(a), as_float(b)
        if fa is None or fb is None or isinstance(a, bool) or isinstance(b, bool):
            if a != b and not (fa is not None and fb is not None):
                words.append(where)
            continue
        if math.isnan(fa) and math.isnan(fb):
            continue
        if math.isnan(fa) != math.isnan(fb):
            words.append(where)
            continue
        d = abs(fb - fa) / max(abs(fa), 1e-9 * scale_of(where), 1e-300)
        q = name_of(where)
        if d > worst.get(q, 0.0):
            worst[q] = d
    return worst, words


def compare_csv(old, new):
    ho, ro = numbers_csv(old)
    hn, rn = numbers_csv(new)
    if ho != hn or len(ro) != len(rn):
        return None
    scale = [max((abs(v) for v in (as_float(r[c]) for r in ro) if v is not None and
                  math.isfinite(v)), default=0.0) for c in range(len(ho))]
    pairs = ((f"{ho[c]} row {i + 1}", a[c], b[c]) for i, (a, b) in enumerate(zip(ro, rn))
             for c in range(len(ho)))
    return compare(pairs, lambda w: scale[ho.index(w.rsplit(" row ", 1)[0])],
                   lambda w: w.rsplit(" row ", 1)[0])


def compare_json(old, new):
    with open(old, encoding="utf-8") as f:
        jo = dict(flat_json(json.load(f)))
    with open(new, encoding="utf-8") as f:
        jn = dict(flat_json(json.load(f)))
    skip = ("spurdyn_version", "command")
    pairs = [(k, jo[k], jn[k]) for k in jo if k in jn and not k.endswith(skip)]
    worst, words = compare(pairs, lambda w: abs(as_float(jo[w]) or 0.0),
                           lambda w: re.sub(r"\[\d+\]", "[]", w))
    added = sorted({re.sub(r"\[\d+\]", "[]", k).split(".")[-2 if "." in k else 0]
                    for k in set(jn) - set(jo)})
    gone = sorted({re.sub(r"\[\d+\]", "[]", k) for k in set(jo) - set(jn)})
    return worst, words + [f"new {a}" for a in added] + [f"no {g}" for g in gone]


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 2:
        sys.exit(__doc__)
    old, new = args
    show_all = "--all" in sys.argv
    for study in sorted(os.listdir(new)):
        d_new, d_old = os.path.join(new, study), os.path.join(old, study)
        if not os.path.isdir(d_new) or not os.path.isdir(d_old):
            continue
        for name in sorted(os.listdir(d_new)):
            if not name.endswith((".csv", ".json")) or name == "manifest.json":
                continue
            a, b = os.path.join(d_old, name), os.path.join(d_new, name)
            if not os.path.exists(a):
                print(f"{study}/{name}: new")
                continue
            r = (compare_csv if name.endswith(".csv") else compare_json)(a, b)
            if r is None:
                print(f"{study}/{name}: shape differs")
                continue
            worst, words = r
            top = sorted(((d, q) for q, d in worst.items() if d > 0), reverse=True)
            if top or words or show_all:
                parts = [f"{q} {d:.2g}" for d, q in top[:4]] + (["..."] if len(top) > 4 else [])
                extra = f"; {', '.join(words[:4])}" if words else ""
                print(f"{study}/{name}: {', '.join(parts) or 'equal'}{extra}")


main()
