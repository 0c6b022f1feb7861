#!/usr/bin/env python3
"""Side-by-side: OpenSim 4.6 InverseDynamicsTool vs myodyn-osim on gait10dof18musc.

Part 1 of the OpenSim comparison (ID only; SO / JointReaction come with the muscle solvers).
Installs nothing by itself: create the venv first:
    python3 -m venv .venv-tools && .venv-tools/bin/pip install opensim==4.6 numpy
Run from the repository root:
    .venv-tools/bin/python bench/opensim/compare_id.py ../shared/data/opensim-gait10dof18musc
It runs OpenSim's ID tool on the reference IK (6 Hz cut-off, external loads, muscles
excluded), times it and prints its difference to the stored reference. myodyn's side is not
run by this script yet: take its figures from `cargo bench -p myodyn-osim --bench id` and
`cargo test -p myodyn-osim --test reference_id -- --nocapture`.
"""
import os, sys, time, tempfile, shutil, subprocess
import numpy as np
import opensim as osim

data = os.path.abspath(sys.argv[1])
work = tempfile.mkdtemp()
tool = osim.InverseDynamicsTool()
tool.setModelFileName(f"{data}/subject01.osim")
tool.setCoordinatesFileName(f"{data}/reference/IK/subject01_walk_IK.mot")
tool.setLowpassCutoffFrequency(6.0)
tool.setExternalLoadsFileName(f"{data}/ExperimentalData/subject01_walk_grf.xml")
excl = osim.ArrayStr(); excl.append("Muscles"); tool.setExcludedForces(excl)
tool.setStartTime(0.0); tool.setEndTime(2.5)
tool.setResultsDir(work); tool.setOutputGenForceFileName("id.sto")
t0 = time.perf_counter(); tool.run(); t_osim = time.perf_counter() - t0
res = osim.TimeSeriesTable(f"{work}/id.sto")
ref = osim.TimeSeriesTable(f"{data}/reference/ID/Results/subject01_walk_ID.sto")
print(f"OpenSim {osim.__version__} InverseDynamicsTool: {t_osim*1e3:.1f} ms")
for lab in ref.getColumnLabels():
    a = res.getDependentColumn(lab).to_numpy(); b = ref.getDependentColumn(lab).to_numpy()
    print(f"  {lab:28s} OpenSim-now vs reference RMS {np.sqrt(np.mean((a-b)**2)):.2e}")
print("myodyn: run `CARGO_TARGET_DIR=target-osim cargo bench -p myodyn-osim --bench id` "
      "(id_run_151_frames_opensim_processing) and `cargo test -p myodyn-osim --test reference_id -- --nocapture` for its differences")
shutil.rmtree(work)
