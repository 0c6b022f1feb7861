#!/usr/bin/env python3
"""Issue 15's speed criterion: the whole `myodyn run` process (median of three) against OpenSim
4.6's InverseDynamicsTool + AnalyzeTool/StaticOptimization + AnalyzeTool/JointReaction on the
same inputs (the setups of compare_id.py / compare_so.py: p = 2, muscle physiology, the
model's force set plus ACTUATORS, OpenSim's default optimizer settings, JointReaction of all
joints on child in ground from its SO forces). OpenSim's time is the sum of the three
`tool.run()` calls inside one Python process (its import and model-file parsing by the
tool included, Python start-up not); myodyn's is the wall time of the process seen from here.

Usage (repository root; the study must describe the same inputs):
    /work/main/.venv-tools/bin/python bench/opensim/speed.py STUDY.toml MODEL COORDS LOADS ACTUATORS \
        CUTOFF START END [--myodyn target/release/myodyn]
"""
import argparse, os, shutil, statistics, subprocess, sys, tempfile, time

OSIM = r'''
import sys, time, opensim as osim
work, model, coords, loads, cutoff, t0, t1 = sys.argv[1:8]
t = time.perf_counter()
tool = osim.InverseDynamicsTool()
tool.setModelFileName(model); tool.setCoordinatesFileName(coords); tool.setLowpassCutoffFrequency(float(cutoff))
tool.setExternalLoadsFileName(loads); ex = osim.ArrayStr(); ex.append("Muscles"); tool.setExcludedForces(ex)
tool.setStartTime(float(t0)); tool.setEndTime(float(t1)); tool.setResultsDir(work); tool.setOutputGenForceFileName("id.sto")
assert tool.run()
t_id = time.perf_counter() - t
t = time.perf_counter(); assert osim.AnalyzeTool(f"{work}/so.xml").run(); t_so = time.perf_counter() - t
t = time.perf_counter(); assert osim.AnalyzeTool(f"{work}/jr.xml").run(); t_jr = time.perf_counter() - t
print("TIMES", t_id, t_so, t_jr, osim.__version__)
'''


def setup(name, work, model, coords, loads, acts, cutoff, t0, t1, analysis):
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="{name}">
  <model_file>{model}</model_file><replace_force_set>false</replace_force_set>
  <force_set_files>{acts}</force_set_files><results_directory>{work}</results_directory>
  <output_precision>10</output_precision><initial_time>{t0}</initial_time><final_time>{t1}</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>{analysis}</objects><groups /></AnalysisSet>
  <external_loads_file>{loads}</external_loads_file><coordinates_file>{coords}</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>{cutoff}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>"""


def main():
    ap = argparse.ArgumentParser()
    for k in ["study", "model", "coords", "loads", "actuators", "cutoff", "start", "end"]:
        ap.add_argument(k)
    ap.add_argument("--myodyn", default="target/release/myodyn")
    a = ap.parse_args()
    model, coords, loads, acts = (os.path.abspath(p) for p in (a.model, a.coords, a.loads, a.actuators))
    work = tempfile.mkdtemp()
    so = f"""<StaticOptimization name="StaticOptimization"><on>true</on><start_time>{a.start}</start_time>
  <end_time>{a.end}</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
  <use_muscle_physiology>true</use_muscle_physiology></StaticOptimization>"""
    jr = f"""<JointReaction name="JointReaction"><on>true</on><start_time>{a.start}</start_time>
  <end_time>{a.end}</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <forces_file>{work}/so_StaticOptimization_force.sto</forces_file><joint_names>all</joint_names>
  <apply_on_bodies>child</apply_on_bodies><express_in_frame>ground</express_in_frame></JointReaction>"""
    with open(f"{work}/so.xml", "w") as f:
        f.write(setup("so", work, model, coords, loads, acts, a.cutoff, a.start, a.end, so))
    with open(f"{work}/jr.xml", "w") as f:
        f.write(setup("jr", work, model, coords, loads, acts, a.cutoff, a.start, a.end, jr))
    with open(f"{work}/run.py", "w") as f:
        f.write(OSIM)

    def myodyn():
        out = f"{work}/my_out"
        shutil.rmtree(out, ignore_errors=True)
        t = time.perf_counter()
        r = subprocess.run([a.myodyn, "run", os.path.abspath(a.study), "--out", out], capture_output=True, text=True)
        dt = time.perf_counter() - t
        if r.returncode != 0:
            print(r.stderr[-2000:]); sys.exit(2)
        return dt

    before = [myodyn() for _ in range(3)]
    p = subprocess.run([sys.executable, f"{work}/run.py", work, model, coords, loads, a.cutoff, a.start, a.end],
                       cwd=work, capture_output=True, text=True)
    line = [l for l in p.stdout.splitlines() if l.startswith("TIMES")]
    if p.returncode != 0 or not line:
        print((p.stdout + p.stderr)[-3000:]); sys.exit(2)
    t_id, t_so, t_jr = (float(x) for x in line[0].split()[1:4])
    after = [myodyn() for _ in range(3)]
    m = statistics.median(after)
    osim_total = t_id + t_so + t_jr
    print(f"OpenSim {line[0].split()[4]}: ID {t_id:.2f} s + SO {t_so:.2f} s + JR {t_jr:.2f} s = {osim_total:.2f} s")
    print(f"myodyn whole process: {', '.join(f'{x:.3f}' for x in after)} s (median {m:.3f}); "
          f"before OpenSim ran: {', '.join(f'{x:.3f}' for x in before)} s")
    print(f"SPEED ratio (OpenSim ID+SO+JR / median myodyn process): {osim_total / m:.0f}x "
          f"(with the before-runs' median: {osim_total / statistics.median(before):.0f}x)")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
