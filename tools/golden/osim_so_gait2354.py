#!/usr/bin/env python3
"""Golden file for myodyn-osim: OpenSim's Static Optimization on the Gait2354 pipeline
(54 Thelen2003Muscle), to check the Thelen rigid-tendon capacity end to end.

AnalyzeTool on OutputReference/subject01_walk1_ik.mot (coordinates low-passed at 6 Hz),
external loads subject01_walk1_grf.xml, the pipeline's CMC actuators (residuals and reserves,
gait2354_CMC_Actuators.xml), model OutputReference/subject01_simbody_adjusted.osim,
StaticOptimization with activation exponent 2 and muscle physiology, 0.8 to 1.18 s (the
pipeline's analysis window).

Writes <outdir>/osim_so_gait2354.sto (muscle and actuator forces, 6 significant digits) and
records tool, version, command and time in its header.

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_so_gait2354.py \
        ../shared/data/opensim-models/Pipelines/Gait2354_Simbody crates/osim/tests/golden
"""
import os, sys, time, tempfile, shutil
import opensim as osim

data, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
work = tempfile.mkdtemp()
os.chdir(work)
xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
 <AnalyzeTool name="golden">
  <model_file>{data}/OutputReference/subject01_simbody_adjusted.osim</model_file>
  <replace_force_set>false</replace_force_set>
  <force_set_files>{data}/gait2354_CMC_Actuators.xml</force_set_files>
  <results_directory>{work}</results_directory>
  <output_precision>10</output_precision>
  <initial_time>0.8</initial_time>
  <final_time>1.18</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>
   <StaticOptimization name="StaticOptimization"><on>true</on><start_time>0.8</start_time>
    <end_time>1.18</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
    <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
    <use_muscle_physiology>true</use_muscle_physiology>
    <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
    <optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization>
  </objects><groups /></AnalysisSet>
  <external_loads_file>{data}/subject01_walk1_grf.xml</external_loads_file>
  <coordinates_file>{data}/OutputReference/subject01_walk1_ik.mot</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
 </AnalyzeTool>
</OpenSimDocument>
"""
with open(f"{work}/setup.xml", "w") as f:
    f.write(xml)
tool = osim.AnalyzeTool(f"{work}/setup.xml")
t0 = time.perf_counter(); tool.run(); t_so = time.perf_counter() - t0
t = osim.TimeSeriesTable(f"{work}/golden_StaticOptimization_force.sto")
labels, times = list(t.getColumnLabels()), list(t.getIndependentColumn())
os.makedirs(outdir, exist_ok=True)
dst = f"{outdir}/osim_so_gait2354.sto"
with open(dst, "w") as f:
    f.write(f"osim_so_gait2354.sto\nversion=1\nnRows={len(times)}\nnColumns={len(labels)+1}\ninDegrees=no\n")
    f.write(f"# tool: OpenSim {osim.__version__} (Python package) AnalyzeTool + StaticOptimization (p=2, muscle physiology, model force set + gait2354_CMC_Actuators.xml), 6 Hz coordinates, 0.8-1.18 s; {t_so:.2f} s on this machine\n")
    f.write(f"# command: .venv-tools/bin/python tools/golden/osim_so_gait2354.py {sys.argv[1]} {sys.argv[2]}\nendheader\n")
    f.write("time\t" + "\t".join(labels) + "\n")
    for i in range(len(times)):
        row = t.getRowAtIndex(i)
        f.write(f"{times[i]:.9g}\t" + "\t".join(f"{row[j]:.6g}" for j in range(len(labels))) + "\n")
print(f"SO {t_so:.2f} s, {len(times)} frames; wrote {dst}")
shutil.rmtree(work)
