#!/usr/bin/env python3
"""Golden files for myodyn-osim: OpenSim 4.6 Static Optimization on the generic Rajagopal2016
(80 Millard2012 muscles with WrapCylinder / WrapEllipsoid paths, two patella couplers, locked
wrists, 17 model CoordinateActuators) with the pipeline's RRA actuator file, whose reserves are
set to 20 N·m per unit control so that the muscles carry the joints (and so that its
`elbow_flex_r`, `pro_sup_r`, `_l`, named like the model's 10 N·m actuators, would show if they
were not skipped); its pelvis PointActuators keep their missing `force_is_global`.

1. OpenSim's IK of the walking trial on the model its ScaleTool makes (rajagopal_inputs.py),
   0.4-0.9 s (its Coupled patella coordinates in radians) -> rajagopal_motion.mot
2. AnalyzeTool + StaticOptimization (p = 2, muscle physiology, the model's force set plus the
   file, OpenSim's default optimizer settings, 6 Hz coordinates, no external loads),
   0.6-0.7 s -> osim_so_rajagopal.sto (forces) and osim_so_rajagopal_activation.sto

Usage (from the repository root):
    /work/main/.venv-tools/bin/python tools/golden/osim_so_rajagopal.py \
        ../shared/data/opensim-models crates/osim/tests/golden
"""
import os, re, shutil, subprocess, sys, tempfile, time

data, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
here = os.path.dirname(os.path.abspath(__file__))
model = f"{data}/Models/Rajagopal/Rajagopal2016.osim"
work = tempfile.mkdtemp()
motion = f"{out}/rajagopal_motion.mot"
# OpenSim's ScaleTool + IK of the walking trial (bench/opensim/rajagopal_inputs.py, in a
# temporary folder), rows 0.4-0.9 s kept; the generic model moves through these joint angles
# (the couplers' functions are not scaled, so the patella coordinates stay consistent).
subprocess.run([sys.executable, f"{here}/../../bench/opensim/rajagopal_inputs.py", data, f"{work}/inputs"], check=True,
               cwd=work, stdout=subprocess.DEVNULL)
lines = open(f"{work}/inputs/ik_output_walk.mot").read().splitlines()
k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
rows = [l for l in lines[k + 2:] if l.strip() and 0.4 - 1e-9 <= float(l.split()[0]) <= 0.9 + 1e-9]
head = [f"nRows={len(rows)}" if l.startswith("nRows=") else l for l in lines[:k + 2]]
with open(motion, "w") as f:
    f.write("\n".join(head + rows) + "\n")
acts = open(f"{data}/Pipelines/Rajagopal/RRA/walk/rra_actuators.xml").read()
acts = re.sub(r"<CoordinateActuator name=.*?</CoordinateActuator>",
              lambda m: re.sub(r"<optimal_force>[^<]*</optimal_force>", "<optimal_force>20</optimal_force>", m.group(0)),
              acts, flags=re.S)
reserves = f"{work}/rajagopal_reserves.xml"  # the test makes the same from the shared file
with open(reserves, "w") as f:
    f.write(acts)
os.chdir(work)  # opensim.log goes here
import opensim as osim
xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="golden">
  <model_file>{model}</model_file><replace_force_set>false</replace_force_set>
  <force_set_files>{reserves}</force_set_files><results_directory>{work}</results_directory>
  <output_precision>10</output_precision><initial_time>0.6</initial_time><final_time>0.7</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>
   <StaticOptimization name="StaticOptimization"><on>true</on><start_time>0.6</start_time>
    <end_time>0.7</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
    <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
    <use_muscle_physiology>true</use_muscle_physiology>
    <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
    <optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization>
  </objects><groups /></AnalysisSet>
  <external_loads_file></external_loads_file><coordinates_file>{motion}</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>"""
with open(f"{work}/setup.xml", "w") as f:
    f.write(xml)
t0 = time.perf_counter(); osim.AnalyzeTool(f"{work}/setup.xml").run(); t_so = time.perf_counter() - t0
for kind, name in [("force", "osim_so_rajagopal.sto"), ("activation", "osim_so_rajagopal_activation.sto")]:
    t = osim.TimeSeriesTable(f"{work}/golden_StaticOptimization_{kind}.sto")
    labels, times = list(t.getColumnLabels()), list(t.getIndependentColumn())
    with open(f"{out}/{name}", "w") as f:
        f.write(f"{name}\nversion=1\nnRows={len(times)}\nnColumns={len(labels)+1}\ninDegrees=no\n")
        f.write(f"# tool: OpenSim {osim.__version__} (Python package) AnalyzeTool + StaticOptimization (p=2, muscle physiology, model force set + RRA/walk/rra_actuators.xml with CoordinateActuator optimal_force 20, default optimizer settings), 6 Hz coordinates, 0.6-0.7 s, {kind}s; {t_so:.2f} s on this machine\n")
        f.write(f"# command: /work/main/.venv-tools/bin/python tools/golden/osim_so_rajagopal.py {sys.argv[1]} {sys.argv[2]}\nendheader\n")
        f.write("time\t" + "\t".join(labels) + "\n")
        for i, ti in enumerate(times):
            row = t.getRowAtIndex(i)
            f.write(f"{ti:.6f}\t" + "\t".join(f"{row[j]:.6g}" for j in range(len(labels))) + "\n")
print("wrote", out, f"(SO {t_so:.1f} s)")
