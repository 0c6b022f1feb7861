#!/usr/bin/env python3
"""Checks `myodyn convert TRIAL.c3d --opensim DIR` against OpenSim 4.6 (and ezc3d for markers).

Usage: python convert_check.py PATH/TO/myodyn [--tol 1e-6] [C3D ...]
       (default C3Ds: the jump and the Vicon walk of /work/shared/data)

For each C3D, in a temporary folder:
1. runs `myodyn convert C3D --opensim DIR --json` and keeps its JSON (each foot's reaction as
   myodyn's plates-to-feet stage gives it, rotated into OpenSim's axes, full precision);
2. loads DIR/<trial>.trc with opensim.TimeSeriesTableVec3 and opensim.MarkerData and compares
   the markers with the C3D's points read by ezc3d, rotated by the JSON's rotation (mm);
3. loads DIR/<trial>_grf.xml with opensim.ExternalLoads(xml, True), its data file as an
   opensim.Storage, connects each ExternalForce (`right`, `left`) to a copy of
   subject01.osim (bodies calcn_r, calcn_l) -- and, as the ID tool does, adds the ExternalLoads
   to a second copy and calls initSystem (it then reads its datafile itself) -- and evaluates getForceAtTime, getPointAtTime and
   getTorqueAtTime at every 5th sample time and at every sample time within 20 ms of a contact
   edge; compares with myodyn's reaction (max abs difference must be <= tol; where myodyn's CoP
   is undefined the written load must be 0);
4. checks the frame: the rotation is orthonormal with det +1, +Y is up (the vertical force of
   the loaded feet is positive).
Prints one line per trial and foot with the max differences; exit status 1 on any failure.
OpenSim writes logs beside the model, so everything runs in the temporary folder.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared", "data")
DEFAULT = [
    os.path.join(DATA, "jump", "vertical_jump_sample_jump2.c3d"),
    os.path.join(DATA, "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"),
]
MODEL = os.path.join(DATA, "opensim-gait10dof18musc", "subject01.osim")


def check_trial(exe, c3d, tol, work):
    import opensim as osim
    import ezc3d

    trial = os.path.splitext(os.path.basename(c3d))[0]
    out = os.path.join(work, trial)
    p = subprocess.run([exe, "convert", c3d, "--opensim", out, "--json"], capture_output=True, text=True)
    if p.returncode != 0:
        print(f"FAIL {trial}: myodyn convert failed: {p.stderr.strip()}")
        return False
    js = json.loads(p.stdout)
    ok = True
    R = np.array(js["rotation_lab_to_opensim"])
    orth = np.abs(R @ R.T - np.eye(3)).max()
    det = np.linalg.det(R)
    if orth > 1e-12 or abs(det - 1) > 1e-12:
        print(f"FAIL {trial}: rotation not proper: |RR'-I| = {orth:.2e}, det = {det}")
        ok = False

    # (TRC via OpenSim, C3D via ezc3d) => marker differences
    trc = os.path.join(out, trial + ".trc")
    table = osim.TimeSeriesTableVec3(trc)
    md = osim.MarkerData(trc)
    labels = list(table.getColumnLabels())
    c = ezc3d.c3d(c3d)
    pts = c["data"]["points"][:3]  # (3, n_points, n_frames), file units
    units = c["parameters"]["POINT"]["UNITS"]["value"][0].strip()
    to_mm = {"mm": 1.0, "cm": 10.0, "m": 1000.0}[units]
    names = c["parameters"]["POINT"]["LABELS"]["value"]
    nf = table.getNumRows()
    if nf != pts.shape[2] or md.getNumFrames() != nf or md.getNumMarkers() != len(labels):
        print(f"FAIL {trial}: TRC has {nf} rows / MarkerData {md.getNumFrames()} frames x {md.getNumMarkers()} markers, C3D {pts.shape[2]} frames")
        ok = False
    dmax = 0.0
    n_cmp = 0
    # myodyn renames repeated labels X -> X_2, ...; compare the labels that are unique in the file
    for j, lab in enumerate(labels):
        if names.count(lab) != 1:
            continue
        k = names.index(lab)
        col = table.getDependentColumn(lab)
        for f in range(0, nf, 7):
            v = col[f]
            got = np.array([v.get(0), v.get(1), v.get(2)])
            want = R @ (pts[:, k, f] * to_mm)
            if np.all(np.isfinite(got)) and np.all(np.isfinite(want)) and np.any(want != 0):
                dmax = max(dmax, np.abs(got - want).max())
                n_cmp += 1
    # C3D float storage: the TRC has more digits than the file; 1e-3 mm covers float32 rounding
    if dmax > 1e-3 or n_cmp == 0:
        print(f"FAIL {trial}: markers differ from ezc3d by {dmax:.3e} mm ({n_cmp} samples)")
        ok = False
    print(f"{trial}: markers {len(labels)} x {nf} frames, TRC vs ezc3d rotated max |d| = {dmax:.2e} mm over {n_cmp} samples")

    if js.get("feet") is None:
        print(f"{trial}: no force plates (warning: {js['warnings'][-1] if js['warnings'] else ''})")
        return ok
    # (ExternalLoads xml, mot) => OpenSim's applied force, point, torque
    model_copy = os.path.join(work, "subject01.osim")
    if not os.path.exists(model_copy):
        shutil.copy(MODEL, model_copy)
    cwd = os.getcwd()
    os.chdir(out)  # the ExternalLoads datafile is relative to the xml's folder
    try:
        model = osim.Model(model_copy)
        model.finalizeFromProperties()
        loads = osim.ExternalLoads(trial + "_grf.xml", True)
        storage = osim.Storage(loads.getDataFileName())
        t = np.array(js["feet"]["time"])
        forces = {}
        for i in range(loads.getSize()):
            ef = loads.get(i)
            ef.setDataSource(storage)
            ef.finalizeFromProperties()
            ef.connectToModel(model)
            forces[ef.getName()] = ef
        # as the ID tool does: the ExternalLoads reads its own datafile when the model connects
        model2 = osim.Model(model_copy)
        loads2 = osim.ExternalLoads(trial + "_grf.xml", True)
        model2.addModelComponent(loads2)
        model2.initSystem()
        forces2 = {loads2.get(i).getName(): loads2.get(i) for i in range(loads2.getSize())}
    finally:
        os.chdir(cwd)
    if sorted(forces) != ["left", "right"] or sorted(forces2) != ["left", "right"]:
        print(f"FAIL {trial}: ExternalForces {sorted(forces)}, expected left and right")
        return False
    for name, body in [("right", "calcn_r"), ("left", "calcn_l")]:
        ef = forces[name]
        foot = js["feet"][name]
        F = np.array(foot["force"]).T
        P = np.array(foot["point"]).T
        T = np.array(foot["torque"]).T
        if ef.get_applied_to_body() != body or ef.get_force_expressed_in_body() != "ground" or ef.get_point_expressed_in_body() != "ground":
            print(f"FAIL {trial} {name}: applied to {ef.get_applied_to_body()}, expressed in {ef.get_force_expressed_in_body()}/{ef.get_point_expressed_in_body()}")
            ok = False
        loaded = np.abs(F).max(axis=1) > 0
        edges = np.flatnonzero(np.diff(loaded.astype(int)) != 0)
        idx = set(range(0, len(t), 5)) | {len(t) - 1}
        w = int(round(0.02 * (len(t) - 1) / (t[-1] - t[0])))
        for e in edges:
            idx |= set(range(max(0, e - w), min(len(t), e + w + 1)))
        d = {"force": 0.0, "point": 0.0, "torque": 0.0}
        for k in sorted(idx):
            tk = float(t[k])
            for e in (ef, forces2[name]):
                for key, fn, want in [("force", e.getForceAtTime, F[k]), ("point", e.getPointAtTime, P[k]), ("torque", e.getTorqueAtTime, T[k])]:
                    v = fn(tk)
                    got = np.array([v.get(0), v.get(1), v.get(2)])
                    d[key] = max(d[key], np.abs(got - want).max())
        n_loaded = int(loaded.sum())
        fy = F[loaded, 1] if n_loaded else np.array([0.0])
        up_ok = n_loaded == 0 or np.percentile(fy, 5) > 0
        line = f"{trial} {name} ({body}): {len(idx)} times, {n_loaded} loaded samples, peak Fy {fy.max():.1f} N; max |OpenSim - myodyn| force {d['force']:.2e} N, point {d['point']:.2e} m, torque {d['torque']:.2e} N·m"
        bad = max(d.values()) > tol or not up_ok
        print(("FAIL " if bad else "") + line + ("" if up_ok else " (vertical force not along +Y)"))
        ok &= not bad
    return ok


def main():
    args = sys.argv[1:]
    if not args:
        print(__doc__)
        return 2
    exe = os.path.abspath(args.pop(0))
    tol = 1e-6
    if args[:1] == ["--tol"]:
        tol = float(args[1])
        args = args[2:]
    files = args or DEFAULT
    ok = True
    files = [os.path.abspath(f) for f in files]
    cwd = os.getcwd()
    with tempfile.TemporaryDirectory(prefix="myodyn-convert-check-") as work:
        os.chdir(work)  # opensim writes opensim.log into the working directory
        for f in files:
            if not os.path.exists(f):
                print(f"SKIPPED (data absent): {f}")
                continue
            ok &= check_trial(exe, f, tol, work)
        os.chdir(cwd)
    print("OK" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
