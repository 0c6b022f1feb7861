#!/usr/bin/env python3
"""Issue 13's independent check: sagittal joint moments of the left leg on the c3d.org Vicon
walk against the Plug-in Gait moments stored in the same file.

(a) An independent planar Newton-Euler (numpy/scipy + ezc3d, nothing from myodyn):
    * lab frame: up = plate normal from FORCE_PLATFORM:CORNERS oriented along the mean loaded
      ground reaction; forward = mean horizontal displacement of LASI/RASI/LPSI/RPSI over the
      trial (no snapping); right = forward x up; sagittal coordinates x = forward, y = up;
    * points LHJC_CGM_2.4, LKJC_CGM_2.4, LAJC_CGM_2.4, LTOE projected on (x, y);
    * ground reaction from ezc3d's platform output (force on the subject, CoP), averaged over the
      10 analog samples of each frame; its moment about the lab origin M = x_cop Fy - y_cop Fx;
    * 2nd-order Butterworth run forward-backward (scipy.signal.filtfilt) at 6 Hz on the markers
      AND on Fx, Fy, M;
    * Winter's Table 4.1 (Dempster) segments: foot ankle->toe 0.0145 M, COM 0.5, radius of
      gyration about the COM 0.475 L; shank knee->ankle 0.0465 M, COM 0.433 from the knee, 0.302 L;
      thigh hip->knee 0.100 M, COM 0.433 from the hip, 0.323 L; g = 9.80665 m/s^2;
    * accelerations by numpy.gradient twice; moments of the proximal segment ON the distal one,
      counter-clockwise positive viewed from the subject's right (about +z = right).
(b) With --myodyn joint_moments.csv (columns time,hip_moment,knee_moment,ankle_moment in N m;
    time = (frame - 1) / rate with the file's absolute 1-based frame numbers, which is what
    myodyn's C3D reader puts in MarkerSet.time: the first frame, 63, is at 0.62 s), the same
    comparison for myodyn's moments (rows matched to frames by time).

Comparison (the same as myodyn_lab::agreement::pig_agreement): ours / body mass and
s * PiG_X / 1000 (PiG stores N mm per kg despite POINT:MOMENT_UNITS = Nmm; s = -1 ankle and
hip, +1 knee), both low-passed at 6 Hz (2nd-order filtfilt), r and RMS over the left stance on
the plate (frames with plate Fz >= max(25 N, 10 % body weight)).

Usage: /work/main/.venv-tools/bin/python bench/lab_walk/pig_compare.py [--c3d FILE] [--myodyn CSV]
"""
import argparse
import os
import sys

import ezc3d
import numpy as np
from scipy import signal

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared", "data", "c3d",
                                        "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d"))
G = 9.80665
THRESHOLDS = {"ankle": (-1.0, 0.95, 0.15), "knee": (1.0, 0.88, 0.22), "hip": (-1.0, 0.93, 0.25)}


def lowpass(x, fs, fc=6.0):
    b, a = signal.butter(2, fc, fs=fs)
    return signal.filtfilt(b, a, x, axis=0)


def unit(v):
    return v / np.linalg.norm(v)


def load(path):
    c = ezc3d.c3d(path, extract_forceplat_data=True)
    p = c["parameters"]
    rate = float(p["POINT"]["RATE"]["value"][0])
    labels = [l.strip() for l in p["POINT"]["LABELS"]["value"]]
    pts = c["data"]["points"][:3] / 1000.0  # mm -> m (POINT:UNITS = mm checked below)
    assert p["POINT"]["UNITS"]["value"][0].strip() == "mm"
    first0 = int(c["header"]["points"]["first_frame"])  # 0-based in ezc3d: 62 -> frame 63
    mass = float(p["PROCESSING"]["Bodymass"]["value"][0])
    n = pts.shape[2]
    plat = c["data"]["platform"][0]
    spf = plat["force"].shape[1] // n
    f = plat["force"][:, : n * spf].reshape(3, n, spf).mean(axis=2).T  # N, on the subject
    cop = plat["center_of_pressure"][:, : n * spf].reshape(3, n, spf) / 1000.0
    fa = plat["force"][:, : n * spf].reshape(3, n, spf)
    corners = np.array(p["FORCE_PLATFORM"]["CORNERS"]["value"])[:, :, 0].T / 1000.0
    return dict(rate=rate, labels=labels, pts=pts, first0=first0, mass=mass, n=n, force=f,
                cop_a=cop, force_a=fa, corners=corners)


def frame_axes(d):
    c = d["corners"]
    nrm = unit(np.cross(c[0] - c[1], c[0] - c[3]))
    loaded = np.linalg.norm(d["force"], axis=1) > 50
    if nrm @ d["force"][loaded].sum(axis=0) < 0:
        nrm = -nrm
    up = nrm
    disp = []
    for lab in ("LASI", "RASI", "LPSI", "RPSI"):
        tr = d["pts"][:, d["labels"].index(lab), :].T
        ok = np.all(np.isfinite(tr), axis=1) & (np.linalg.norm(tr, axis=1) > 0)
        idx = np.where(ok)[0]
        v = tr[idx[-1]] - tr[idx[0]]
        disp.append(v - (v @ up) * up)
    fwd = unit(np.mean(disp, axis=0))
    return fwd, up, np.cross(fwd, up)


def planar_id(d, fwd, up):
    rate, m_body = d["rate"], d["mass"]
    dt = 1.0 / rate

    def sag(lab):
        tr = d["pts"][:, d["labels"].index(lab), :].T
        return lowpass(np.stack([tr @ fwd, tr @ up], axis=1), rate)

    hip, knee, ankle, toe = (sag(l) for l in ("LHJC_CGM_2.4", "LKJC_CGM_2.4", "LAJC_CGM_2.4", "LTOE"))
    # Ground reaction at frames: mean force; moment about the lab origin from the analog CoP.
    fa, ca = d["force_a"], d["cop_a"]
    fx_a, fy_a = np.einsum("i,ijk->jk", fwd, fa), np.einsum("i,ijk->jk", up, fa)
    cx_a, cy_a = np.einsum("i,ijk->jk", fwd, ca), np.einsum("i,ijk->jk", up, ca)
    m_a = np.where(np.isfinite(cx_a), cx_a * fy_a - cy_a * fx_a, 0.0)
    fz_raw = fy_a.mean(axis=1)
    grf = lowpass(np.stack([fx_a.mean(axis=1), fy_a.mean(axis=1), m_a.mean(axis=1)], axis=1), rate)
    F, Mo = grf[:, :2], grf[:, 2]

    def cross(a, b):
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    def segment(prox, dist, frac_mass, com_frac, rg):
        L = np.median(np.linalg.norm(prox - dist, axis=1))
        m = frac_mass * m_body
        com = prox + com_frac * (dist - prox)
        acc = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)
        th = np.unwrap(np.arctan2(prox[:, 1] - dist[:, 1], prox[:, 0] - dist[:, 0]))
        alpha = np.gradient(np.gradient(th, dt), dt)
        return m, com, acc, m * (rg * L) ** 2, alpha

    g = np.array([0.0, -G])
    # foot: proximal = ankle, distal = toe
    m, c, a, I, al = segment(ankle, toe, 0.0145, 0.5, 0.475)
    Fa = m * a - F - m * g
    Ma = I * al - cross(ankle - c, Fa) - (Mo - cross(c, F))
    # shank: knee -> ankle
    m, c, a, I, al = segment(knee, ankle, 0.0465, 0.433, 0.302)
    Fk = m * a + Fa - m * g
    Mk = I * al + Ma - cross(knee - c, Fk) + cross(ankle - c, Fa)
    # thigh: hip -> knee
    m, c, a, I, al = segment(hip, knee, 0.100, 0.433, 0.323)
    Fh = m * a + Fk - m * g
    Mh = I * al + Mk - cross(hip - c, Fh) + cross(knee - c, Fk)
    return {"hip": Mh, "knee": Mk, "ankle": Ma}, fz_raw


def agreement(rate, ours_nm, pig_x, sign, mass, stance):
    """The metric of myodyn_lab::agreement::pig_agreement."""
    idx = np.where(stance)[0]
    a, b = idx[0], idx[-1]
    ok = np.isfinite(ours_nm) & np.isfinite(pig_x)
    assert ok[a : b + 1].all(), "non-finite value inside the stance"
    while a > 0 and ok[a - 1]:
        a -= 1
    while b + 1 < len(ok) and ok[b + 1]:
        b += 1
    fo = lowpass(ours_nm[a : b + 1] / mass, rate)
    fp = lowpass(sign * pig_x[a : b + 1] / 1000.0, rate)
    sel = idx - a
    r = np.corrcoef(fo[sel], fp[sel])[0, 1]
    rms = np.sqrt(np.mean((fo[sel] - fp[sel]) ** 2))
    return r, rms


def report(name, moments, d, stance):
    ok_all = True
    print(f"{name}: stance frames {stance.sum()} (frames {d['first0'] + 1 + np.where(stance)[0][0]}.."
          f"{d['first0'] + 1 + np.where(stance)[0][-1]})")
    for joint, label in (("ankle", "LAnkleMoment"), ("knee", "LKneeMoment"), ("hip", "LHipMoment")):
        sign, rmin, rmsmax = THRESHOLDS[joint]
        pig = d["pts"][0, d["labels"].index(label), :] * 1000.0  # undo the mm -> m of load()
        r, rms = agreement(d["rate"], moments[joint], pig, sign, d["mass"], stance)
        ok = r >= rmin and rms <= rmsmax
        ok_all &= ok
        print(f"  {joint:5s}: r = {r:.3f} (>= {rmin}), RMS = {rms:.3f} N m/kg (<= {rmsmax})  {'ok' if ok else 'FAIL'}")
    return ok_all


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--c3d", default=DEFAULT)
    ap.add_argument("--myodyn", help="myodyn's joint_moments.csv (time,hip_moment,knee_moment,ankle_moment)")
    args = ap.parse_args()
    if not os.path.exists(args.c3d):
        print(f"SKIPPED (data absent): {args.c3d}")
        return 0
    d = load(args.c3d)
    fwd, up, right = frame_axes(d)
    print(f"ezc3d {ezc3d.__version__ if hasattr(ezc3d, '__version__') else '?'}, numpy {np.__version__}, "
          f"scipy {__import__('scipy').__version__}")
    print(f"lab frame: forward {np.round(fwd, 4)}, up {np.round(up, 4)}, right {np.round(right, 4)}; "
          f"body mass {d['mass']} kg; first frame {d['first0'] + 1} at t = {d['first0'] / d['rate']:.2f} s")
    moments, fz = planar_id(d, fwd, up)
    stance = fz >= max(25.0, 0.1 * d["mass"] * G)
    ok = report("independent planar Newton-Euler (Winter/Dempster)", moments, d, stance)
    if args.myodyn:
        tab = np.genfromtxt(args.myodyn, delimiter=",", names=True)
        t_frames = (d["first0"] + np.arange(d["n"])) / d["rate"]
        mine = {}
        for joint in ("hip", "knee", "ankle"):
            col = np.full(d["n"], np.nan)
            for t, v in zip(tab["time"], tab[f"{joint}_moment"]):
                i = int(round((t - t_frames[0]) * d["rate"]))
                if 0 <= i < d["n"] and abs(t_frames[i] - t) < 0.25 / d["rate"]:
                    col[i] = v
            mine[joint] = col
        ok &= report(f"myodyn ({args.myodyn})", mine, d, stance)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
