#!/usr/bin/env python3
"""Golden muscle-tendon lengths and moment arms from OpenSim 4.6 on Rajagopal2016 (wrapping).

Rajagopal2016 has 80 Millard muscles, 40 WrapCylinders (quadrants all, -x, -y, y) and 46
PathWraps, two on each gastrocnemius (so OpenSim's multi-wrap iteration and tangent-point
adjustment are exercised). Poses: the default pose and 11 pseudo-random poses (NumPy seed 2016)
with every lower-limb and lumbar coordinate uniform in the middle 80 % of its range, the pelvis
rotated and translated, knee_angle_*_beta set equal to knee_angle_* (the model's
CoordinateCouplerConstraint is the identity), arms at their defaults.

For each pose and muscle: `Muscle.getLength(state)` (m) and `Muscle.computeMomentArm(state,
coordinate)` (m; OpenSim's MomentArmSolver, which includes the coupler: the knee_angle moment
arm is d/dq through both knee_angle and knee_angle_beta) for the coordinates it may span.
Moment arms with |r| < 1e-9 m are not written (the test requires myodyn's to be < 1e-6 there).

Writes:
  <outdir>/osim_paths_poses.csv   pose, then each coordinate's value (rad or m), model order
  <outdir>/osim_paths.csv         pose,muscle,quantity,value   (quantity: length or a coordinate)
  header lines starting with '#' record tool, version and command.

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_paths.py \
        ../shared/data/opensim-models/Models/Rajagopal/Rajagopal2016.osim crates/osim/tests/golden
    .venv-tools/bin/python tools/golden/osim_paths.py \
        ../shared/data/opensim-models/Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim \
        crates/osim/tests/golden osim_paths_gait2392
The optional third argument is the output file stem (default osim_paths); gait2392 (no wrap
objects; ConditionalPathPoints and MovingPathPoints) checks the via-point kinds.
"""
import os, sys, time, tempfile
import numpy as np
import opensim as osim

model_path, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
stem = sys.argv[3] if len(sys.argv) > 3 else "osim_paths"
os.chdir(tempfile.mkdtemp())  # opensim.log goes there
model = osim.Model(model_path)
state = model.initSystem()
cs = model.getCoordinateSet()
names = [cs.get(i).getName() for i in range(cs.getSize())]
rng = np.random.default_rng(2016)
span = [n for n in names if n.endswith(("_r", "_l")) and not n.startswith(("arm", "elbow", "pro_sup", "wrist"))
        and "beta" not in n] + ["lumbar_extension", "lumbar_bending", "lumbar_rotation"]
poses = []
for k in range(12):
    q = {n: cs.get(n).getDefaultValue() for n in names}
    if k > 0:
        for n in span:
            c = cs.get(n)
            lo, hi = c.getRangeMin(), c.getRangeMax()
            q[n] = lo + (0.1 + 0.8 * rng.random()) * (hi - lo)
        for n, s in [("pelvis_tilt", 0.3), ("pelvis_list", 0.2), ("pelvis_rotation", 0.5)]:
            q[n] = s * (2 * rng.random() - 1)
        q["pelvis_tx"], q["pelvis_ty"], q["pelvis_tz"] = rng.random(), 0.9 + 0.1 * rng.random(), rng.random()
    for side in "rl":
        if f"knee_angle_{side}_beta" in q:
            q[f"knee_angle_{side}_beta"] = q[f"knee_angle_{side}"]
    poses.append(q)

hdr = [f"# tool: OpenSim {osim.__version__} (Python package) Muscle.getLength, Muscle.computeMomentArm",
       f"# model: {os.path.relpath(model_path, os.path.join(outdir, '../../../..'))}",
       "# command: .venv-tools/bin/python tools/golden/osim_paths.py "
       + " ".join(sys.argv[1:])]
rows = []
t0 = time.perf_counter()
muscles = model.getMuscles()
for k, q in enumerate(poses):
    for n in names:
        c = cs.get(n)
        locked = c.getLocked(state)
        c.setLocked(state, False)
        c.setValue(state, q[n], False)
        c.setLocked(state, locked)
    model.realizePosition(state)
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        rows.append(f"{k},{m.getName()},length,{m.getLength(state):.12g}")
        for n in span + ["pelvis_tilt"]:
            r = m.computeMomentArm(state, cs.get(n))
            if abs(r) >= 1e-9:
                rows.append(f"{k},{m.getName()},{n},{r:.12g}")
elapsed = time.perf_counter() - t0
hdr.append(f"# poses: {len(poses)}, muscles: {muscles.getSize()}, time on this machine: {elapsed:.1f} s")
with open(os.path.join(outdir, f"{stem}_poses.csv"), "w") as f:
    f.write("\n".join(hdr) + "\n")
    f.write("pose," + ",".join(names) + "\n")
    for k, q in enumerate(poses):
        f.write(f"{k}," + ",".join(f"{q[n]:.17g}" for n in names) + "\n")
with open(os.path.join(outdir, f"{stem}.csv"), "w") as f:
    f.write("\n".join(hdr) + "\n")
    f.write("pose,muscle,quantity,value\n")
    f.write("\n".join(rows) + "\n")
print(f"{len(rows)} rows, {elapsed:.1f} s")
