#!/usr/bin/env python3
"""Golden files for myodyn-osim: OpenSim's Static Optimization and JointReaction on gait10dof18musc.

AnalyzeTool on the reference IK (coordinates low-passed at 6 Hz, as the ID setup), external
loads subject01_walk_grf.xml, the example's reserve/residual actuators
(gait10dof_Reserve_Actuators.xml), StaticOptimization with activation exponent 2 and muscle
physiology, then JointReaction (all joints, on child, in ground) using the SO forces.

Writes (small text tables, 6 significant digits):
  <outdir>/osim_so_forces.sto        every frame: muscle and actuator forces (N, N m)
  <outdir>/osim_jr_muscles.sto       every 5th frame: joint reactions with muscles (N, N m)
  <outdir>/osim_so_jr.provenance     tool, version, command, timings

Usage (from the repository root):
    .venv-tools/bin/python tools/golden/osim_so_jr.py \
        ../shared/data/opensim-gait10dof18musc crates/osim/tests/golden
"""
import os, sys, time, tempfile, shutil
import opensim as osim

data, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
work = tempfile.mkdtemp()
os.chdir(work)  # OpenSim writes opensim.log into the working directory

def setup(name, analysis):
    """AnalyzeTool setup XML (the Python API cannot load the coordinates without it)."""
    xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
 <AnalyzeTool name="{name}">
  <model_file>{data}/subject01.osim</model_file>
  <replace_force_set>false</replace_force_set>
  <force_set_files>{data}/gait10dof_Reserve_Actuators.xml</force_set_files>
  <results_directory>{work}</results_directory>
  <output_precision>10</output_precision>
  <initial_time>0</initial_time>
  <final_time>2.5</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>{analysis}</objects><groups /></AnalysisSet>
  <external_loads_file>{data}/ExperimentalData/subject01_walk_grf.xml</external_loads_file>
  <coordinates_file>{data}/reference/IK/subject01_walk_IK.mot</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
 </AnalyzeTool>
</OpenSimDocument>
"""
    path = f"{work}/{name}_setup.xml"
    with open(path, "w") as f:
        f.write(xml)
    return path

so_xml = """<StaticOptimization name="StaticOptimization"><on>true</on><start_time>0</start_time>
  <end_time>2.5</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
  <use_muscle_physiology>true</use_muscle_physiology>
  <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
  <optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization>"""
tool = osim.AnalyzeTool(setup("golden", so_xml))
t0 = time.perf_counter(); tool.run(); t_so = time.perf_counter() - t0
forces = f"{work}/golden_StaticOptimization_force.sto"

jr_xml = f"""<JointReaction name="JointReaction"><on>true</on><start_time>0</start_time>
  <end_time>2.5</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <forces_file>{forces}</forces_file><joint_names>all</joint_names>
  <apply_on_bodies>child</apply_on_bodies><express_in_frame>ground</express_in_frame></JointReaction>"""
tool2 = osim.AnalyzeTool(setup("golden_jr", jr_xml))
t0 = time.perf_counter(); tool2.run(); t_jr = time.perf_counter() - t0
jrfile = [f for f in os.listdir(work) if "JointReaction" in f and f.endswith(".sto")][0]

def shrink(src, dst, every):
    t = osim.TimeSeriesTable(src)
    labels = list(t.getColumnLabels())
    times = list(t.getIndependentColumn())
    with open(dst, "w") as f:
        f.write(f"{os.path.basename(dst)}\nversion=1\nnRows={len(range(0, len(times), every))}\nnColumns={len(labels)+1}\ninDegrees=no\n")
        f.write(f"# OpenSim {osim.__version__}, tools/golden/osim_so_jr.py (see osim_so_jr.provenance)\nendheader\n")
        f.write("time\t" + "\t".join(labels) + "\n")
        for i in range(0, len(times), every):
            row = t.getRowAtIndex(i)
            f.write(f"{times[i]:.9g}\t" + "\t".join(f"{row[j]:.6g}" for j in range(len(labels))) + "\n")

os.makedirs(outdir, exist_ok=True)
shrink(forces, f"{outdir}/osim_so_forces.sto", 1)
shrink(f"{work}/{jrfile}", f"{outdir}/osim_jr_muscles.sto", 5)
with open(f"{outdir}/osim_so_jr.provenance", "w") as f:
    f.write(f"tool: OpenSim {osim.__version__} (Python package) AnalyzeTool + StaticOptimization (p=2, muscle physiology, model force set + gait10dof_Reserve_Actuators.xml) then JointReaction (all joints, child, ground) on the SO forces\n")
    f.write("inputs: reference/IK/subject01_walk_IK.mot (6 Hz low-pass), ExperimentalData/subject01_walk_grf.xml, subject01.osim\n")
    f.write(f"command: .venv-tools/bin/python tools/golden/osim_so_jr.py {sys.argv[1]} {sys.argv[2]}\n")
    f.write(f"timing on this machine: StaticOptimization {t_so:.2f} s, JointReaction {t_jr:.2f} s\n")
print(f"SO {t_so:.2f} s, JR {t_jr:.2f} s; wrote {outdir}")
shutil.rmtree(work)
