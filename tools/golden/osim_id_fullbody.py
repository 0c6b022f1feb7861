#!/usr/bin/env python3
"""Golden file for myodyn-osim: OpenSim's InverseDynamicsSolver on any model, a few states.

For a handful of deterministic pseudo-random states (q inside each coordinate's range, u and
udot of a few rad/s, rad/s²; the dependent coordinate of each CoordinateCouplerConstraint
set from its independent one, as IK writes it), OpenSim computes the generalized forces with
every force disabled, no external loads (InverseDynamicsSolver ignores constraints), so the
test can demand agreement to 1e-6 N·m / N for the same q, u, udot. Coordinates are unlocked
and unclamped first (setValue would refuse or clamp; ID does not look at either).
Same file format as osim_id.py.

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_id_fullbody.py \
        ../shared/data/opensim-models/Models/Rajagopal/Rajagopal2016.osim \
        crates/osim/tests/golden/osim_id_rajagopal2016.txt
"""
import os, shutil, sys, tempfile
import numpy as np

path, out = sys.argv[1], os.path.abspath(sys.argv[2])
nstates = int(sys.argv[3]) if len(sys.argv) > 3 else 4
# OpenSim changes into the model's directory while loading it and writes opensim.log into
# the working directory: load a copy in a temporary directory, never in ../shared/data.
work = tempfile.mkdtemp()
shutil.copy(path, work)
os.chdir(work)
import opensim as osim
model = osim.Model(os.path.join(work, os.path.basename(path)))
for i in range(model.getForceSet().getSize()):
    model.getForceSet().get(i).set_appliesForce(False)
cs = model.getCoordinateSet()
coords = [cs.get(i) for i in range(cs.getSize())]
for c in coords:
    c.setDefaultLocked(False)
    c.setDefaultClamped(False)
state = model.initSystem()
names = [c.getName() for c in coords]
for i, c in enumerate(coords):
    c.setValue(state, 0.01 * (i + 1), False)
qv = [state.getQ().get(k) for k in range(state.getNQ())]
slot = [min(range(len(qv)), key=lambda k: abs(qv[k] - 0.01 * (i + 1))) for i in range(len(coords))]
assert sorted(slot) == list(range(len(coords))), "q != u or duplicate slots"
couplers = []
for i in range(model.getConstraintSet().getSize()):
    k = osim.CoordinateCouplerConstraint.safeDownCast(model.getConstraintSet().get(i))
    if k is not None:
        ind = k.getIndependentCoordinateNames()
        assert ind.getSize() == 1
        couplers.append((k.getDependentCoordinateName(), ind.get(0), k.getFunction(), float(k.getPropertyByName("scale_factor").toString())))
rng = np.random.default_rng(20161)
solver = osim.InverseDynamicsSolver(model)
rows = []
for k in range(nstates):
    q = {}
    for c in coords:
        lo, hi = c.getRangeMin(), c.getRangeMax()
        if not (np.isfinite(lo) and np.isfinite(hi)) or hi - lo > 20:
            lo, hi = -0.5, 0.5
        q[c.getName()] = lo + (hi - lo) * rng.uniform(0.2, 0.8)
    for dep, ind, f, s in couplers:
        x = osim.Vector(1, q[ind])
        q[dep] = s * f.calcValue(x)
    u = {n: rng.uniform(-3, 3) for n in names}
    a = {n: rng.uniform(-20, 20) for n in names}
    for c in coords:
        c.setValue(state, q[c.getName()], False)
        c.setSpeedValue(state, u[c.getName()])
    model.realizeVelocity(state)
    udot = osim.Vector(len(coords), 0.0)
    for i, n in enumerate(names):
        udot.set(slot[i], a[n])
    tau = solver.solve(state, udot)
    rows.append((k, [q[n] for n in names], [u[n] for n in names], [a[n] for n in names],
                 [tau.get(slot[i]) for i in range(len(coords))]))

with open(out, "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} InverseDynamicsSolver (Python), all forces disabled, no external loads, model {path.split('/')[-1]}\n")
    f.write(f"# command: .venv-tools/bin/python tools/golden/osim_id_fullbody.py {path} {out} {nstates}\n")
    f.write("# coordinates (coordinate-set order): " + " ".join(names) + "\n")
    f.write("# each frame: 4 lines: 'frame k', q (rad|m), u (rad/s|m/s), udot, tau (N m|N)\n")
    for k, q, u, a, tau in rows:
        f.write(f"frame {k}\n")
        for v in (q, u, a, tau):
            f.write(" ".join(f"{x:.17g}" for x in v) + "\n")
print("wrote", out)
