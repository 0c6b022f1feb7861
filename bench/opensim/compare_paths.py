#!/usr/bin/env python3
"""Muscle-tendon lengths and moment arms along a motion: OpenSim 4.6 vs myodyn-osim.

OpenSim side (subprocess, temporary working directory): one State stepped through the frames in
time order (so each PathWrap's memory of the previous frame is what OpenSim's analyses see),
every coordinate set from the file (rotations from degrees when inDegrees=yes, except Coupled
coordinates, which OpenSim writes in radians), `realizePosition`, then `Muscle.getLength` and
`Muscle.computeMomentArm` (MomentArmSolver; coupler included) for each (muscle, coordinate)
pair myodyn reports a moment arm for in some frame. myodyn side: `examples/run_paths.rs`
(moment arms are plain partials; the dependent coordinate's arm times the coupler's slope, here
taken as d(dependent)/d(independent) by finite difference of the two columns, is added to the
independent one, as OpenSim's MomentArmSolver does).

Prints, per muscle, the largest length difference and the largest moment-arm difference (with
the coordinate and frame), worst first.

Usage (repository root):
    /work/main/.venv-tools/bin/python bench/opensim/compare_paths.py MODEL COORDS
        [--myodyn target/debug/examples/run_paths] [--top 25] [--frames N]
"""
import argparse, csv, json, os, subprocess, sys, tempfile, time
from collections import defaultdict
import numpy as np

OSIM = r'''
import sys, json, math, opensim as osim
model_path, coords_path, pairs_path, out_path, nmax = sys.argv[1:6]
nmax = int(nmax)
model = osim.Model(model_path)
s = model.initSystem()
cs = model.getCoordinateSet()
sto = osim.Storage(coords_path)
labels = sto.getColumnLabels()
lab = [labels.get(i) for i in range(labels.getSize())]
indeg = sto.isInDegrees()
pairs = json.load(open(pairs_path))
mus = model.getMuscles()
out = open(out_path, "w")
out.write("frame,time,muscle,quantity,value\n")
n = min(sto.getSize(), nmax)
for k in range(n):
    row = sto.getStateVector(k)
    t = row.getTime()
    d = row.getData()
    for i in range(cs.getSize()):
        c = cs.get(i)
        name = c.getName()
        if name not in lab:
            continue
        v = d.get(lab.index(name) - 1)
        if indeg and c.getMotionType() == 1:
            v = math.radians(v)
        c.setLocked(s, False)
        c.setValue(s, v, False)
    model.realizePosition(s)
    for i in range(mus.getSize()):
        m = mus.get(i)
        out.write(f"{k},{t},{m.getName()},length,{m.getLength(s):.15e}\n")
        for cn in pairs.get(m.getName(), []):
            out.write(f"{k},{t},{m.getName()},{cn},{m.computeMomentArm(s, cs.get(cn)):.15e}\n")
print("OPENSIM_VERSION", osim.__version__)
'''


def load(path):
    d = defaultdict(dict)  # (muscle, quantity) -> {frame: value}
    times = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            k = int(r["frame"])
            times[k] = float(r["time"])
            d[(r["muscle"], r["quantity"])][k] = float(r["value"])
    return d, times


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model"); ap.add_argument("coords")
    ap.add_argument("--myodyn", default="target/debug/examples/run_paths")
    ap.add_argument("--top", type=int, default=25)
    ap.add_argument("--frames", type=int, default=100000)
    ap.add_argument("--series", help="also print this muscle's length and moment arms per frame")
    ap.add_argument("--coupled", default="knee_angle_r_beta:knee_angle_r,knee_angle_l_beta:knee_angle_l",
                    help="dependent:independent pairs whose arms OpenSim folds together")
    a = ap.parse_args()
    model, coords = os.path.abspath(a.model), os.path.abspath(a.coords)
    work = tempfile.mkdtemp()
    t = time.perf_counter()
    subprocess.run([a.myodyn, model, coords, f"{work}/my.csv"], check=True)
    t_my = time.perf_counter() - t
    my, times = load(f"{work}/my.csv")
    coupled = dict(x.split(":") for x in a.coupled.split(",") if x)
    pairs = defaultdict(set)
    for (m, q) in my:
        if q != "length":
            pairs[m].add(coupled.get(q, q))
    json.dump({m: sorted(v) for m, v in pairs.items()}, open(f"{work}/pairs.json", "w"))
    open(f"{work}/run.py", "w").write(OSIM)
    t = time.perf_counter()
    p = subprocess.run([sys.executable, f"{work}/run.py", model, coords, f"{work}/pairs.json", f"{work}/os.csv", str(a.frames)],
                       cwd=work, capture_output=True, text=True)
    t_os = time.perf_counter() - t
    if p.returncode != 0:
        print(p.stdout[-2000:], p.stderr[-3000:]); sys.exit(2)
    os_, _ = load(f"{work}/os.csv")
    frames = sorted({k for v in os_.values() for k in v})
    worst = {}
    for m in sorted(set(pairs) | {mm for (mm, q) in os_ if q == "length"}):
        L_os = np.array([os_[(m, "length")][k] for k in frames])
        L_my = np.array([my[(m, "length")].get(k, np.nan) for k in frames])
        dl = np.abs(L_os - L_my)
        kl = int(np.nanargmax(dl))
        best = (0.0, "", -1, 0.0, 0.0)
        for q in pairs.get(m, []):
            r_os = np.array([os_[(m, q)].get(k, 0.0) for k in frames])
            r_my = np.array([my.get((m, q), {}).get(k, 0.0) for k in frames])
            for dep, ind in coupled.items():
                if ind == q:
                    r_my = r_my + np.array([my.get((m, dep), {}).get(k, 0.0) for k in frames])
            dr = np.abs(r_os - r_my)
            j = int(np.argmax(dr))
            if dr[j] > best[0]:
                best = (dr[j], q, frames[j], r_os[j], r_my[j])
        worst[m] = (dl[kl], frames[kl], L_os[kl], L_my[kl]) + best
    order = sorted(worst, key=lambda m: -max(worst[m][0], worst[m][4]))
    print(f"{os.path.basename(model)} on {os.path.basename(coords)}: {len(frames)} frames; myodyn {t_my:.2f} s, "
          f"OpenSim {t_os:.1f} s")
    print(f"{'muscle':14s} {'max|dL| m':>10s} {'frame':>5s} {'max|dr| m':>10s} coordinate (frame: OpenSim / myodyn)")
    for m in order[:a.top]:
        dl, kl, lo, lm, dr, q, kr, ro, rm = worst[m]
        print(f"{m:14s} {dl:10.2e} {kl:5d} {dr:10.2e} {q} ({kr}: {ro:.6f} / {rm:.6f})")
    if a.series:
        qs = sorted(pairs.get(a.series, []))
        print("frame  L OpenSim  dL  " + "  ".join(f"{q}: OpenSim/myodyn" for q in qs))
        for k in frames:
            row = [f"{k:4d} {os_[(a.series, 'length')][k]:.9f} {my[(a.series, 'length')][k] - os_[(a.series, 'length')][k]:9.1e}"]
            for q in qs:
                rm = my.get((a.series, q), {}).get(k, 0.0) + sum(my.get((a.series, d), {}).get(k, 0.0) for d, i in coupled.items() if i == q)
                row.append(f"{os_[(a.series, q)].get(k, 0.0):9.6f}/{rm:9.6f}")
            print("  ".join(row))
    big = [m for m in order if max(worst[m][0], worst[m][4]) > 1e-6]
    print(f"muscles with a length or moment-arm difference > 1e-6 m: {len(big)} of {len(worst)}")
    json.dump({m: list(map(lambda x: x if not isinstance(x, np.generic) else x.item(), v)) for m, v in worst.items()},
              open(f"{work}/worst.json", "w"))
    print("details:", f"{work}/worst.json")


if __name__ == "__main__":
    main()
