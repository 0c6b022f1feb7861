#!/usr/bin/env python3
"""Golden file for myodyn-muscle's `leg9` set: OpenSim muscle-tendon lengths and moment arms.

Loads the CC BY 3.0 model shared/data/opensim-gait10dof18musc/gait10dof18musc.osim (Delp 1990
muscle data, as distributed with OpenSim), poses the right hip, knee and ankle on a 3x3x3 grid
(pelvis at its default pose), and writes for the nine right-leg muscles the path length (m) and
OpenSim's moment arm (m) about hip_flexion_r, knee_angle_r, ankle_angle_r.

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/muscle_leg9_opensim.py \
        ../shared/data/opensim-gait10dof18musc/gait10dof18musc.osim \
        crates/muscle/tests/golden/leg9_opensim.csv
It also prints the joint-centre positions used for the frame conversion (full precision).
"""
import itertools
import sys

import opensim as osim

MUSCLES = ["iliopsoas_r", "rect_fem_r", "vasti_r", "glut_max_r", "hamstrings_r",
           "bifemsh_r", "gastroc_r", "soleus_r", "tib_ant_r"]
COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
HIP = [-0.3, 0.0, 0.5]
KNEE = [-1.2, -0.6, 0.0]
ANKLE = [-0.3, 0.0, 0.2]


def main(model_path, out_path):
    model = osim.Model(model_path)
    state = model.initSystem()
    bodies = model.getBodySet()

    def station(src, dst):
        v = bodies.get(src).findStationLocationInAnotherFrame(state, osim.Vec3(0, 0, 0),
                                                              bodies.get(dst))
        return [v.get(0), v.get(1), v.get(2)]

    for src, dst in [("femur_r", "pelvis"), ("tibia_r", "femur_r"), ("talus_r", "tibia_r"),
                     ("calcn_r", "talus_r"), ("toes_r", "calcn_r")]:
        print(f"{src} origin in {dst}: {station(src, dst)!r}")
    print(f"total mass: {model.getTotalMass(state)!r}")

    cs = model.getCoordinateSet()
    with open(out_path, "w") as f:
        f.write(f"# tool: OpenSim {osim.__version__} (python bindings); model: {model_path}\n")
        f.write(f"# command: python3 tools/golden/muscle_leg9_opensim.py {model_path} {out_path}\n")
        f.write("# units: angles rad, lengths m; moment arms from Muscle::computeMomentArm\n")
        f.write("muscle,hip,knee,ankle,length,r_hip,r_knee,r_ankle\n")
        for hip, knee, ankle in itertools.product(HIP, KNEE, ANKLE):
            for name, val in zip(COORDS, (hip, knee, ankle)):
                cs.get(name).setValue(state, val)
            model.realizePosition(state)
            for m in MUSCLES:
                mus = model.getMuscles().get(m)
                length = mus.getLength(state)
                arms = [mus.computeMomentArm(state, cs.get(c)) for c in COORDS]
                f.write(f"{m},{hip},{knee},{ankle},{length:.12g},"
                        + ",".join(f"{a:.12g}" for a in arms) + "\n")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
