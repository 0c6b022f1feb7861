"""Golden joint torques and reactions of the myodyn-natural3d sample leg, from Pinocchio's RNEA.

The tree is the one of crates/natural3d/src/samples.rs (leg): translation + 3 revolutes for the
pelvis, then 3 revolutes per joint (Cardan sequence y-x-z; locked angles are joints too, held at
their value with zero rate, so their torques are the constraint moments). The motion is
samples::leg_motion. Output: crates/natural3d/tests/golden/leg_pinocchio.csv, one row per time,
for each joint (pelvis, hip, knee, ankle) the 3 generalised forces (N m, or N for nothing: the
pelvis translation forces are the residual force), the reaction force on the distal body and the
moment about the joint centre, ground axes (from data.f of the joint's last revolute).

Run:  /work/main/.venv-tools/bin/python tools/golden/natural3d_leg.py
"""
import math, sys, os
import numpy as np
import pinocchio as pin

def rot(a, t):
    c, s = math.cos(t), math.sin(t)
    if a == 0: return np.array([[1,0,0],[0,c,-s],[0,s,c]])
    if a == 1: return np.array([[c,0,s],[0,1,0],[-s,0,c]])
    return np.array([[c,-s,0],[s,c,0],[0,0,1]])

def inertia(m, com, d, off):
    I = np.array([[d[0],off[0],off[1]],[off[0],d[1],off[2]],[off[1],off[2],d[2]]])
    return pin.Inertia(m, np.array(com), I)

hip_frame = rot(2, 0.1) @ rot(0, -0.05)
I3 = np.eye(3)
# name, parent, location_in_parent (parent body frame), frame_in_parent, frame_in_child, seq, driven, locked, inertia
bodies = [
    ("pelvis", None, [0,0,0], I3, I3, [2,0,1], [1,1,1], [0,0,0], inertia(10.0,[-0.02,0,-0.03],[0.08,0.06,0.09],[0.002,-0.001,0.0015])),
    ("hip", 0, [0,-0.09,-0.07], hip_frame, hip_frame, [1,0,2], [1,1,1], [0,0,0], inertia(8.0,[0.01,0.005,-0.18],[0.12,0.11,0.03],[0.001,0.002,-0.003])),
    ("knee", 1, [0,0,-0.42], I3, I3, [1,0,2], [1,0,0], [0,0.03,-0.02], inertia(3.5,[0,0,-0.17],[0.05,0.05,0.006],[0,0.0005,0])),
    ("ankle", 2, [0,0,-0.40], I3, rot(2,-0.2), [1,0,2], [1,1,0], [0,0,0], inertia(1.2,[0.05,0,-0.04],[0.002,0.008,0.009],[0.0001,0.0003,0])),
]
PI = math.pi
P = [[0.1,0.05,2.0,0.0],[0.0,0.02,3.0,0.5],[0.95,0.03,4.0,1.0],[0.1,0.2,1.5,0.3],[0.0,0.1,2.5,0.2],
     [0.05,0.15,2.0,1.1],[-0.3,0.6,3.0,0.0],[0.05,0.2,2.2,0.4],[0.0,0.3,1.7,0.9],[0.0,0.6,2*PI*0.8,0.0],
     [0.1,0.3,2.7,0.6],[0.0,0.25,3.3,1.3]]

def motion(t):
    z = [a + b*math.sin(w*t+c) for a,b,w,c in P]
    zd = [b*w*math.cos(w*t+c) for a,b,w,c in P]
    zdd = [-b*w*w*math.sin(w*t+c) for a,b,w,c in P]
    return z, zd, zdd

model = pin.Model()
revo = [pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ]
last = {}      # body index -> pinocchio joint id of its last revolute
first_rev = {}
jt = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "pelvis_t")
for bi, (name, parent, loc, Fp, Fc, seq, driven, locked, I) in enumerate(bodies):
    if parent is None:
        pj, placement = jt, pin.SE3(Fp, np.zeros(3))
    else:
        Fc_par = bodies[parent][4]
        pj = last[parent]
        placement = pin.SE3(Fc_par.T @ Fp, Fc_par.T @ np.array(loc, dtype=float))
    ids = []
    for k, a in enumerate(seq):
        jid = model.addJoint(pj, revo[a](), placement, f"{name}_{k}")
        ids.append(jid); pj = jid; placement = pin.SE3.Identity()
    model.appendBodyToJoint(pj, I, pin.SE3(Fc.T, np.zeros(3)))
    last[bi] = pj; first_rev[bi] = ids
data = model.createData()
assert model.nq == 15

def full(z, rate):
    out = list(z[0:6]); k = 6
    for bi in range(1, 4):
        for a in range(3):
            if bodies[bi][6][a]:
                out.append(z[k]); k += 1
            else:
                out.append(0.0 if rate else bodies[bi][7][a])
    return np.array(out)

out_path = os.path.join(os.path.dirname(__file__), "../../crates/natural3d/tests/golden/leg_pinocchio.csv")
rows = []
for i in range(41):
    t = 0.05 * i
    z, zd, zdd = motion(t)
    q, v, a = full(z, False), full(zd, True), full(zdd, True)
    pin.forwardKinematics(model, data, q)
    # ground reaction on the foot, as samples / tests::grf
    F = np.array([80.0*math.sin(t), -30.0, 600.0 + 100.0*math.cos(t)])
    Pt = np.array([0.12, -0.1, 0.0]); T = np.array([0.0, 0.0, 4.0])
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    jf = last[3]; M = data.oMi[jf]
    R, o = M.rotation, M.translation
    fext[jf] = pin.Force(R.T @ F, R.T @ (np.cross(Pt - o, F) + T))
    tau = pin.rnea(model, data, q, v, a, fext)
    row = [t]
    for bi in range(4):
        row += list(tau[3 + 3*bi: 6 + 3*bi]) if bi > 0 else list(tau[3:6])
        jl = last[bi]; M = data.oMi[jl]; f = data.f[jl]
        row += list(M.rotation @ f.linear) + list(M.rotation @ f.angular)
    row += list(tau[0:3])
    rows.append(row)
cols = ["time"]
for n in ["pelvis", "hip", "knee", "ankle"]:
    cols += [f"{n}_tau1", f"{n}_tau2", f"{n}_tau3", f"{n}_fx", f"{n}_fy", f"{n}_fz", f"{n}_mx", f"{n}_my", f"{n}_mz"]
cols += ["pelvis_tx", "pelvis_ty", "pelvis_tz"]
with open(out_path, "w") as fh:
    fh.write(f"# tool: pinocchio {pin.__version__} (PyPI 'pin'), numpy {np.__version__}, python {sys.version.split()[0]}\n")
    fh.write("# command: /work/main/.venv-tools/bin/python tools/golden/natural3d_leg.py\n")
    fh.write("# pinocchio.rnea with external force on the foot; reactions = data.f of each joint's last revolute, rotated to ground\n")
    fh.write(",".join(cols) + "\n")
    for r in rows:
        fh.write(",".join(repr(float(x)) for x in r) + "\n")
print("wrote", out_path, len(rows), "rows")
