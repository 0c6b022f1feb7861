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
It also prints the joint-centre positions and the total mass used by crates/muscle/src/leg23.rs
(loading, printing and grid writing are shared with muscle_leg9_opensim.py: _osim_planar.py).
"""
import hashlib
import sys

import opensim as osim

from _osim_planar import load, write_grid

MUSCLES = ["glut_max1_r", "glut_max2_r", "glut_max3_r", "iliacus_r", "psoas_r", "add_long_r",
           "add_mag3_r", "semimem_r", "semiten_r", "bifemlh_r", "rect_fem_r", "sar_r", "grac_r",
           "bifemsh_r", "vas_med_r", "vas_int_r", "vas_lat_r", "med_gas_r", "lat_gas_r",
           "soleus_r", "tib_ant_r", "tib_post_r", "per_long_r"]
HIP = [-0.2, 0.5, 1.2, 1.7]
KNEE = [-1.8, -0.9, 0.0]
ANKLE = [-0.5, 0.0, 0.4]


def main(model_path, commit, out_path):
    sha = hashlib.sha256(open(model_path, "rb").read()).hexdigest()
    model, state = load(model_path)
    header = [f"# tool: OpenSim {osim.__version__} (python bindings); model: opensim-org/opensim-models "
              f"Models/Gait2392_Simbody/gait2392_millard2012muscle.osim at commit {commit}, sha256 {sha}",
              f"# command: python3 tools/golden/muscle_leg23_opensim.py <copy of the .osim> {commit} {out_path}"]
    write_grid(model, state, out_path, header, MUSCLES, HIP, KNEE, ANKLE)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], sys.argv[3])
