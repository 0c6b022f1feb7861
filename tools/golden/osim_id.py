#!/usr/bin/env python3
"""Golden file for myodyn-osim: OpenSim's InverseDynamicsSolver on gait10dof18musc.

For a few frames of the reference IK (q from the file, u and udot from numpy central
differences of it — any values work, they are inputs recorded in the golden file), OpenSim
computes the generalized forces with muscles disabled and no external loads, so the test can
demand agreement to 1e-6 N·m / N for the same q, u, udot.

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_id.py \
        ../shared/data/opensim-gait10dof18musc crates/osim/tests/golden/osim_id_gait10dof.txt
"""
import sys
import numpy as np
import opensim as osim

data, out = sys.argv[1], sys.argv[2]
model = osim.Model(f"{data}/subject01.osim")
for i in range(model.getForceSet().getSize()):
    model.getForceSet().get(i).set_appliesForce(False)
state = model.initSystem()
cs = model.getCoordinateSet()
coords = [cs.get(i) for i in range(cs.getSize())]
names = [c.getName() for c in coords]
# Simbody orders q/u by tree level (BFS), not like the coordinate set: find each
# coordinate's slot (q == u here: no quaternions).
for i, c in enumerate(coords):
    c.setValue(state, 0.1 * (i + 1), False)
qv = [state.getQ().get(k) for k in range(state.getNQ())]
slot = [min(range(len(qv)), key=lambda k: abs(qv[k] - 0.1 * (i + 1))) for i in range(len(coords))]
assert sorted(slot) == list(range(len(coords)))

ik = osim.TimeSeriesTable(f"{data}/reference/IK/subject01_walk_IK.mot")
t = np.array(ik.getIndependentColumn())
cols = {}
for n, c in zip(names, coords):
    v = ik.getDependentColumn(n).to_numpy()
    if c.getMotionType() == osim.Coordinate.Rotational:
        v = np.deg2rad(v)
    cols[n] = v
dt = t[1] - t[0]
frames = [10, 40, 75, 110, 140]
solver = osim.InverseDynamicsSolver(model)
rows = []
for k in frames:
    q = [cols[n][k] for n in names]
    u = [np.gradient(cols[n], dt)[k] for n in names]
    a = [np.gradient(np.gradient(cols[n], dt), dt)[k] for n in names]
    for c, qi, ui in zip(coords, q, u):
        c.setValue(state, qi, False)
        c.setSpeedValue(state, ui)
    model.realizeVelocity(state)
    udot = osim.Vector(len(a), 0.0)
    for i, ai in enumerate(a):
        udot.set(slot[i], ai)
    tau = solver.solve(state, udot)
    rows.append((k, q, u, a, [tau.get(slot[i]) for i in range(len(coords))]))

with open(out, "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} InverseDynamicsSolver (Python), muscles disabled, no external loads\n")
    f.write(f"# command: .venv-tools/bin/python tools/golden/osim_id.py {data} {out}\n")
    f.write("# coordinates (coordinate-set order): " + " ".join(names) + "\n")
    f.write("# each frame: 4 lines: 'frame k', q (rad|m), u (rad/s|m/s), udot, tau (N m|N)\n")
    for k, q, u, a, tau in rows:
        f.write(f"frame {k}\n")
        for v in (q, u, a, tau):
            f.write(" ".join(f"{x:.17g}" for x in v) + "\n")
print("wrote", out)
