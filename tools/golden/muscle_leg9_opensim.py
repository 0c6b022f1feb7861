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
It also prints the joint-centre positions used for the frame conversion (full precision). The
loading, printing and grid writing are shared with muscle_leg23_opensim.py (_osim_planar.py).
"""
import sys

import opensim as osim

from _osim_planar import load, write_grid

MUSCLES = ["iliopsoas_r", "rect_fem_r", "vasti_r", "glut_max_r", "hamstrings_r",
           "bifemsh_r", "gastroc_r", "soleus_r", "tib_ant_r"]
HIP = [-0.3, 0.0, 0.5]
KNEE = [-1.2, -0.6, 0.0]
ANKLE = [-0.3, 0.0, 0.2]


def main(model_path, out_path):
    model, state = load(model_path)
    header = [f"# tool: OpenSim {osim.__version__} (python bindings); model: {model_path}",
              f"# command: python3 tools/golden/muscle_leg9_opensim.py {model_path} {out_path}"]
    write_grid(model, state, out_path, header, MUSCLES, HIP, KNEE, ANKLE)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
