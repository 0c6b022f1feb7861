#!/usr/bin/env python3
"""Reads every C3D file of one or more directories with ezc3d and with myodyn's reader and
reports, per file, the largest differences.

myodyn side: the example `c3d_dump` of crates/mocap (build it first:
`cargo build --release -p myodyn-mocap --example c3d_dump`), which prints what the reader
reads as JSON. ezc3d side: the `ezc3d` Python package of the private venv
(/work/main/.venv-tools, made by tools/setup_venv.sh).

Compared, in the file's units: frame count; points (x, y, z over samples both readers give
as valid; samples valid in one and missing in the other are counted, `nan≠`: myodyn sets
implausible samples missing, see crates/mocap/src/c3d/mod.rs); analog samples; every force
platform's force (N), moment about the surface centre (N·unit), CoP (unit) and free moment
(N·unit) where |F| > 20 N. `max|d|` is the largest absolute difference, `rel` that divided by
the largest magnitude of the quantity in the file.

    /work/main/.venv-tools/bin/python bench/c3d/compare_ezc3d.py DIR [DIR ...] [--json OUT]

Exit status 0; a file one reader refuses is reported as such (`myodyn: error ...` or
`ezc3d: error ...`).
"""
import glob
import json
import math
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DUMP = os.path.join(ROOT, "target", "release", "examples", "c3d_dump")


def arr(v):
    return np.array([[np.nan if x is None else x for x in row] for row in v], dtype=float)


def diff(a, b):
    """(max abs diff over entries finite in both, scale, count finite in exactly one)."""
    a = np.asarray(a, float)
    b = np.asarray(b, float)
    if a.shape != b.shape:
        return None
    both = np.isfinite(a) & np.isfinite(b)
    one = np.isfinite(a) ^ np.isfinite(b)
    if not both.any():
        return (0.0, 0.0, int(one.sum()))
    d = float(np.max(np.abs(a[both] - b[both])))
    s = float(np.max(np.abs(b[both])))
    return (d, s, int(one.sum()))


def fmt(r):
    if r is None:
        return "shape≠"
    d, s, n = r
    rel = d / s if s > 0 else 0.0
    out = f"{d:.3g} (rel {rel:.1e})"
    if n:
        out += f" nan≠{n}"
    return out


def compare(path):
    import ezc3d

    row = {"file": os.path.basename(path)}
    p = subprocess.run([DUMP, path], capture_output=True, text=True)
    try:
        m = json.loads(p.stdout)
    except json.JSONDecodeError:
        row["myodyn"] = f"no JSON (exit {p.returncode}): {p.stderr.strip()[:200]}"
        return row
    try:
        e = ezc3d.c3d(path, extract_forceplat_data=True)
    except Exception as ex:  # ezc3d refuses the file
        row["ezc3d"] = f"error {ex}"
        row["myodyn"] = m.get("error", "read")
        return row
    if "error" in m:
        row["myodyn"] = "error " + m["error"]
        return row
    ep = e["data"]["points"]  # 4 x n x frames
    row["frames"] = f"{m['n_frames']}/{ep.shape[2]}"
    mp = np.array(
        [[[np.nan if x is None else x for x in s] for s in pt] for pt in m["points"]], float
    )  # n x frames x 3
    if mp.size and ep.size:
        row["points"] = fmt(diff(mp.transpose(2, 0, 1), ep[:3]))
    ea = e["data"]["analogs"]  # 1 x channels x samples
    if m["analogs"] and ea.size:
        row["analogs"] = fmt(diff(arr(m["analogs"]), ea[0]))
    plates = []
    for k, (mpf, epf) in enumerate(zip(m["platforms"], e["data"].get("platform", []))):
        if "error" in mpf:
            plates.append(f"{k+1}: myodyn error {mpf['error'][:80]}")
            continue
        f = arr(mpf["force"]).T
        loaded = np.linalg.norm(epf["force"], axis=0) > 20
        parts = [f"{k+1} (type {mpf['type']})"]
        for name, mine, theirs in [
            ("F", f, epf["force"]),
            ("M", arr(mpf["moment"]).T, epf["moment"]),
            ("CoP", arr(mpf["cop"]).T, epf["center_of_pressure"]),
            ("T", arr(mpf["free_moment"]).T, epf["Tz"]),
        ]:
            if mine.shape != theirs.shape:
                parts.append(f"{name} shape {mine.shape} vs {theirs.shape}")
                continue
            parts.append(f"{name} {fmt(diff(mine[:, loaded], theirs[:, loaded]))}")
        plates.append(" ".join(parts))
    n_e = len(e["data"].get("platform", []))
    if n_e != len(m["platforms"]):
        plates.append(f"plate count myodyn {len(m['platforms'])} vs ezc3d {n_e}")
    row["platforms"] = plates
    row["warnings"] = len(m["warnings"])
    return row


def main():
    args = [a for a in sys.argv[1:]]
    out_json = None
    if "--json" in args:
        i = args.index("--json")
        out_json = args[i + 1]
        del args[i : i + 2]
    if not os.path.exists(DUMP):
        sys.exit(f"build the dumper first: cargo build --release -p myodyn-mocap --example c3d_dump ({DUMP})")
    files = []
    for d in args:
        files += sorted(glob.glob(os.path.join(d, "**", "*.c3d"), recursive=True))
        files += sorted(glob.glob(os.path.join(d, "**", "*.C3D"), recursive=True))
    rows = []
    for f in files:
        r = compare(f)
        rows.append(r)
        line = f"{r['file']}: "
        for k in ["ezc3d", "myodyn", "frames", "points", "analogs"]:
            if k in r:
                line += f"{k} {r[k]}; "
        for pl in r.get("platforms", []):
            line += f"plate {pl}; "
        print(line)
    if out_json:
        with open(out_json, "w") as fh:
            json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
