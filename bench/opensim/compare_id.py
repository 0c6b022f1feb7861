#!/usr/bin/env python3
"""Side-by-side: OpenSim 4.6 InverseDynamicsTool vs myodyn-osim on the same inputs.

Any model + coordinates + external loads. OpenSim runs in a temporary directory (nothing is
written beside the inputs); myodyn runs through the library (`cargo run --release -p
myodyn-osim --example run_id`, `processing = "opensim"`). Frames are matched by time
(within 1e-6 s) and the script prints, per generalized-force column, the largest absolute
difference, and the worst column overall. Exit status 1 if a column exceeds the tolerance
(1e-3 N·m for `_moment`, 1e-2 N for `_force`) or is missing on one side.

Run from the repository root with the private venv:
    .venv-tools/bin/python bench/opensim/compare_id.py MODEL.osim COORDS.mot [--loads X.xml]
        [--cutoff 6] [--start T0] [--end T1] [--exclude Muscles]
Examples (see bench/opensim/README.md for the full list and the figures):
    .venv-tools/bin/python bench/opensim/compare_id.py \
        ../shared/data/opensim-gait10dof18musc/subject01.osim \
        ../shared/data/opensim-gait10dof18musc/reference/IK/subject01_walk_IK.mot \
        --loads ../shared/data/opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.xml --cutoff 6
"""
import argparse, os, subprocess, sys, tempfile, time, shutil
import numpy as np
_here = os.getcwd(); os.chdir(tempfile.gettempdir())  # opensim.log is opened at import
import opensim as osim
os.chdir(_here)


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    labels = lines[k + 1].split("\t")
    data = np.array([[float(x) for x in l.split("\t")] for l in lines[k + 2:] if l.strip()])
    return labels, data


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model"); ap.add_argument("coords")
    ap.add_argument("--loads"); ap.add_argument("--cutoff", type=float, default=-1.0)
    ap.add_argument("--start", type=float); ap.add_argument("--end", type=float)
    ap.add_argument("--exclude", default="Muscles")
    ap.add_argument("--myodyn", default="target/release/examples/run_id",
                    help="the run_id example binary (built if absent)")
    a = ap.parse_args()
    model, coords = os.path.abspath(a.model), os.path.abspath(a.coords)
    loads = os.path.abspath(a.loads) if a.loads else None
    work = tempfile.mkdtemp()
    here = os.getcwd()
    os.chdir(work)  # opensim.log and any other output go here
    tool = osim.InverseDynamicsTool()
    tool.setModelFileName(model)
    tool.setCoordinatesFileName(coords)
    tool.setLowpassCutoffFrequency(a.cutoff)
    if loads:
        tool.setExternalLoadsFileName(loads)
    excl = osim.ArrayStr()
    for e in a.exclude.split():
        excl.append(e)
    tool.setExcludedForces(excl)
    sto = osim.Storage(coords)
    tool.setStartTime(a.start if a.start is not None else sto.getFirstTime())
    tool.setEndTime(a.end if a.end is not None else sto.getLastTime())
    tool.setResultsDir(work); tool.setOutputGenForceFileName("osim_id.sto")
    t0 = time.perf_counter(); tool.run(); t_osim = time.perf_counter() - t0
    os.chdir(here)
    exe = a.myodyn
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-p", "myodyn-osim", "--example", "run_id"], check=True)
    t0 = time.perf_counter()
    subprocess.run([exe, model, coords, loads or "-", str(a.cutoff), f"{work}/myodyn_id.sto"], check=True)
    t_my = time.perf_counter() - t0
    lo, do = read_sto(f"{work}/osim_id.sto")
    lm, dm = read_sto(f"{work}/myodyn_id.sto")
    # Match frames by time.
    pairs = [(i, j) for i, t in enumerate(do[:, 0]) for j in np.nonzero(np.abs(dm[:, 0] - t) < 1e-6)[0][:1]]
    print(f"model {os.path.basename(model)}: OpenSim {osim.__version__} {len(do)} frames in {t_osim:.2f} s; "
          f"myodyn {len(dm)} frames in {t_my:.2f} s (process); {len(pairs)} frames compared")
    if len(pairs) < len(do):
        print(f"  FAIL: {len(do) - len(pairs)} OpenSim frames have no myodyn frame at the same time")
    bad = len(pairs) < len(do)
    worst = (0.0, "")
    io, jm = [p[0] for p in pairs], [p[1] for p in pairs]
    for c, lab in enumerate(lo[1:], 1):
        if lab not in lm:
            print(f"  {lab:36s} MISSING in myodyn (its columns: {lm[1:6]}...)"); bad = True; continue
        d = np.max(np.abs(do[io, c] - dm[jm, lm.index(lab)]))
        tol = 1e-3 if lab.endswith("_moment") else 1e-2
        flag = "" if d <= tol else "  > tolerance"
        bad |= d > tol
        print(f"  {lab:36s} max |diff| {d:.3e}{flag}")
        if d > worst[0]:
            worst = (d, lab)
    extra = [l for l in lm[1:] if l not in lo]
    if extra:
        print(f"  columns only in myodyn: {extra}"); bad = True
    print(f"worst column: {worst[1]} {worst[0]:.3e}; {'FAIL' if bad else 'PASS'}")
    shutil.rmtree(work)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
