#!/usr/bin/env python3
"""Side-by-side: OpenSim 4.6 Static Optimization (AnalyzeTool) vs myodyn-osim's library.

Same inputs on both sides: model, coordinates (low-passed at --cutoff, OpenSim processing),
external loads, an actuator file appended to the model's force set (use_model_force_set true,
activation exponent 2, muscle physiology). OpenSim runs in a temporary directory in a
subprocess (its console output is parsed for "could not find a solution at time = t");
myodyn runs `cargo run --release -p myodyn-osim --example run_so`. Prints frames solved by
each, frames OpenSim solves that myodyn does not, and per-column correlation r and RMS
difference over the frames both solve (muscle paths: wrapping is not modelled by this
branch, so r is a path-geometry figure too).

Issue 15's criteria are printed as `JUDGED` lines: over the frames both solve, every muscle whose
OpenSim peak |force| exceeds 5 % of its max_isometric_force must have r >= 0.95 and RMS <= 5 % of
max_isometric_force; with --jr (OpenSim's JointReaction, all joints, on child, in ground, on its
SO forces, beside myodyn's), every reaction column's RMS difference must be <= 5 % of its OpenSim
peak, the peak floored at 5 % of the largest peak of the same kind (forces: the largest force
column; moments: the largest moment column; point columns are not compared).

Usage (repository root, private venv):
    .venv-tools/bin/python bench/opensim/compare_so.py MODEL COORDS [--loads X.xml]
        [--cutoff 6] [--actuators A.xml] [--start T0] [--end T1] [--jr] [--keep DIR]
"""
import xml.etree.ElementTree as ET
import argparse, os, re, subprocess, sys, tempfile, shutil, time
import numpy as np


def read_sto(path):
    with open(path) as f:
        lines = f.read().splitlines()
    k = next(i for i, l in enumerate(lines) if l.strip().lower() == "endheader")
    labels = lines[k + 1].split("\t")
    data = np.array([[float(x) for x in l.split("\t")] for l in lines[k + 2:] if l.strip()])
    return labels, data


OSIM = r'''
import sys, opensim as osim
setup = sys.argv[1]
tool = osim.AnalyzeTool(setup)
tool.run()
print("OPENSIM_VERSION", osim.__version__)
'''


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("model"); ap.add_argument("coords")
    ap.add_argument("--loads"); ap.add_argument("--cutoff", type=float, default=6.0)
    ap.add_argument("--actuators"); ap.add_argument("--start", type=float); ap.add_argument("--end", type=float)
    ap.add_argument("--myodyn", default="target/release/examples/run_so")
    ap.add_argument("--osim-tol", type=float, default=1e-4, help="OpenSim's optimizer_convergence_criterion (its example's 1e-4)")
    ap.add_argument("--osim-maxit", type=int, default=100, help="OpenSim's optimizer_max_iterations (its example's 100)")
    ap.add_argument("--jr", action="store_true", help="also compare JointReaction (OpenSim: a second AnalyzeTool on its SO forces)")
    ap.add_argument("--keep", help="copy OpenSim's and myodyn's force files and OpenSim's log into this directory")
    ap.add_argument("--osim-cache", help="keep OpenSim's results (and its setups) in this directory and reuse them when the "
                    "setups are the same (OpenSim's SO on Rajagopal takes minutes); its timings are then the cached run's")
    a = ap.parse_args()
    model, coords = os.path.abspath(a.model), os.path.abspath(a.coords)
    loads = os.path.abspath(a.loads) if a.loads else None
    acts = os.path.abspath(a.actuators) if a.actuators else None
    work = tempfile.mkdtemp()
    _, cd = read_sto(coords)  # OpenSim itself only runs in the subprocess (cwd = work)
    t0 = a.start if a.start is not None else cd[0, 0]
    t1 = a.end if a.end is not None else cd[-1, 0]
    so_xml = f"""<StaticOptimization name="StaticOptimization"><on>true</on><start_time>{t0}</start_time>
  <end_time>{t1}</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <use_model_force_set>true</use_model_force_set><activation_exponent>2</activation_exponent>
  <use_muscle_physiology>true</use_muscle_physiology>
  <optimizer_convergence_criterion>{a.osim_tol}</optimizer_convergence_criterion>
  <optimizer_max_iterations>{a.osim_maxit}</optimizer_max_iterations></StaticOptimization>"""
    xml = f"""<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000"><AnalyzeTool name="cmp">
  <model_file>{model}</model_file><replace_force_set>false</replace_force_set>
  <force_set_files>{acts or ''}</force_set_files><results_directory>{work}</results_directory>
  <output_precision>10</output_precision><initial_time>{t0}</initial_time><final_time>{t1}</final_time>
  <solve_for_equilibrium_for_auxiliary_states>false</solve_for_equilibrium_for_auxiliary_states>
  <AnalysisSet name="Analyses"><objects>{so_xml}</objects><groups /></AnalysisSet>
  <external_loads_file>{loads or ''}</external_loads_file><coordinates_file>{coords}</coordinates_file>
  <lowpass_cutoff_frequency_for_coordinates>{a.cutoff}</lowpass_cutoff_frequency_for_coordinates>
</AnalyzeTool></OpenSimDocument>"""
    with open(f"{work}/setup.xml", "w") as f:
        f.write(xml)
    with open(f"{work}/run.py", "w") as f:
        f.write(OSIM)
    cache = os.path.abspath(a.osim_cache) if a.osim_cache else None
    if cache:
        # setups name the temporary folder: compare them with it blanked out
        key = xml.replace(work, "@WORK@") + ("JR" if a.jr else "")
        hit = os.path.exists(f"{cache}/key.txt") and open(f"{cache}/key.txt").read() == key
        if hit:
            for f in os.listdir(cache):
                if f.endswith(".sto"):
                    shutil.copy(f"{cache}/{f}", work)
            log = open(f"{cache}/log.txt").read()
            t_osim, t_jr_cached = (float(v) for v in open(f"{cache}/times.txt").read().split())
            print(f"OpenSim results reused from {cache}")
    else:
        hit = False
    if not hit:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, f"{work}/run.py", f"{work}/setup.xml"], cwd=work, capture_output=True, text=True)
        t_osim = time.perf_counter() - t
        log = p.stdout + p.stderr
        if p.returncode != 0:
            print(log[-3000:]); sys.exit(2)
    version = (re.findall(r"OPENSIM_VERSION (\S+)", log) or ["?"])[0]
    failed_osim = sorted(float(x) for x in re.findall(r"could not find a solution at time = ([-+]?[0-9]+(?:\.[0-9]+)?(?:[eE][-+]?[0-9]+)?)", log))
    lo, do = read_sto(f"{work}/cmp_StaticOptimization_force.sto")
    t_jr = 0.0
    if a.jr:
        jr_xml = f"""<JointReaction name="JointReaction"><on>true</on><start_time>{t0}</start_time>
  <end_time>{t1}</end_time><step_interval>1</step_interval><in_degrees>true</in_degrees>
  <forces_file>{work}/cmp_StaticOptimization_force.sto</forces_file><joint_names>all</joint_names>
  <apply_on_bodies>child</apply_on_bodies><express_in_frame>ground</express_in_frame></JointReaction>"""
        with open(f"{work}/setup_jr.xml", "w") as f:
            f.write(xml.replace(so_xml, jr_xml).replace('name="cmp"', 'name="cmpjr"'))
        if hit:
            t_jr = t_jr_cached
        else:
            t = time.perf_counter()
            p2 = subprocess.run([sys.executable, f"{work}/run.py", f"{work}/setup_jr.xml"], cwd=work, capture_output=True, text=True)
            t_jr = time.perf_counter() - t
            if p2.returncode != 0:
                print((p2.stdout + p2.stderr)[-3000:]); sys.exit(2)
        jrf = [f for f in os.listdir(work) if f.startswith("cmpjr") and "JointReaction" in f and f.endswith(".sto")][0]
        ljo, djo = read_sto(f"{work}/{jrf}")
    if cache and not hit:
        os.makedirs(cache, exist_ok=True)
        for f in os.listdir(work):
            if f.endswith(".sto"):
                shutil.copy(f"{work}/{f}", cache)
        open(f"{cache}/log.txt", "w").write(log)
        open(f"{cache}/times.txt", "w").write(f"{t_osim} {t_jr}")
        open(f"{cache}/key.txt", "w").write(key)
    exe = a.myodyn
    if not os.path.exists(exe):
        subprocess.run(["cargo", "build", "--release", "-p", "myodyn-osim", "--example", "run_so"], check=True)
    t = time.perf_counter()
    r = subprocess.run([exe, model, coords, loads or "-", str(a.cutoff), acts or "-", f"{work}/my.sto", str(t0), str(t1)]
                       + ([f"{work}/my_jr.sto"] if a.jr else []),
                       capture_output=True, text=True)
    t_my = time.perf_counter() - t
    if r.returncode != 0:
        print("myodyn failed:", r.stderr[-2000:]); sys.exit(2)
    lm, dm = read_sto(f"{work}/my.sto")
    tol = 0.5 * np.median(np.diff(do[:, 0])) if len(do) > 1 else 1e-6
    pairs = [(i, j) for i, tt in enumerate(do[:, 0]) for j in np.nonzero(np.abs(dm[:, 0] - tt) < tol)[0][:1]]
    osim_ok = [i for i in range(len(do)) if not any(abs(do[i, 0] - ft) < 1e-6 for ft in failed_osim)]
    my_ok = set(j for j in range(len(dm)) if np.all(np.isfinite(dm[j, 1:])))
    pj = dict(pairs)
    missed = [do[i, 0] for i in osim_ok if pj.get(i) not in my_ok]
    print(f"model {os.path.basename(model)}: OpenSim {version} solved {len(osim_ok)} of {len(do)} frames "
          f"({t_osim:.1f} s incl. start-up); myodyn solved {len(my_ok)} of {len(dm)} ({t_my:.2f} s process)")
    print(f"  frames OpenSim solves and myodyn does not: {len(missed)} {missed[:10]}")
    both = [(i, j) for i, j in pairs if i in osim_ok and j in my_ok]
    rs = []
    skipped = []
    for c, lab in enumerate(lo[1:], 1):
        if lab not in lm:
            skipped.append(lab); continue
        x = do[[i for i, _ in both], c]; y = dm[[j for _, j in both], lm.index(lab)]
        rr = np.corrcoef(x, y)[0, 1] if np.std(x) > 1e-9 and np.std(y) > 1e-9 else float("nan")
        rs.append((rr, lab, np.sqrt(np.mean((x - y) ** 2)), np.max(np.abs(x))))
    rs.sort(key=lambda v: (np.nan_to_num(v[0], nan=2.0)))
    # The objective Σ aᵖ (p = 2) of each side's solution over the frames both solve, the actuators
    # OpenSim's activation file lists: myodyn's lower with the constraints met means OpenSim's
    # optimizer stopped short of the optimum (its convergence criterion), not a different problem.
    la_o, da_o = read_sto(f"{work}/cmp_StaticOptimization_activation.sto")
    if os.path.exists(f"{work}/my.sto.activation.sto"):
        la_m, da_m = read_sto(f"{work}/my.sto.activation.sto")
        common = [l for l in la_o[1:] if l in la_m]
        po = np.array([np.sum(da_o[i, [la_o.index(l) for l in common]] ** 2) for i, _ in both])
        pm = np.array([np.sum(da_m[j, [la_m.index(l) for l in common]] ** 2) for _, j in both])
        if len(po):
            print(f"  objective Σa² over {len(common)} actuators, frames both solve: myodyn / OpenSim median {np.median(pm / po):.4f}, "
                  f"range {np.min(pm / po):.4f}–{np.max(pm / po):.4f} (myodyn lower in {int(np.sum(pm < po))} of {len(po)} frames)")
    for rr, lab, rms, mx in rs[:12]:
        print(f"  {lab:28s} r {rr:7.4f}  RMS {rms:9.3f}  (OpenSim max {mx:.1f})")
    # Issue 15's muscle criterion.
    fmax = {}
    for el in ET.parse(model).getroot().iter():
        mi = el.find("max_isometric_force")
        if mi is not None and el.get("name"):
            fmax[el.get("name")] = float(mi.text)
    judged, fails, worst = 0, [], None
    for c, lab in enumerate(lo[1:], 1):
        if lab not in fmax or lab not in lm:
            continue
        x = do[[i for i, _ in both], c]; y = dm[[j for _, j in both], lm.index(lab)]
        if np.max(np.abs(x)) <= 0.05 * fmax[lab]:
            continue
        judged += 1
        rr = np.corrcoef(x, y)[0, 1] if np.std(x) > 1e-9 and np.std(y) > 1e-9 else float("nan")
        rms = np.sqrt(np.mean((x - y) ** 2)) / fmax[lab]
        if not (rr >= 0.95 and rms <= 0.05):
            fails.append((lab, rr, rms))
        score = min(np.nan_to_num(rr, nan=-1.0), 0.95 + (0.05 - rms))
        if worst is None or score < worst[0]:
            worst = (score, lab, rr, rms, np.max(np.abs(x)) / fmax[lab])
    print(f"JUDGED muscles (OpenSim peak > 5 % of max isometric force): {judged}; meeting r >= 0.95 and RMS <= 5 % F0: "
          f"{judged - len(fails)}; worst {worst[1] if worst else '-'} (r {worst[2] if worst else float('nan'):.4f}, "
          f"RMS {100 * (worst[3] if worst else 0):.2f} % F0, OpenSim peak {100 * (worst[4] if worst else 0):.0f} % F0)")
    for lab, rr, rms in fails[:10]:
        print(f"  FAILS {lab}: r {rr:.4f}, RMS {100 * rms:.2f} % F0")
    jr_missed = []
    if a.jr:
        ljm, djm = read_sto(f"{work}/my_jr.sto")
        tolj = 0.5 * np.median(np.diff(djo[:, 0])) if len(djo) > 1 else 1e-6
        pr = [(i, j) for i, tt in enumerate(djo[:, 0]) for j in np.nonzero(np.abs(djm[:, 0] - tt) < tolj)[0][:1]]
        okt = set(round(do[i, 0], 6) for i, _ in both)
        pr = [(i, j) for i, j in pr if round(djo[i, 0], 6) in okt and np.all(np.isfinite(djm[j, 1:]))]
        cols = [(c, lab) for c, lab in enumerate(ljo[1:], 1) if lab in ljm and lab[-2] in "fm"]
        peaks = {lab: np.max(np.abs(djo[[i for i, _ in pr], c])) for c, lab in cols}
        big = {k: max([v for l, v in peaks.items() if l[-2] == k] or [0.0]) for k in "fm"}
        jr_rows = []
        for c, lab in cols:
            x = djo[[i for i, _ in pr], c]; y = djm[[j for _, j in pr], ljm.index(lab)]
            ref = max(peaks[lab], 0.05 * big[lab[-2]])
            rms = np.sqrt(np.mean((x - y) ** 2))
            jr_rows.append((rms / ref if ref > 0 else 0.0, lab, rms, peaks[lab]))
        jr_rows.sort(reverse=True)
        jr_missed = [v for v in jr_rows if v[0] > 0.05]
        print(f"JUDGED JointReaction columns: {len(jr_rows)} over {len(pr)} frames; within 5 % of the (floored) peak: "
              f"{len(jr_rows) - len(jr_missed)}; worst {jr_rows[0][1]} RMS {jr_rows[0][2]:.3f} = {100 * jr_rows[0][0]:.2f} % "
              f"(OpenSim peak {jr_rows[0][3]:.1f}); OpenSim JR {t_jr:.1f} s")
        for v in jr_rows[:6]:
            print(f"  {v[1]:40s} RMS {v[2]:10.3f}  {100 * v[0]:6.2f} % of floored peak (peak {v[3]:.1f})")
    if skipped:
        print(f"  OpenSim columns not in myodyn's output (external loads are not actuators): {len(skipped)}, e.g. {skipped[:3]}")
    finite = [v[0] for v in rs if np.isfinite(v[0])]
    if finite:
        print(f"  columns: {len(rs)}; r min {min(finite):.4f}, median {np.median(finite):.4f}; columns with r >= 0.95: "
              f"{sum(1 for v in finite if v >= 0.95)} of {len(finite)}")
    if a.keep:
        os.makedirs(a.keep, exist_ok=True)
        shutil.copy(f"{work}/cmp_StaticOptimization_force.sto", f"{a.keep}/osim_so_force.sto")
        shutil.copy(f"{work}/my.sto", f"{a.keep}/my_so_force.sto")
        if os.path.exists(f"{work}/my.sto.activation.sto"):
            shutil.copy(f"{work}/my.sto.activation.sto", f"{a.keep}/my_so_activation.sto")
        shutil.copy(f"{work}/cmp_StaticOptimization_activation.sto", f"{a.keep}/osim_so_activation.sto")
        if a.jr:
            shutil.copy(f"{work}/{jrf}", f"{a.keep}/osim_jr.sto")
            shutil.copy(f"{work}/my_jr.sto", f"{a.keep}/my_jr.sto")
        with open(f"{a.keep}/osim_so.log", "w") as f:
            f.write(log)
    shutil.rmtree(work)
    sys.exit(1 if missed else 0)


if __name__ == "__main__":
    main()
