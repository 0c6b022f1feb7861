#!/usr/bin/env python3
"""Rajagopal2016's walking inputs as the OpenSim example makes them, by OpenSim 4.6 itself.

Copies the example (../shared/data/opensim-models: Pipelines/Rajagopal and the generic model
Models/Rajagopal/Rajagopal2016.osim as its `../generic_unscaled.osim`) into a temporary folder,
runs OpenSim's ScaleTool with `Scale/scale_setup_walk_scaleOnly.xml` (85.07 kg, static_walk_1)
and its InverseKinematicsTool with `IK/ik_setup_walk.xml` on the scaled model, and writes to OUT:
`subject_scaled_walk.osim`, `ik_output_walk.mot`, `grf_walk.xml` (datafile made absolute) and
the RRA actuator file `rra_actuators.xml` and `weak_reserves.xml` (the same with its
CoordinateActuator reserves at 10 N·m per unit control). Nothing is written beside the shared data.

Usage (repository root):
    /work/main/.venv-tools/bin/python bench/opensim/rajagopal_inputs.py ../shared/data/opensim-models OUT
"""
import os, re, shutil, subprocess, sys, tempfile

RUN = r'''
import os, opensim as osim
# each tool from its own folder (OpenSim resolves the setup's relative paths against the cwd too)
os.chdir("Scale"); s = osim.ScaleTool("scale_setup_walk_scaleOnly.xml"); assert s.run()
os.chdir("../IK"); ik = osim.InverseKinematicsTool("ik_setup_walk.xml"); assert ik.run()
print("OPENSIM_VERSION", osim.__version__)
'''

src, out = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
os.makedirs(out, exist_ok=True)
work = tempfile.mkdtemp()
# copyfile, not copy2: the shared data are read-only and their modes must not come along
shutil.copytree(f"{src}/Pipelines/Rajagopal", f"{work}/Rajagopal", copy_function=shutil.copyfile)
for d, _, _ in os.walk(work):
    os.chmod(d, 0o755)
shutil.copyfile(f"{src}/Models/Rajagopal/Rajagopal2016.osim", f"{work}/Rajagopal/generic_unscaled.osim")
os.makedirs(f"{work}/Rajagopal/IK/results_walk", exist_ok=True)
p = subprocess.run([sys.executable, "-c", RUN], cwd=f"{work}/Rajagopal", capture_output=True, text=True)
if p.returncode != 0:
    print((p.stdout + p.stderr)[-3000:]); sys.exit(2)
print([l for l in p.stdout.splitlines() if l.startswith("OPENSIM_VERSION")])
shutil.copy(f"{work}/Rajagopal/Scale/subject_scaled_walk.osim", out)
shutil.copy(f"{work}/Rajagopal/IK/results_walk/ik_output_walk.mot", out)
shutil.copy(f"{work}/Rajagopal/RRA/walk/rra_actuators.xml", out)
grf = open(f"{src}/Pipelines/Rajagopal/ID/grf_walk.xml").read()
grf = grf.replace("../ExpData/grf_walk.mot", f"{src}/Pipelines/Rajagopal/ExpData/grf_walk.mot")
grf = grf.replace("../IK/results_walk/ik_output_walk.mot", f"{out}/ik_output_walk.mot")
open(f"{out}/grf_walk.xml", "w").write(grf)
# A stricter SO input: the same actuators with the CoordinateActuator reserves at 10 N·m per unit
# control (RRA's are 500-1000, so strong that SO leaves most muscles near their minimum).
acts = open(f"{out}/rra_actuators.xml").read()
acts = re.sub(r"<CoordinateActuator name=.*?</CoordinateActuator>",
              lambda m: re.sub(r"<optimal_force>[^<]*</optimal_force>", "<optimal_force>10</optimal_force>", m.group(0)),
              acts, flags=re.S)
open(f"{out}/weak_reserves.xml", "w").write(acts)
shutil.rmtree(work)
print("written", sorted(os.listdir(out)))
