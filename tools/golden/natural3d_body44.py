"""Golden joint torques and reactions of the whole-body model body44 (myodyn-natural3d), from
Pinocchio's RNEA on the equivalent joint-coordinate tree.

The tree parameters are NOT re-typed here: they come from Rust, exactly, as JSON
(`cargo run -p myodyn-natural3d --example body44_tree -- <json>`: samples::body44_golden,
75 kg, 1.78 m, de Leva lengths, non-zero locked angles), written to
crates/natural3d/tests/golden/body44_tree.json (the Rust test checks that this file still equals
the model, and that the CSV below was made from it: FNV-1a 64 of its bytes in the header).

Tree: a free translation (ground axes) and 3 revolutes for the lower torso, then 3 revolutes per
joint in the Cardan sequence of the joint (body44: z-x-y everywhere). Locked angles are revolutes
too, held at their value with zero rate and acceleration, so their generalised forces are the
constraint moments. Body frame = joint frame * frame_in_child^T at the joint centre; inertia about
the COM in body axes, as in the JSON.

Motion (44 DOF, 41 frames, t = 0.05 i s): sinusoids a + b sin(w t + c) with different frequencies
and phases, large ranges (root yaw +-0.8 rad, shoulder flexion -0.6..1.4, elbow 0.1..1.9 rad, ...),
all floating angles |theta2| <= 0.7 rad (no Cardan gimbal lock); knee flexion
-k (1 - cos(2 pi 0.8 (t - t0))), exactly 0 (straight knee) at t = 0 and 1.25 s (right) and 0.5 and
1.75 s (left). Loads: a force through a moving point plus a free moment on each foot.
Output: crates/natural3d/tests/golden/body44_pinocchio.csv, one row per frame: time, z, zd, zdd
(44 each), the two loads, then per joint the 3 generalised forces of its angles, the reaction
force on the distal body and the moment about the joint centre (ground axes, from data.f of the
joint's last revolute), and the root translation's generalised forces (= residual force).

Run from the repository root:
    CARGO_TARGET_DIR=target-body44 /work/main/.venv-tools/bin/python tools/golden/natural3d_body44.py
(`--tree <json>` skips cargo and reads an existing tree file.)
"""
import json, math, os, subprocess, sys
import numpy as np
import pinocchio as pin

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "../.."))
GOLDEN = os.path.join(ROOT, "crates/natural3d/tests/golden")
TREE = os.path.join(GOLDEN, "body44_tree.json")
OUT = os.path.join(GOLDEN, "body44_pinocchio.csv")

args = sys.argv[1:]
if args[:1] == ["--tree"]:
    TREE = args[1]
else:
    subprocess.run(["cargo", "run", "-q", "-p", "myodyn-natural3d", "--example", "body44_tree",
                    "--", TREE], cwd=ROOT, check=True)
raw = open(TREE, "rb").read()
def fnv1a64(b):
    h = 0xcbf29ce484222325
    for x in b:
        h = ((h ^ x) * 0x100000001b3) & 0xffffffffffffffff
    return h
tree = json.loads(raw)
bodies = tree["bodies"]
NB = len(bodies)
assert NB == 16 and tree["n_dof"] == 44, "body44: 16 bodies, 44 DOF"

# ---------------- the Pinocchio tree ----------------
model = pin.Model()
model.gravity = pin.Motion(np.array(tree["gravity"], dtype=float), np.zeros(3))
revo = [pin.JointModelRX, pin.JointModelRY, pin.JointModelRZ]
last = {}   # body -> pinocchio id of its last revolute
revs = {}   # body -> ids of its 3 revolutes
jt = model.addJoint(0, pin.JointModelTranslation(), pin.SE3.Identity(), "root_translation")
for bi, b in enumerate(bodies):
    Fp = np.array(b["frame_in_parent"], dtype=float)
    Fc = np.array(b["frame_in_child"], dtype=float)
    loc = np.array(b["location_in_parent"], dtype=float)
    if b["parent"] is None:
        pj, placement = jt, pin.SE3(Fp, np.zeros(3))
    else:
        p = b["parent"]
        assert p < bi
        Fc_par = np.array(bodies[p]["frame_in_child"], dtype=float)
        pj = last[p]
        # the parent's last revolute frame is the parent body frame rotated by its frame_in_child
        placement = pin.SE3(Fc_par.T @ Fp, Fc_par.T @ loc)
    ids = []
    for k, a in enumerate(b["sequence"]):
        jid = model.addJoint(pj, revo[a](), placement, f"{b['joint']}_{k}")
        ids.append(jid); pj = jid; placement = pin.SE3.Identity()
    I = pin.Inertia(b["mass"], np.array(b["com"], dtype=float), np.array(b["inertia"], dtype=float))
    model.appendBodyToJoint(pj, I, pin.SE3(Fc.T, np.zeros(3)))
    last[bi] = pj; revs[bi] = ids
data = model.createData()
assert model.nq == 3 + 3 * NB

# ---------------- the motion ----------------
# minimal coordinates as in myodyn-natural3d kinematics: root t (3), root angles (3), then the
# driven angles of every body in body order (z_offset)
names = ["root_tx", "root_ty", "root_tz"]
for bi, b in enumerate(bodies):
    for a in range(3):
        if b["driven"][a]:
            names.append(f"{b['joint']}_{b['axis_names'][a]}")
assert len(names) == 44
KNEE = 2 * math.pi * 0.8
# (a, b, w, c) of a + b sin(w t + c); None for the knees (straight-knee formula)
P = {
    "root_tx": (0.3, 0.4, 1.3, 0.0), "root_ty": (1.0, 0.05, 3.1, 0.4), "root_tz": (0.0, 0.1, 1.7, 1.0),
    "lower_torso_tilt": (0.1, 0.2, 2.1, 0.3), "lower_torso_obliquity": (0.0, 0.15, 2.6, 0.2),
    "lower_torso_rotation": (0.0, 0.8, 1.1, 0.5),
    "t12l1_flexion": (0.0, 0.3, 1.9, 0.7), "t12l1_lateral_bending": (0.0, 0.2, 2.3, 1.1),
    "c7t1_flexion": (0.0, 0.3, 2.7, 0.2), "c7t1_lateral_bending": (0.0, 0.25, 1.6, 0.9),
    "c7t1_rotation": (0.0, 0.4, 2.2, 1.4),
    "neck_head_flexion": (0.0, 0.35, 3.0, 0.1), "neck_head_lateral_bending": (0.0, 0.2, 2.4, 0.6),
    "neck_head_rotation": (0.0, 0.6, 1.8, 0.3),
    "shoulder_r_flexion": (0.4, 1.0, 2.0, 0.2), "shoulder_r_adduction": (-0.3, 0.4, 1.7, 0.8),
    "shoulder_r_rotation": (0.0, 0.7, 2.5, 1.0),
    "elbow_r_flexion": (1.0, 0.9, 2.2, 0.4), "elbow_r_carrying": (0.2, 0.1, 3.1, 0.5),
    "elbow_r_pronation": (0.0, 0.8, 1.9, 0.2),
    "wrist_r_flexion": (0.0, 0.5, 3.3, 0.9), "wrist_r_deviation": (0.0, 0.3, 2.9, 0.1),
    "wrist_r_rotation": (0.0, 0.2, 2.1, 1.2),
    "shoulder_l_flexion": (0.3, 0.9, 2.4, 1.5), "shoulder_l_adduction": (0.3, 0.35, 2.0, 0.3),
    "shoulder_l_rotation": (0.0, 0.6, 1.4, 2.0),
    "elbow_l_flexion": (0.9, 0.8, 1.6, 2.2), "elbow_l_carrying": (-0.2, 0.1, 2.6, 0.9),
    "elbow_l_pronation": (0.0, 0.9, 2.3, 1.7),
    "wrist_l_flexion": (0.0, 0.45, 2.8, 0.4), "wrist_l_deviation": (0.0, 0.25, 3.4, 1.9),
    "wrist_l_rotation": (0.0, 0.25, 1.7, 0.6),
    "hip_r_flexion": (0.3, 0.6, 1.8, 0.1), "hip_r_adduction": (0.0, 0.25, 2.2, 0.7),
    "hip_r_rotation": (0.0, 0.4, 1.5, 0.2),
    "knee_r_flexion": None,
    "ankle_r_dorsiflexion": (0.0, 0.3, 2.8, 0.3), "ankle_r_inversion": (0.0, 0.25, 2.0, 1.0),
    "hip_l_flexion": (0.2, 0.55, 2.3, 1.9), "hip_l_adduction": (0.0, 0.2, 1.9, 0.4),
    "hip_l_rotation": (0.0, 0.35, 2.6, 1.3),
    "knee_l_flexion": None,
    "ankle_l_dorsiflexion": (0.0, 0.35, 2.1, 2.4), "ankle_l_inversion": (0.0, 0.2, 2.7, 0.8),
}
assert sorted(P) == sorted(names), set(P) ^ set(names)
KNEE_T0 = {"knee_r_flexion": 0.0, "knee_l_flexion": 0.5}

def coord(name, t):
    if P[name] is None:
        # knee angle theta1 = -flexion; flexion = 0.75 (1 - cos(w (t - t0))) >= 0
        k, s = 0.75, KNEE * (t - KNEE_T0[name])
        return -k * (1.0 - math.cos(s)), -k * KNEE * math.sin(s), -k * KNEE * KNEE * math.cos(s)
    a, b, w, c = P[name]
    s = w * t + c
    return a + b * math.sin(s), b * w * math.cos(s), -b * w * w * math.sin(s)

def full(zv, rate):
    """44 minimal coordinates -> Pinocchio q (3 + 3 per body), locked angles from the tree."""
    out = list(zv[0:6]); k = 6
    for b in bodies[1:]:
        for a in range(3):
            if b["driven"][a]:
                out.append(zv[k]); k += 1
            else:
                out.append(0.0 if rate else b["locked"][a])
    assert k == 44
    return np.array(out, dtype=float)

foot = {0: [i for i, b in enumerate(bodies) if b["name"] == "foot_r"][0],
        1: [i for i, b in enumerate(bodies) if b["name"] == "foot_l"][0]}

def loads(t):
    """(body, force, point, free moment) on each foot, ground axes (y up)."""
    return [
        (foot[0], np.array([60.0 * math.sin(t) + 20.0, 700.0 + 150.0 * math.cos(1.3 * t), -40.0 + 30.0 * math.sin(2.0 * t)]),
         np.array([0.3 + 0.1 * t, 0.01 * math.sin(t), 0.12 + 0.02 * math.cos(t)]),
         np.array([0.5 * math.cos(t), 5.0 * math.sin(t), -0.3])),
        (foot[1], np.array([-30.0 + 40.0 * math.cos(1.7 * t), 450.0 + 120.0 * math.sin(0.9 * t), 25.0 * math.cos(t)]),
         np.array([0.1 - 0.05 * t, 0.0, -0.11 + 0.03 * math.sin(2.0 * t)]),
         np.array([-0.4, -3.0 + 2.0 * math.cos(1.5 * t), 0.2 * math.sin(t)])),
    ]

rows = []
straight = {"knee_r_flexion": 0, "knee_l_flexion": 0}
for i in range(41):
    t = 0.05 * i
    zz = [coord(n, t) for n in names]
    z = [c[0] for c in zz]; zd = [c[1] for c in zz]; zdd = [c[2] for c in zz]
    for n in straight:
        if z[names.index(n)] == 0.0:
            straight[n] += 1
    q, v, a = full(z, False), full(zd, True), full(zdd, True)
    pin.forwardKinematics(model, data, q)
    fext = [pin.Force.Zero() for _ in range(model.njoints)]
    row = [t] + z + zd + zdd
    for (bi, F, Pt, T) in loads(t):
        jf = last[bi]; M = data.oMi[jf]
        R, o = M.rotation, M.translation
        fext[jf] = fext[jf] + pin.Force(R.T @ F, R.T @ (np.cross(Pt - o, F) + T))
        row += [float(bi)] + list(F) + list(Pt) + list(T)
    tau = pin.rnea(model, data, q, v, a, fext)
    for bi in range(NB):
        row += list(tau[3 + 3 * bi: 6 + 3 * bi])
        jl = last[bi]; M = data.oMi[jl]; f = data.f[jl]
        row += list(M.rotation @ f.linear) + list(M.rotation @ f.angular)
    row += list(tau[0:3])
    rows.append(row)
assert all(c >= 2 for c in straight.values()), straight

cols = ["time"] + [f"z_{n}" for n in names] + [f"zd_{n}" for n in names] + [f"zdd_{n}" for n in names]
for s in ["r", "l"]:
    cols += [f"load_{s}_body"] + [f"load_{s}_{c}" for c in ["fx", "fy", "fz", "px", "py", "pz", "mx", "my", "mz"]]
for b in bodies:
    j = b["joint"]
    cols += [f"{j}_tau_{ax}" for ax in b["axis_names"]]
    cols += [f"{j}_{c}" for c in ["fx", "fy", "fz", "mx", "my", "mz"]]
cols += ["root_translation_tx", "root_translation_ty", "root_translation_tz"]
assert len(cols) == len(rows[0])
with open(OUT, "w") as fh:
    fh.write(f"# tool: pinocchio {pin.__version__} (PyPI 'pin'), numpy {np.__version__}, python {sys.version.split()[0]}\n")
    fh.write("# command: CARGO_TARGET_DIR=target-body44 /work/main/.venv-tools/bin/python tools/golden/natural3d_body44.py\n")
    fh.write("# tree: crates/natural3d/tests/golden/body44_tree.json from `cargo run -p myodyn-natural3d --example body44_tree` (samples::body44_golden)\n")
    fh.write(f"# tree_fnv1a64: {fnv1a64(raw):016x}\n")
    fh.write("# pinocchio.rnea with external loads on both feet; reactions = data.f of each joint's last revolute, rotated to ground; "
             f"straight-knee frames (flexion exactly 0): {straight}\n")
    fh.write(",".join(cols) + "\n")
    for r in rows:
        fh.write(",".join(repr(float(x)) for x in r) + "\n")
print("wrote", OUT, len(rows), "rows,", len(cols), "columns; straight knees", straight)
