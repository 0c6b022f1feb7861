#!/usr/bin/env python3
"""Side by side: OpenSim 4.6 (ID, Static Optimization, JointReaction) vs `myodyn run` on gait10dof18musc.

Both sides get the same inputs: subject01.osim, OpenSim's IK result (reference/IK), a 6 Hz
low-pass of the coordinates, the ground reactions of subject01_walk_grf.xml (unfiltered), the
example's reserve/residual actuators, activation exponent 2. myodyn runs
examples/opensim_gait/study.toml (processing = "opensim") with its release binary.

Usage, from the repository root (creates the private venv .venv-tools with opensim==4.6 and
numpy on first use, builds the release binary unless --binary is given):
    python3 bench/opensim/compare.py [--data ../shared/data/opensim-gait10dof18musc]
                                     [--binary target/release/myodyn] [--repeat 5]
Prints per-tool times (OpenSim's tool.run(), inside this Python process), myodyn's time inside
its process for the OpenSim stage (read, filter, ID, SO, JR and their tables written: what
tool.run() covers) and its whole-process wall time (every default output including the gait
stage, plots and report.html, plus exec/exit; /bin/true is timed for scale; issue 20 judges
this one), the speed-ups against the sum of OpenSim's tools, and the differences.
"""
import argparse, json, os, shutil, subprocess, sys, tempfile, time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
VENV = os.path.join(ROOT, ".venv-tools")


def ensure_opensim():
    try:
        import opensim  # noqa: F401
        import numpy  # noqa: F401
        return
    except ImportError:
        pass
    py = os.path.join(VENV, "bin", "python")
    if os.path.abspath(sys.executable) == os.path.abspath(py):
        subprocess.check_call([py, "-m", "pip", "install", "opensim==4.6", "numpy"])
    else:
        if not os.path.exists(py):
            subprocess.check_call([sys.executable, "-m", "venv", VENV])
        r = subprocess.run([py, "-c", "import opensim, numpy"], capture_output=True)
        if r.returncode != 0:
            subprocess.check_call([py, "-m", "pip", "install", "opensim==4.6", "numpy"])
    os.execv(py, [py] + sys.argv)


ensure_opensim()
import numpy as np  # noqa: E402
import opensim as osim  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data", "opensim-gait10dof18musc"))
ap.add_argument("--binary", default=None)
ap.add_argument("--repeat", type=int, default=5)
args = ap.parse_args()
data = os.path.abspath(args.data)
work = tempfile.mkdtemp()
if args.binary:
    args.binary = os.path.abspath(args.binary)
os.chdir(work)  # OpenSim writes opensim.log into the working directory
osim.Logger.setLevelString("warn")


def analyze_setup(name, analysis):
    xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="{name}">
  <model_file>{data}/subject01.osim</model_file><replace_force_set>false</replace_force_set>
  <force_set_files>{data}/gait10dof_Reserve_Actuators.xml</force_set_files>
  <results_directory>{work}</results_directory><output_precision>10</output_precision>
  <initial_time>0</initial_time><final_time>2.5</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>{analysis}</objects><groups /></AnalysisSet>
  <external_loads_file>{data}/ExperimentalData/subject01_walk_grf.xml</external_loads_file>
  <coordinates_file>{data}/reference/IK/subject01_walk_IK.mot</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>6</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>"""
    p = f"{work}/{name}.xml"
    open(p, "w").write(xml)
    return p


def table(path):
    t = osim.TimeSeriesTable(path)
    return {l: t.getDependentColumn(l).to_numpy() for l in t.getColumnLabels()}


# --- OpenSim ---
tool = osim.InverseDynamicsTool()
tool.setModelFileName(f"{data}/subject01.osim")
tool.setCoordinatesFileName(f"{data}/reference/IK/subject01_walk_IK.mot")
tool.setLowpassCutoffFrequency(6.0)
tool.setExternalLoadsFileName(f"{data}/ExperimentalData/subject01_walk_grf.xml")
excl = osim.ArrayStr(); excl.append("Muscles"); tool.setExcludedForces(excl)
tool.setStartTime(0.0); tool.setEndTime(2.5)
tool.setResultsDir(work); tool.setOutputGenForceFileName("id.sto")
t0 = time.perf_counter(); tool.run(); t_id = time.perf_counter() - t0

so_xml = """<StaticOptimization name="StaticOptimization"><on>true</on><start_time>0</start_time>
 <end_time>2.5</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
 <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
 <use_muscle_physiology>true</use_muscle_physiology>
 <optimizer_convergence_criterion>0.0001</optimizer_convergence_criterion>
 <optimizer_max_iterations>100</optimizer_max_iterations></StaticOptimization>"""
so_tool = osim.AnalyzeTool(analyze_setup("so", so_xml))
t0 = time.perf_counter(); so_tool.run(); t_so = time.perf_counter() - t0
forces_file = f"{work}/so_StaticOptimization_force.sto"
jr_xml = f"""<JointReaction name="JointReaction"><on>true</on><start_time>0</start_time>
 <end_time>2.5</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
 <forces_file>{forces_file}</forces_file><joint_names>all</joint_names>
 <apply_on_bodies>child</apply_on_bodies><express_in_frame>ground</express_in_frame></JointReaction>"""
jr_tool = osim.AnalyzeTool(analyze_setup("jr", jr_xml))
t0 = time.perf_counter(); jr_tool.run(); t_jr = time.perf_counter() - t0
jr_file = [f for f in os.listdir(work) if f.startswith("jr_JointReaction") and f.endswith(".sto")][0]

# --- myodyn ---
binary = args.binary
if binary is None:
    env = dict(os.environ)
    subprocess.check_call(["cargo", "build", "--release", "-p", "myodyn"], cwd=ROOT, env=env)
    tdir = env.get("CARGO_TARGET_DIR", os.path.join(ROOT, "target"))
    binary = os.path.join(tdir, "release", "myodyn")
study = os.path.join(ROOT, "examples", "opensim_gait", "study.toml")
out = os.path.join(work, "myodyn_out")
walls, inside, floor = [], [], []
for _ in range(max(1, args.repeat)):
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    p = subprocess.run([binary, "run", study, "--out", out], check=True, capture_output=True, text=True)
    walls.append(time.perf_counter() - t0)
    # "…, analysis A ms, with the outputs written T ms": T is the OpenSim stage inside the process
    # (read, filter, ID, SO, JR and their tables written), like OpenSim's tool.run() times above;
    # the gait stage, plots and report.html follow it. Issue 20 judges the whole process.
    inside.append(float(p.stdout.split("with the outputs written ")[1].split(" ms")[0]) / 1e3)
    t0 = time.perf_counter()
    subprocess.run(["/bin/true"], check=True, capture_output=True)
    floor.append(time.perf_counter() - t0)
t_my = float(np.median(walls))
t_in = float(np.median(inside))
summary = json.load(open(os.path.join(out, "summary.json")))


def csv(path):
    a = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    return {n: a[n] for n in a.dtype.names}


print(f"OpenSim {osim.__version__}: ID {t_id:.3f} s, StaticOptimization {t_so:.3f} s, JointReaction {t_jr:.3f} s; "
      f"sum {t_id + t_so + t_jr:.3f} s")
t_os = t_id + t_so + t_jr
print(f"myodyn run, median of {len(walls)} runs:")
print(f"  inside the process (read, filter, ID, SO, JR and their tables written, like tool.run(); "
      f"the gait stage, plots and report.html come after it): "
      f"{t_in * 1e3:.1f} ms (fastest {min(inside) * 1e3:.1f}) -> {t_os / t_in:.0f}x")
print(f"  whole process as seen from here (every default output, report.html included; exec and exit): "
      f"{t_my * 1e3:.1f} ms (fastest "
      f"{min(walls) * 1e3:.1f}) -> {t_os / t_my:.0f}x; for scale, /bin/true takes {np.median(floor) * 1e3:.1f} ms")
print(f"  load average {os.getloadavg()[0]:.1f}")

oid = table(f"{work}/id.sto")
mid = csv(os.path.join(out, "joint_moments.csv"))
print("\nID (myodyn vs OpenSim now), RMS per column:")
for k, v in oid.items():
    print(f"  {k:28s} {np.sqrt(np.mean((mid[k] - v) ** 2)):.2e}")
oso = table(forces_file)
mso = csv(os.path.join(out, "muscle_forces.csv"))
print(f"\nStatic Optimization: myodyn solved {summary['static_optimization']['frames_solved']} of {summary['frames']} frames")
for k in mso:
    if k == "time" or k not in oso:
        continue
    a, b = mso[k], oso[k]
    r = np.corrcoef(a, b)[0, 1] if np.std(b) > 0 and np.std(a) > 0 else float("nan")
    print(f"  {k:28s} r = {r:.4f}  RMS {np.sqrt(np.mean((a - b) ** 2)):9.3f}  OpenSim peak {np.max(b):9.2f}")
ojr = table(f"{work}/{jr_file}")
mjr = csv(os.path.join(out, "joint_reactions_muscles.csv"))
print("\nJointReaction with muscles (on child, in ground), RMS per column with |peak| > 1:")
for k in mjr:
    if k == "time" or k not in ojr or np.max(np.abs(ojr[k])) <= 1.0:
        continue
    a, b = mjr[k], ojr[k]
    print(f"  {k:40s} r = {np.corrcoef(a, b)[0, 1]:.4f}  RMS {np.sqrt(np.mean((a - b) ** 2)):8.2f}  peak {np.max(np.abs(b)):8.1f}")
shutil.rmtree(work)
