#!/usr/bin/env python3
"""Golden file for myodyn-muscle's `leg23` set: OpenSim muscle-tendon lengths and moment arms.

Loads OpenSim's gait2392 model (Delp et al. 1990 lower-limb muscles; opensim-org/opensim-models,
`Models/Gait2392_Simbody/gait2392_millard2012muscle.osim`, CC BY 3.0), poses the right hip, knee
and ankle on a 4x3x3 grid (the range of a countermovement jump) (pelvis at its default pose, everything else at 0) and writes, for the
23 right-leg muscles of `leg23`, the muscle-tendon length (m) and OpenSim's moment arm (m) about
hip_flexion_r, knee_angle_r and ankle_angle_r. The model file is not stored in this repository:
give the path of a local copy (e.g. /tmp); the script records its sha256 and the git commit given
on the command line (the commit of opensim-models the copy was taken from).

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/muscle_leg23_opensim.py \
        /tmp/gait2392_millard2012muscle.osim 84b487c4e3245359a64381e01f01b9cf4772d457 \
        crates/muscle/tests/golden/leg23_opensim.csv
It also prints the joint-centre positions and the total mass used by crates/muscle/src/leg23.rs.
"""
import hashlib
import itertools
import sys

import opensim as osim

MUSCLES = ["glut_max1_r", "glut_max2_r", "glut_max3_r", "iliacus_r", "psoas_r", "add_long_r",
           "add_mag3_r", "semimem_r", "semiten_r", "bifemlh_r", "rect_fem_r", "sar_r", "grac_r",
           "bifemsh_r", "vas_med_r", "vas_int_r", "vas_lat_r", "med_gas_r", "lat_gas_r",
           "soleus_r", "tib_ant_r", "tib_post_r", "per_long_r"]
COORDS = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
HIP = [-0.2, 0.5, 1.2, 1.7]
KNEE = [-1.8, -0.9, 0.0]
ANKLE = [-0.5, 0.0, 0.4]


def main(model_path, commit, out_path):
    sha = hashlib.sha256(open(model_path, "rb").read()).hexdigest()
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
        f.write(f"# tool: OpenSim {osim.__version__} (python bindings); model: opensim-org/opensim-models "
                f"Models/Gait2392_Simbody/gait2392_millard2012muscle.osim at commit {commit}, sha256 {sha}\n")
        f.write(f"# command: python3 tools/golden/muscle_leg23_opensim.py <copy of the .osim> {commit} {out_path}\n")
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
    main(sys.argv[1], sys.argv[2], sys.argv[3])
