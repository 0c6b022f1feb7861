#!/usr/bin/env python3
"""Compare every CSV (and the numbers of summary.json) of two `myodyn run` output folders.

Usage: compare_outputs.py BASELINE_DIR NEW_DIR [--rel 1e-6] [--abs 1e-9]

A value passes when |new - base| <= rel * |base| + abs. Headers and row counts must be equal.
Prints, per file, the largest absolute difference and the worst ratio |d| / (rel |base| + abs),
and exits 1 if any value fails or a file is missing. Standard library only.
"""
import argparse
import csv
import json
import math
import os
import sys


def numbers(obj, path=""):
    """Flatten the numbers of a JSON value into (path, value) pairs."""
    if isinstance(obj, bool):
        return
    if isinstance(obj, (int, float)):
        yield path, float(obj)
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from numbers(v, f"{path}.{k}")
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from numbers(v, f"{path}[{i}]")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("base")
    ap.add_argument("new")
    ap.add_argument("--rel", type=float, default=1e-6)
    ap.add_argument("--abs", type=float, default=1e-9)
    a = ap.parse_args()
    ok = True
    files = sorted(f for f in os.listdir(a.base) if f.endswith((".csv", ".json")))
    if not files:
        print(f"no CSV/JSON in {a.base}")
        return 1
    for name in files:
        pb, pn = os.path.join(a.base, name), os.path.join(a.new, name)
        if not os.path.exists(pn):
            print(f"FAIL {name}: missing in {a.new}")
            ok = False
            continue
        pairs = []  # (where, base, new)
        if name.endswith(".json"):
            jb = dict(numbers(json.load(open(pb))))
            jn = dict(numbers(json.load(open(pn))))
            if jb.keys() != jn.keys():
                print(f"FAIL {name}: keys differ {sorted(jb.keys() ^ jn.keys())}")
                ok = False
                continue
            pairs = [(k, jb[k], jn[k]) for k in jb]
        else:
            rb = list(csv.reader(open(pb)))
            rn = list(csv.reader(open(pn)))
            if rb[0] != rn[0] or len(rb) != len(rn):
                print(f"FAIL {name}: header or row count differs ({len(rb)} vs {len(rn)} rows)")
                ok = False
                continue
            for i, (x, y) in enumerate(zip(rb[1:], rn[1:]), start=2):
                if len(x) != len(y):
                    print(f"FAIL {name}: line {i} has {len(x)} vs {len(y)} fields")
                    ok = False
                    break
                for col, u, v in zip(rb[0], x, y):
                    try:
                        pairs.append((f"line {i} {col}", float(u), float(v)))
                    except ValueError:
                        if u != v:
                            print(f"FAIL {name}: line {i} {col}: {u!r} vs {v!r}")
                            ok = False
        worst, worst_where, dmax = 0.0, "", 0.0
        for where, u, v in pairs:
            if math.isnan(u) or math.isnan(v):
                if not (math.isnan(u) and math.isnan(v)):
                    print(f"FAIL {name}: {where}: {u} vs {v}")
                    ok = False
                continue
            d = abs(v - u)
            dmax = max(dmax, d)
            ratio = d / (a.rel * abs(u) + a.abs)
            if ratio > worst:
                worst, worst_where = ratio, f"{where}: {u!r} vs {v!r}"
        status = "ok  " if worst <= 1.0 else "FAIL"
        ok &= worst <= 1.0
        print(f"{status} {name}: {len(pairs)} values, max |diff| {dmax:.3e}, "
              f"worst |diff|/(rel|base|+abs) {worst:.3e} ({worst_where})")
    print("ALL EQUAL within tolerance" if ok else "DIFFERENCES beyond tolerance")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
