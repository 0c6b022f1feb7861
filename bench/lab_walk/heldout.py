#!/usr/bin/env python3
"""Issue 13's held-out check: the pinned planar leg study run by myodyn on Vicon walks that
myodyn was not developed on, each stance compared with the Plug-in Gait moments stored in the
file; prints r / RMS per case and the medians over the cases.

Cases (CASES below): Vicon trials with Plug-in Gait kinetics and force plates that are public
and stored in ../shared/data/c3d (see its EXPECTED.json for provenance); with --btk DIR also
BTK_CASES from a checkout of github.com/Biomechanical-ToolKit/BTKData (c3d.org samples 4 and 9,
BTK's own Plug-in Gait walks: 60/100/120 Hz, DEC and Intel, +X/-X/+Y, 2 and 3 plates). Every
plate that a foot struck alone is a case (a stance); a stance where Plug-in Gait's own moment has
gaps is not compared. Joint centres are Plug-in Gait's own points (hip *FEP, knee *FEO,
ankle *TIO) given as `landmarks`, the toe its *TOE marker, as the judges' cases do.

Per case:
  1. which plate each foot struck: the foot (ankle centre *TIO) nearest the plate's centre of
     pressure over the loaded samples (ezc3d's platform output);
  2. body mass, when the file stores none: from Plug-in Gait's normalised ankle force *AnkleForce
     (N/kg, the force between shank and foot) against the plate force over the samples above
     50 % of the mean loaded force: in quasi-static mid-stance |GRF - m_foot g| = M |F_ankle/M|
     with m_foot = 0.0145 M (Dempster, as Plug-in Gait), solved by fixed-point iteration; the
     spread over the frames is printed (it is what the foot's acceleration leaves);
  2b. myodyn's own body mass: the study run once without mass_kg (value and source, or the
     error saying how to give it);
  3. a study (issue 13's pinned keys: [subject] mass_kg, [model] leg3 + side, [markers] C3D +
     landmarks + cutoff_hz = 6, [forces] the same C3D) in a temp dir, run with the myodyn
     binary (`--myodyn`, default target/debug/myodyn);
  4. the metric of myodyn_lab::agreement::pig_agreement: ours / M against s * PiG_X / 1000
     (s = -1 ankle and hip, +1 knee), both low-passed at 6 Hz (2nd-order filtfilt), r and RMS
     over the frames with that plate's Fz >= max(25 N, 10 % BW).

Usage: /work/main/.venv-tools/bin/python bench/lab_walk/heldout.py [--myodyn BIN] [--keep DIR] [--btk DIR]
Tools: ezc3d 1.7.2, NumPy, SciPy from the peer venv (read-only).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import ezc3d
import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
DATA = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "c3d"))
G = 9.80665
THRESHOLDS = {"ankle": (-1.0, 0.95, 0.15), "knee": (1.0, 0.88, 0.22), "hip": (-1.0, 0.93, 0.25)}
MEDIANS = {"ankle": 0.06, "knee": 0.13, "hip": 0.12}

# (name, file, side); every plate that the foot struck alone is a case (a stance).
CASES = [
    ("sample03 gait-pig left (Vicon 370, 50 Hz, DEC INT, +X)", "c3dorg_sample03_gait-pig.c3d", "L"),
    ("sample03 gait-pig right (Vicon 370, 50 Hz, DEC INT, +X)", "c3dorg_sample03_gait-pig.c3d", "R"),
]

# With --btk DIR (a checkout of github.com/Biomechanical-ToolKit/BTKData, 6aee093, whose
# Input/C3DSamples holds c3d.org samples and other Vicon Plug-in Gait trials): more labs.
BTK_CASES = [
    ("c3d.org sample04 sub_labels {side} (Vicon, 60 Hz, DEC, -X, prefix Matt:, no mass stored)", "Input/C3DSamples/c3d.org/sample04/sub_labels.c3d"),
    ("c3d.org sample09 PlugInC3D {side} (Vicon, 60 Hz, DEC, +X, no mass stored)", "Input/C3DSamples/c3d.org/sample09/PlugInC3D.c3d"),
    ("BTK FunctionalWalk {side} (Vicon, 120 Hz, Intel, +X, 3 plates)", "Input/C3DSamples/others/FunctionalWalk.c3d"),
    ("BTK parameterOverflow {side} (Vicon, 100 Hz, DEC, 3 plates, 32.7 kg)", "Input/C3DSamples/others/parameterOverflow.c3d"),
    ("BTK PiG_Motion3_FF {side} (Vicon, 100 Hz, Intel, 3 plates)", "Input/C3DSamples/PiG/PiG_Motion3_FF.c3d"),
    ("BTK PiG_Motion-FlatFoot-Full {side} (Vicon, 100 Hz, Intel, 2 plates)", "Input/C3DSamples/PiG/PiG_Motion-FlatFoot-Full.c3d"),
]


def lowpass(x, fs, fc=6.0):
    b, a = signal.butter(2, fc, fs=fs)
    return signal.filtfilt(b, a, x, axis=0)


def load(path):
    c = ezc3d.c3d(path, extract_forceplat_data=True)
    p = c["parameters"]
    labels = [l.strip() for l in p["POINT"]["LABELS"]["value"]]
    bare = [l.split(":", 1)[-1] for l in labels]
    rate = float(p["POINT"]["RATE"]["value"][0])
    pts = c["data"]["points"][:3]
    n = pts.shape[2]
    plates = []
    for pl in c["data"]["platform"]:
        spf = pl["force"].shape[1] // n
        f = pl["force"][:, : n * spf].reshape(3, n, spf).mean(axis=2).T
        cop = pl["center_of_pressure"][:, : n * spf].reshape(3, n, spf).mean(axis=2).T
        plates.append((f, cop))
    mass = None
    if "PROCESSING" in p and "Bodymass" in p["PROCESSING"]:
        mass = float(p["PROCESSING"]["Bodymass"]["value"][0])
    return dict(c=c, labels=labels, bare=bare, rate=rate, pts=pts, n=n, plates=plates, mass=mass,
                first0=int(c["header"]["points"]["first_frame"]),
                units=p["POINT"]["UNITS"]["value"][0].strip())


def point(d, name):
    return d["pts"][:, d["bare"].index(name), :].T  # (n, 3) in file units


def plates_of(d, side):
    """The plates struck by this foot alone (ankle centre nearest the CoP)."""
    found = []
    for k, (f, cop) in enumerate(d["plates"]):
        loaded = np.linalg.norm(f, axis=1) > 50
        if loaded.sum() < 3:
            continue
        dist = {}
        for s in "LR":
            a = point(d, s + "TIO")[loaded]
            ok = np.all(np.isfinite(a), axis=1)
            dist[s] = np.median(np.linalg.norm((a[ok] - cop[loaded][ok])[:, :2], axis=1))
        other = "R" if side == "L" else "L"
        if dist[side] < 250 and dist[other] > 2 * dist[side]:
            found.append(k)
    return found


def mass_from_ankle_force(d, side, k):
    f = d["plates"][k][0]
    fa = point(d, side + "AnkleForce")  # N/kg
    mag = np.linalg.norm(f, axis=1)
    loaded = mag > 50
    sel = loaded & (mag > 0.5 * mag[loaded].mean()) & np.all(np.isfinite(fa), axis=1)
    na = np.linalg.norm(fa[sel], axis=1)
    up = np.array([0.0, 0.0, 1.0])
    m = np.median(mag[sel] / na)
    for _ in range(20):
        per = np.linalg.norm(f[sel] - 0.0145 * m * G * up, axis=1) / na
        m = np.median(per)
    return m, np.percentile(per, 25), np.percentile(per, 75), int(sel.sum())


def run_myodyn(binary, c3d, side, mass, workdir, tag):
    """The pinned study; mass None: `[subject]` without mass_kg (myodyn finds it or says why not)."""
    s = "left" if side == "L" else "right"
    toml = f"""[subject]
{"" if mass is None else f"mass_kg = {mass:.4f}"}
[model]
builtin = "leg3"
side = "{s}"
[markers]
file = "{c3d}"
landmarks = {{ hip = "{side}FEP", knee = "{side}FEO", ankle = "{side}TIO", toe = "{side}TOE" }}
cutoff_hz = 6.0
[forces]
file = "{c3d}"
"""
    sp = os.path.join(workdir, f"study_{side}{tag}.toml")
    with open(sp, "w") as fh:
        fh.write(toml)
    out = os.path.join(workdir, f"out_{side}{tag}")
    r = subprocess.run([binary, "run", sp, "--out", out], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"myodyn failed ({r.returncode}): {r.stderr.strip()[-2000:]}")
    tab = np.genfromtxt(os.path.join(out, "joint_moments.csv"), delimiter=",", names=True)
    with open(os.path.join(out, "summary.json")) as fh:
        summ = json.load(fh)
    return tab, summ


def agreement(rate, ours_nm, pig_x, sign, mass, stance):
    idx = np.where(stance)[0]
    a, b = idx[0], idx[-1]
    ok = np.isfinite(ours_nm) & np.isfinite(pig_x)
    if not ok[a : b + 1].all():
        return float("nan"), float("nan")
    while a > 0 and ok[a - 1]:
        a -= 1
    while b + 1 < len(ok) and ok[b + 1]:
        b += 1
    fo = lowpass(ours_nm[a : b + 1] / mass, rate)
    fp = lowpass(sign * pig_x[a : b + 1] / 1000.0, rate)
    sel = idx - a
    return np.corrcoef(fo[sel], fp[sel])[0, 1], np.sqrt(np.mean((fo[sel] - fp[sel]) ** 2))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--myodyn", default=os.path.join(ROOT, "target", "debug", "myodyn"))
    ap.add_argument("--keep", help="keep the studies and outputs in this directory")
    ap.add_argument("--btk", help="a BTKData checkout (github.com/Biomechanical-ToolKit/BTKData): adds BTK_CASES")
    args = ap.parse_args()
    print(f"ezc3d, numpy {np.__version__}, scipy {__import__('scipy').__version__}; myodyn {args.myodyn}")
    results = {j: [] for j in THRESHOLDS}
    all_ok = True
    work = args.keep or tempfile.mkdtemp(prefix="myodyn_heldout_")
    os.makedirs(work, exist_ok=True)
    cases = [(name, os.path.join(DATA, fname), side) for name, fname, side in CASES]
    if args.btk:
        cases += [(name.format(side=side), os.path.join(args.btk, rel), side) for name, rel in BTK_CASES for side in "LR"]
    for name, path, side in cases:
        if not os.path.exists(path):
            print(f"{name}: SKIPPED (data absent: {path})")
            continue
        d = load(path)
        assert d["units"] == "mm"
        ks = plates_of(d, side)
        if not ks:
            print(f"{name}: no plate struck by this foot alone")
            continue
        if d["mass"] is not None:
            mass, msrc = d["mass"], "PROCESSING:Bodymass"
        else:
            mass, q1, q3, nf = mass_from_ankle_force(d, side, ks[0])
            msrc = f"|plate F - m_foot g| / |{side}AnkleForce| over {nf} frames (IQR {q1:.2f}..{q3:.2f})"
        case_dir = os.path.join(work, os.path.splitext(os.path.basename(path))[0])
        os.makedirs(case_dir, exist_ok=True)
        # myodyn's own body mass (mass_kg omitted): the value and source, or its error
        try:
            _, s0 = run_myodyn(args.myodyn, path, side, None, case_dir, "_nomass")
            own = f"{s0.get('body_mass_kg', float('nan')):.2f} kg from {s0.get('body_mass_source', '?')}"
        except RuntimeError as e:
            own = "error: " + str(e).splitlines()[-1][-300:]
        try:
            tab, summ = run_myodyn(args.myodyn, path, side, mass, case_dir, "")
        except RuntimeError as e:
            print(f"{name}: {e}")
            all_ok = False
            continue
        print(f"{name}: plates {[k + 1 for k in ks]}, body mass {mass:.2f} kg ({msrc}); "
              f"lab frame: {summ.get('lab_frame', {}).get('description', '?')}")
        print(f"    myodyn with mass_kg omitted: {own}")
        for w in summ.get("warnings", []):
            print(f"    warning: {w}")
        t_frames = (d["first0"] + np.arange(d["n"])) / d["rate"]
        cols = {}
        for joint in THRESHOLDS:
            col = np.full(d["n"], np.nan)
            for t, v in zip(np.atleast_1d(tab["time"]), np.atleast_1d(tab[f"{joint}_moment"])):
                i = int(round((t - t_frames[0]) * d["rate"]))
                if 0 <= i < d["n"] and abs(t_frames[i] - t) < 0.25 / d["rate"]:
                    col[i] = v
            cols[joint] = col
        for k in ks:
            fz = d["plates"][k][0][:, 2]
            stance = fz >= max(25.0, 0.1 * mass * G)
            print(f"  plate {k + 1}: stance {stance.sum()} frames")
            for joint, label in (("ankle", "AnkleMoment"), ("knee", "KneeMoment"), ("hip", "HipMoment")):
                sign, rmin, rmsmax = THRESHOLDS[joint]
                pig = point(d, side + label)[:, 0]
                if not np.isfinite(pig[stance]).all():
                    print(f"    {joint:5s}: Plug-in Gait's {side}{label} has gaps in this stance: not compared")
                    continue
                r, rms = agreement(d["rate"], cols[joint], pig, sign, mass, stance)
                ok = r >= rmin and rms <= rmsmax
                all_ok &= bool(ok)
                results[joint].append(rms)
                print(f"    {joint:5s}: r = {r:.3f} (>= {rmin}), RMS = {rms:.3f} N m/kg (<= {rmsmax})  {'ok' if ok else 'FAIL'}")
    print("medians over the cases:")
    for joint, v in results.items():
        if v:
            med = float(np.median(v))
            ok = med <= MEDIANS[joint]
            all_ok &= ok
            print(f"  {joint:5s}: median RMS {med:.3f} N m/kg over {len(v)} cases (<= {MEDIANS[joint]})  {'ok' if ok else 'FAIL'}")
    print(f"outputs in {work}")
    return 0 if all_ok else 1


if __name__ == "__main__":
    sys.exit(main())
