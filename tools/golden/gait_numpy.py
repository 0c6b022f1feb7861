"""Golden for crates/gait: Vicon walk knee flexion over its gait cycles, by an independent route.

Reads ../shared/data/c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d with ezc3d (not
myodyn-mocap), takes the file's EVENT group (Foot Strike, contexts Left/Right), the sagittal (x)
component of LKneeAngles / RKneeAngles, times t = (frame - 1) / rate with absolute frame numbers,
and for each foot strike to next foot strike of the same side resamples the angle at
101 points by numpy.interp (linear in time); then mean and SD (ddof = 1) per side and percent.

Writes crates/gait/tests/golden/vicon_knee_numpy.csv (side,cycle,percent,knee_flexion_deg;
cycle = 1.. then 'mean' and 'sd' rows), with '#' provenance lines.

Run from the repository root: /work/main/.venv-tools/bin/python tools/golden/gait_numpy.py
"""
import os
import sys

import ezc3d
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SRC = os.path.join(ROOT, "..", "shared", "data", "c3d", "c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")
OUT = os.path.join(ROOT, "crates", "gait", "tests", "golden", "vicon_knee_numpy.csv")

c = ezc3d.c3d(SRC)
p = c["parameters"]
rate = float(p["POINT"]["RATE"]["value"][0])
first = int(c["header"]["points"]["first_frame"])  # ezc3d: 0-based, i.e. (frame - 1) of the first frame
labels = p["POINT"]["LABELS"]["value"]
pts = c["data"]["points"]
n = pts.shape[2]
t = (first + np.arange(n)) / rate
ev_l = p["EVENT"]["LABELS"]["value"]
ev_c = p["EVENT"]["CONTEXTS"]["value"]
ev_t = np.asarray(p["EVENT"]["TIMES"]["value"])[1]

rows = []
for side, lab in (("left", "LKneeAngles"), ("right", "RKneeAngles")):
    knee = pts[0, labels.index(lab), :].astype(float)
    fs = sorted(float(tt) for l, cx, tt in zip(ev_l, ev_c, ev_t) if l == "Foot Strike" and cx.lower() == side)
    curves = []
    for k in range(len(fs) - 1):
        tq = fs[k] + (fs[k + 1] - fs[k]) * np.arange(101) / 100.0
        tq[-1] = fs[k + 1]
        y = np.interp(tq, t, knee)
        curves.append(y)
        rows += [(side, str(k + 1), j, y[j]) for j in range(101)]
    a = np.vstack(curves)
    m, s = a.mean(axis=0), a.std(axis=0, ddof=1)
    rows += [(side, "mean", j, m[j]) for j in range(101)]
    rows += [(side, "sd", j, s[j]) for j in range(101)]

with open(OUT, "w") as f:
    f.write("# tool: numpy.interp %s, ezc3d %s (reader), python %s\n" % (np.__version__, ezc3d.__version__ if hasattr(ezc3d, "__version__") else "?", sys.version.split()[0]))
    f.write("# command: .venv-tools/bin/python tools/golden/gait_numpy.py\n")
    f.write("# source: c3d.org sample00 Vicon pyCGM2 CGM24 Walking01 (../shared/data/c3d), LKneeAngles/RKneeAngles x, EVENT Foot Strike\n")
    f.write("side,cycle,percent,knee_flexion_deg\n")
    for r in rows:
        f.write("%s,%s,%d,%.12g\n" % r)
print("wrote", OUT, len(rows), "rows")
