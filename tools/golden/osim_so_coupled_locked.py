#!/usr/bin/env python3
"""Golden files for myodyn-osim: OpenSim 4.6 Static Optimization on a leg with a coupled
patella and a locked ankle (crates/osim/tests/golden/coupled_leg.osim, the model of
crates/osim/tests/full_body.rs).

1. A motion written by OpenSim's own writer as its IK writes one: knee = 0.6 + 0.4 sin(3t)
   rad, the patella coordinate from the CoordinateCouplerConstraint (0.8 knee), the locked
   ankle at its default; converted to degrees by SimbodyEngine.convertRadiansToDegrees (the
   Coupled patella coordinate stays in radians) -> coupled_leg_motion.mot.
2. AnalyzeTool + StaticOptimization (p = 2, muscle physiology, model force set only, 6 Hz
   low-pass, no external loads): OpenSim balances the knee only (the patella is dependent,
   the ankle locked) -> coupled_leg_so_forces.sto (muscle forces, N).

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_so_coupled_locked.py crates/osim/tests/golden
"""
import os, re, subprocess, sys, tempfile
import numpy as np

out = os.path.abspath(sys.argv[1])
model_path = f"{out}/coupled_leg.osim"
work = tempfile.mkdtemp()
os.chdir(work)  # opensim.log goes here
import opensim as osim

model = osim.Model(model_path)
model.initSystem()
names = [c.getName() for c in model.getCoordinateSet()]
t = np.arange(0.0, 0.5 + 1e-9, 0.01)
knee = 0.6 + 0.4 * np.sin(3.0 * t)
vals = {"knee": knee, "pat": 0.8 * knee, "ankle": np.full_like(t, 0.1)}
labels = osim.ArrayStr(); labels.append("time")
for n in names:
    labels.append(n)
st = osim.Storage(); st.setColumnLabels(labels)
for k, tk in enumerate(t):
    v = osim.ArrayDouble()
    for n in names:
        v.append(float(vals[n][k]))
    st.append(float(tk), v)
st.setInDegrees(False)
model.getSimbodyEngine().convertRadiansToDegrees(st)
st.setName("coupled_leg_motion")
st.printResult(st, "coupled_leg_motion", out, -1, ".mot")

so = """<StaticOptimization name="StaticOptimization"><on>true</on><start_time>0</start_time>
  <end_time>0.5</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
  <use_muscle_physiology>true</use_muscle_physiology>
  <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
  <optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization>"""
xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="golden">
  <model_file>{model_path}</model_file><replace_force_set>false</replace_force_set>
  <force_set_files></force_set_files><results_directory>{work}</results_directory>
  <output_precision>10</output_precision><initial_time>0</initial_time><final_time>0.5</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>{so}</objects><groups /></AnalysisSet>
  <coordinates_file>{out}/coupled_leg_motion.mot</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>"""
with open(f"{work}/setup.xml", "w") as f:
    f.write(xml)
osim.AnalyzeTool(f"{work}/setup.xml").run()
res = osim.TimeSeriesTable(f"{work}/golden_StaticOptimization_force.sto")
cols = list(res.getColumnLabels())
times = list(res.getIndependentColumn())
with open(f"{out}/coupled_leg_so_forces.sto", "w") as f:
    f.write(f"coupled_leg_so_forces\nversion=1\nnRows={len(times)}\nnColumns={len(cols)+1}\ninDegrees=no\n")
    f.write(f"# OpenSim {osim.__version__} AnalyzeTool + StaticOptimization (p=2, muscle physiology, model force set), "
            f"6 Hz, no loads; command: .venv-tools/bin/python tools/golden/osim_so_coupled_locked.py crates/osim/tests/golden\nendheader\n")
    f.write("time\t" + "\t".join(cols) + "\n")
    for i, tt in enumerate(times):
        row = res.getRowAtIndex(i)
        f.write(f"{tt:.9g}\t" + "\t".join(f"{row[j]:.8g}" for j in range(len(cols))) + "\n")
print("wrote", f"{out}/coupled_leg_motion.mot", f"{out}/coupled_leg_so_forces.sto")
