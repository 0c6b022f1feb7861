"""Same-machine peer timing for the body12 benchmark: Pinocchio's RNEA on an equivalent planar
12-DOF tree (x, y prismatic root + 10 revolute z joints branching like body12).

Run: /work/main/.venv-tools/bin/python examples/jump/pinocchio_rnea_bench.py
Prints pinocchio's version and the mean time per rnea call (Python call overhead included, so
this is an upper bound of the C++ figure)."""
import time
import numpy as np
import pinocchio as pin

m = pin.Model()
jx = m.addJoint(0, pin.JointModelPX(), pin.SE3.Identity(), "x")
jy = m.addJoint(jx, pin.JointModelPY(), pin.SE3.Identity(), "y")
# (name, parent, offset of the joint on the parent along its x axis, length, mass)
segs = [("lower_trunk", "y", 0.0, 0.15, 8.3), ("thigh", "lower_trunk", 0.0, 0.43, 21.0), ("shank", "thigh", 0.43, 0.44, 6.4),
        ("foot", "shank", 0.44, 0.14, 1.75), ("toes", "foot", 0.14, 0.06, 0.28), ("upper_trunk", "lower_trunk", 0.15, 0.47, 23.9),
        ("head", "upper_trunk", 0.47, 0.25, 5.1), ("upper_arm", "upper_trunk", 0.45, 0.29, 4.0), ("forearm", "upper_arm", 0.29, 0.27, 2.4),
        ("hand", "forearm", 0.27, 0.09, 0.9)]
ids = {"y": jy}
for name, parent, off, length, mass in segs:
    j = m.addJoint(ids[parent], pin.JointModelRZ(), pin.SE3(np.eye(3), np.array([off, 0.0, 0.0])), name)
    I = mass * (0.3 * length) ** 2
    m.appendBodyToJoint(j, pin.Inertia(mass, np.array([0.45 * length, 0.0, 0.0]), np.diag([I, I, I])), pin.SE3.Identity())
    ids[name] = j
assert m.nv == 12
d = m.createData()
rng = np.random.default_rng(0)
q, v, a = rng.standard_normal(12), rng.standard_normal(12), rng.standard_normal(12)
for _ in range(20000):
    pin.rnea(m, d, q, v, a)
n = 200000
t0 = time.perf_counter()
for _ in range(n):
    pin.rnea(m, d, q, v, a)
dt = (time.perf_counter() - t0) / n
print(f"pinocchio {pin.__version__}: rnea {dt * 1e6:.3f} us per call (nv = {m.nv}, Python loop)")
