#!/usr/bin/env python3
"""Writes a smooth coordinates file for a model with OpenSim's own writer, as its IK does:
independent coordinates follow sinusoids inside their ranges, each CoordinateCouplerConstraint's
dependent coordinate is set from its function, locked coordinates stay at their default, and
the file is converted to degrees by SimbodyEngine.convertRadiansToDegrees (Rotational
coordinates only: a Coupled coordinate stays in radians, as in OpenSim's IK output).
For models shipped without a motion (Leg6Dof9Musc) so that compare_id.py / compare_so.py can
run on them.

Usage: .venv-tools/bin/python bench/opensim/make_motion.py MODEL.osim OUT.mot [seconds] [rate_hz]
"""
import os, sys, tempfile
import numpy as np
_here = os.getcwd(); os.chdir(tempfile.gettempdir())
import opensim as osim
os.chdir(_here)

model_path, out = sys.argv[1], os.path.abspath(sys.argv[2])
secs = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
rate = float(sys.argv[4]) if len(sys.argv) > 4 else 100.0
model = osim.Model(model_path)
state = model.initSystem()
cs = model.getCoordinateSet()
coords = [cs.get(i) for i in range(cs.getSize())]
dep = {}
for i in range(model.getConstraintSet().getSize()):
    k = osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get(i))
    if k is not None and k.get_isEnforced():
        dep[k.getDependentCoordinateName()] = (k.getIndependentCoordinateNames().get(0), k.getFunction(),
                                               float(k.getPropertyByName("scale_factor").toString()))
t = np.arange(0.0, secs + 1e-9, 1.0 / rate)
vals = {}
for i, c in enumerate(coords):
    n = c.getName()
    if n in dep:
        continue
    lo, hi = c.getRangeMin(), c.getRangeMax()
    if c.getDefaultLocked() or not (np.isfinite(lo) and np.isfinite(hi)):
        vals[n] = np.full_like(t, c.getDefaultValue()); continue
    mid, amp = 0.5 * (lo + hi), 0.3 * (hi - lo)
    vals[n] = mid + amp * np.sin(2 * np.pi * (0.7 + 0.13 * i) * t + 0.5 * i)
for n, (ind, f, s) in dep.items():
    vals[n] = np.array([s * f.calcValue(osim.Vector(1, x)) for x in vals[ind]])
labels = osim.ArrayStr(); labels.append("time")
for c in coords:
    labels.append(c.getName())
st = osim.Storage()
st.setColumnLabels(labels)
for k, tk in enumerate(t):
    v = osim.ArrayDouble()
    for c in coords:
        v.append(float(vals[c.getName()][k]))
    st.append(float(tk), v)
st.setInDegrees(False)
model.getSimbodyEngine().convertRadiansToDegrees(st)
st.setName("motion")
st.printResult(st, os.path.splitext(os.path.basename(out))[0], os.path.dirname(out), -1, os.path.splitext(out)[1])
print("wrote", out, "; coupled (radians):", [c.getName() for c in coords if c.getMotionType() == 3])
