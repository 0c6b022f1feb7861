#!/usr/bin/env python3
"""Golden rigid-tendon muscle capacities from OpenSim 4.6: what its Static Optimization
multiplies each activation by (`Muscle.calcInextensibleTendonActiveFiberForce(state, 1.0)`),
with the path length and lengthening speed it used (`getLength`, `getLengtheningSpeed`).

Models: Rajagopal2016 (80 Millard2012EquilibriumMuscle, non-default curves) and
gait2392_thelen2003muscle (92 Thelen2003Muscle, Af 0.3, Flen 1.8). Poses: 8 per model, every
lower-limb and lumbar coordinate uniform in the middle 80 % of its range and its speed uniform in
[-6, 6] rad/s (NumPy seed 2392), so that fibres shorten and lengthen fast enough to reach the
force-velocity curves' ends.

Writes <outdir>/osim_capacity.csv: model,pose,muscle,length,speed,capacity (m, m/s, N).

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_capacity.py ../shared/data/opensim-models/Models crates/osim/tests/golden
"""
import os, sys, tempfile
import numpy as np
import opensim as osim

models_dir, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
os.chdir(tempfile.mkdtemp())
rng = np.random.default_rng(2392)
rows = []
for tag, rel in [("rajagopal", "Rajagopal/Rajagopal2016.osim"),
                 ("gait2392_thelen", "Gait2392_Simbody/gait2392_thelen2003muscle.osim")]:
    model = osim.Model(os.path.join(models_dir, rel))
    state = model.initSystem()
    cs = model.getCoordinateSet()
    names = [cs.get(i).getName() for i in range(cs.getSize())]
    span = [n for n in names if (n.endswith(("_r", "_l")) or n.startswith("lumbar")) and "beta" not in n
            and not n.startswith(("arm", "elbow", "pro_sup", "wrist"))]
    for k in range(8):
        model.initStateWithoutRecreatingSystem(state)  # as StaticOptimization::record
        for n in span:
            c = cs.get(n)
            lo, hi = c.getRangeMin(), c.getRangeMax()
            c.setValue(state, lo + (0.1 + 0.8 * rng.random()) * (hi - lo), False)
            c.setSpeedValue(state, 12 * rng.random() - 6)
        for side in "rl":
            if f"knee_angle_{side}_beta" in names:
                cs.get(f"knee_angle_{side}_beta").setValue(state, cs.get(f"knee_angle_{side}").getValue(state), False)
                cs.get(f"knee_angle_{side}_beta").setSpeedValue(state, cs.get(f"knee_angle_{side}").getSpeedValue(state))
        model.realizeVelocity(state)
        ms = model.getMuscles()
        for i in range(ms.getSize()):
            m = ms.get(i)
            rows.append(f"{tag},{k},{m.getName()},{m.getLength(state)!r},{m.getLengtheningSpeed(state)!r},"
                        f"{m.calcInextensibleTendonActiveFiberForce(state, 1.0)!r}")
with open(os.path.join(outdir, "osim_capacity.csv"), "w") as f:
    f.write(f"# tool: OpenSim {osim.__version__} (Python package) Muscle.calcInextensibleTendonActiveFiberForce(state, 1)\n")
    f.write("# command: .venv-tools/bin/python tools/golden/osim_capacity.py ../shared/data/opensim-models/Models crates/osim/tests/golden\n")
    f.write("model,pose,muscle,length,speed,capacity\n")
    f.write("\n".join(rows) + "\n")
print(len(rows), "rows")
