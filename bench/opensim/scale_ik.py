#!/usr/bin/env python3
"""OpenSim 4.6 ScaleTool + InverseKinematicsTool beside one `myodyn run` with `[scale]` (generic
model → scaled model → IK), on the whole walking trials of the two pipelines in
../shared/data/opensim-models. Inputs are copied to a temporary directory; nothing is written
into the data folder.

Per case it prints, myodyn vs OpenSim:
* scaling: the measurement scale factors (OpenSim's log, full precision; relative), body
  masses (relative), inertias (relative to the body's largest moment), muscle optimal fibre and
  tendon slack lengths (relative), the placed markers (m) and the static pose (deg / m);
* IK over the trial: the largest coordinate difference, rotations in degrees and translations
  in metres, for all coordinates and for the pelvis and legs;
* the marker errors both ways: each tool's solution on its own scaled model (OpenSim's from
  its `_ik_marker_errors.sto`; myodyn's evaluated here by OpenSim on OpenSim's scaled model with
  myodyn's placed markers, which is myodyn's scaled model), RMS over the markers with an IK
  weight, as OpenSim's `marker_error_RMS`; also OpenSim's own solution re-evaluated the same
  way (checks the evaluator), and in how many frames myodyn's weighted cost is lower;
* wall times: OpenSim's ScaleTool and IK in this process, myodyn's whole process.

Usage (from the repository root):
    /work/main/.venv-tools/bin/python bench/opensim/scale_ik.py --binary target/release/myodyn
    (cases: rajagopal gait2354, default both; --frames N limits the IK to N frames)
"""
import argparse, json, math, os, shutil, subprocess, sys, tempfile, time
import opensim as osim

ap = argparse.ArgumentParser()
ap.add_argument("--binary", default="target/release/myodyn")
ap.add_argument("--data", default="../shared/data/opensim-models")
ap.add_argument("--frames", type=int, default=0, help="IK on the first N frames only (0: the setup's whole range)")
ap.add_argument("cases", nargs="*", default=["rajagopal", "gait2354"])
a = ap.parse_args()
binary, data = os.path.abspath(a.binary), os.path.abspath(a.data)
DEG = 180 / math.pi


class quiet:
    """OpenSim's console log (fd 1) to a file while its tools run."""

    def __init__(self, path):
        self.path = path

    def __enter__(self):
        sys.stdout.flush()
        self.saved, self.f = os.dup(1), open(self.path, "a")
        os.dup2(self.f.fileno(), 1)

    def __exit__(self, *exc):
        sys.stdout.flush()
        os.dup2(self.saved, 1)
        os.close(self.saved)
        self.f.close()


def table(path):
    t = osim.TimeSeriesTable(path)
    return list(t.getColumnLabels()), list(t.getIndependentColumn()), [list(t.getRowAtIndex(i).to_numpy()) for i in range(t.getNumRows())]


def csv(path):
    lines = open(path).read().strip().split("\n")
    return lines[0].split(","), [l.split(",") for l in lines[1:]]


def case_paths(case, work):
    if case == "rajagopal":
        src = f"{data}/Pipelines/Rajagopal"
        for d in ["Scale", "IK"]:
            shutil.copytree(f"{src}/{d}", f"{work}/{d}")
        os.makedirs(f"{work}/ExpData")
        for f in ["static_walk_1.trc", "motion_capture_walk.trc"]:
            shutil.copy(f"{src}/ExpData/{f}", f"{work}/ExpData/{f}")
        generic = f"{work}/generic_unscaled.osim"
        shutil.copy(f"{data}/Models/Rajagopal/Rajagopal2016.osim", generic)
        return dict(setup=f"{work}/Scale/scale_setup_walk_scaleOnly.xml", scaled=f"{work}/Scale/subject_scaled_walk.osim",
                    static_mot=f"{work}/Scale/scale_output_walk.mot", ik=f"{work}/IK/ik_setup_walk.xml", ik_dir=f"{work}/IK",
                    trc=f"{work}/ExpData/motion_capture_walk.trc", generic=generic)
    shutil.copytree(f"{data}/Pipelines/Gait2354_Simbody", f"{work}/p")
    generic = f"{work}/p/gait2354_simbody.osim"
    shutil.copy(f"{data}/Models/Gait2354_Simbody/gait2354_simbody.osim", generic)
    return dict(setup=f"{work}/p/subject01_Setup_Scale.xml", scaled=f"{work}/p/subject01_simbody.osim",
                static_mot=f"{work}/p/subject01_static_output.mot", ik=f"{work}/p/subject01_Setup_IK.xml", ik_dir=f"{work}/p",
                trc=f"{work}/p/subject01_walk1.trc", generic=generic)


def marker_targets(trc_path):
    """time list and {marker: [[x, y, z] m or None per frame]} of a .trc."""
    t = osim.TimeSeriesTableVec3(trc_path)
    k = 0.001 if t.getTableMetaDataAsString("Units").strip().lower() == "mm" else 1.0
    out = {}
    for name in t.getColumnLabels():
        col = t.getDependentColumn(name)
        vals = []
        for i in range(t.getNumRows()):
            v = col[i]
            x = [v[0] * k, v[1] * k, v[2] * k]
            vals.append(None if any(math.isnan(c) for c in x) else x)
        out[name] = vals
    return list(t.getIndependentColumn()), out


def evaluate(model, state, weights, q_frames, trc_time, targets):
    """Per frame: (OpenSim-style RMS over markers with weight > 0 present in the frame, Σ w e²)."""
    coords = {c.getName(): c for c in model.getCoordinateSet()}
    markers = [(n, model.getMarkerSet().get(n), w) for n, w in weights.items() if model.getMarkerSet().contains(n) and n in targets]
    res = []
    for t, q in q_frames:
        fi = min(range(len(trc_time)), key=lambda i: abs(trc_time[i] - t))
        for name, v in q.items():
            c = coords[name]
            if not c.getLocked(state):
                c.setValue(state, v, False)
        model.realizePosition(state)
        se, cost, n = 0.0, 0.0, 0
        for name, mk, w in markers:
            x = targets[name][fi]
            if x is None:
                continue
            g = mk.getLocationInGround(state)
            e2 = sum((g[i] - x[i]) ** 2 for i in range(3))
            se, cost, n = se + e2, cost + w * e2, n + 1
        res.append((math.sqrt(se / n), cost))
    return res


def ik_diffs(m, labels, irows, deg, ik_csv, rot):
    """Largest |Δq| of myodyn's ik.csv vs OpenSim's IK rows: (all rot deg, all trans m, legs rot, legs trans), q per frame."""
    h, rows = csv(ik_csv)
    col = {n: i for i, n in enumerate(h)}
    assert len(rows) == len(irows), (len(rows), len(irows))
    q_os, q_my = [{} for _ in rows], [{} for _ in rows]
    ik_r, ik_t, legs_r, legs_t = [], [], [], []
    for k, name in enumerate(labels):
        c = m.getCoordinateSet().get(name)
        conv = math.pi / 180 if (deg and c.getMotionType() == 1) else 1.0
        for f in range(len(rows)):
            q_os[f][name] = irows[f][k] * conv
            q_my[f][name] = float(rows[f][col[name]])
        d = max((abs(q_my[f][name] - q_os[f][name]), f) for f in range(len(rows)))
        leg = name.split("_")[0] in ("pelvis", "hip", "knee", "ankle", "subtalar", "mtp")
        if rot[name]:
            ik_r.append((d[0] * DEG, f"{name} frame {d[1]}"))
            if leg:
                legs_r.append((d[0] * DEG, name))
        else:
            ik_t.append((d[0], f"{name} frame {d[1]}"))
            if leg:
                legs_t.append((d[0], name))
    return (ik_r, ik_t, legs_r, legs_t), q_os, q_my, rows


def run_case(case):
    work = tempfile.mkdtemp(prefix=f"bench_scale_{case}_")
    P = case_paths(case, work)
    os.chdir(work)
    log = f"{work}/scale.log"
    osim.Logger.addFileSink(log)
    t0 = time.perf_counter()
    with quiet(f"{work}/console.log"):
        assert osim.ScaleTool(P["setup"]).run()
    t_scale = time.perf_counter() - t0
    osim.Logger.removeFileSink()
    factors, cur = {}, None
    for l in open(log):
        if "Measurement '" in l:
            cur = l.split("Measurement '")[1].split("'")[0]
        elif "overall scale factor = " in l and cur:
            factors[cur] = float(l.split("= ")[-1])
    ik = osim.InverseKinematicsTool(P["ik"])
    ik.set_model_file(P["scaled"])
    os.makedirs(f"{work}/ik_out", exist_ok=True)
    ik.setResultsDir(f"{work}/ik_out")
    ik.setOutputMotionFileName(f"{work}/ik_out/ik.mot")
    trc_time, targets = marker_targets(P["trc"])
    t_start = max(ik.getStartTime(), trc_time[0])
    i0 = next(i for i, t in enumerate(trc_time) if t >= t_start - 1e-9)
    t_end = min(ik.getEndTime(), trc_time[-1])
    if a.frames:
        t_end = min(t_end, trc_time[i0 + a.frames - 1])
    ik.setStartTime(t_start)
    ik.setEndTime(t_end)
    weights = {}
    ts = ik.getIKTaskSet()
    for i in range(ts.getSize()):
        task = ts.get(i)
        if task.getConcreteClassName() == "IKMarkerTask" and task.getApply() and task.getWeight() > 0:
            weights[task.getName()] = task.getWeight()
    os.chdir(P["ik_dir"])
    t0 = time.perf_counter()
    with quiet(f"{work}/console.log"):
        assert ik.run()
    t_ik = time.perf_counter() - t0
    # myodyn: one run from the generic model (the setup's own model_file is not read).
    study = f"{work}/study.toml"
    with open(study, "w") as f:
        f.write(f'[model]\nosim = "{P["generic"]}"\n[scale]\nsetup = "{P["setup"]}"\n'
                f'[markers]\nfile = "{P["trc"]}"\nik_tasks = "{P["ik"]}"\n[time]\nstart = {t_start}\nend = {t_end}\n')
    t0 = time.perf_counter()
    r = subprocess.run([binary, "run", study, "--out", f"{work}/my"], capture_output=True, text=True)
    t_my = time.perf_counter() - t0
    if r.returncode != 0:
        print(case, "myodyn failed:", r.stderr[-2000:])
        return
    summ = json.load(open(f"{work}/my/summary.json"))
    worst = lambda pairs: max(pairs, key=lambda p: p[0]) if pairs else (float("nan"), "")
    # Scale factors (every measurement OpenSim computed).
    mine = {m["name"]: m["factor"] for m in summ["scale"]["measurements"]}
    assert set(mine) == set(factors), (sorted(mine), sorted(factors))
    d_fac = worst([(abs(mine[k] - v) / abs(v), k) for k, v in factors.items()])
    # Bodies and muscles of OpenSim's scaled model.
    with quiet(f"{work}/console.log"):
        m = osim.Model(P["scaled"])
        s = m.initSystem()
        m2 = osim.Model(P["scaled"])
    _, rows = csv(f"{work}/my/scaled_bodies.csv")
    mb = {r[0]: [float(x) for x in r[1:]] for r in rows}
    d_mass = worst([(abs(mb[b.getName()][0] - b.getMass()) / b.getMass(), b.getName()) for b in m.getBodySet()])
    d_in = []
    for b in m.getBodySet():
        I = b.getInertia()
        mo, pr = I.getMoments(), I.getProducts()
        ref = [mo[0], mo[1], mo[2], pr[0], pr[1], pr[2]]
        sc = max(abs(x) for x in ref[:3])
        d_in += [(abs(x - y) / sc, b.getName()) for x, y in zip(mb[b.getName()][4:], ref)]
    d_in = worst(d_in)
    _, rows = csv(f"{work}/my/scaled_muscles.csv")
    mm = {r[0]: (float(r[1]), float(r[2])) for r in rows}
    mus = [m.getMuscles().get(i) for i in range(m.getMuscles().getSize())]
    d_lopt = worst([(abs(mm[u.getName()][0] - u.getOptimalFiberLength()) / u.getOptimalFiberLength(), u.getName()) for u in mus])
    d_lts = worst([(abs(mm[u.getName()][1] - u.getTendonSlackLength()) / u.getTendonSlackLength(), u.getName()) for u in mus])
    _, rows = csv(f"{work}/my/scaled_markers.csv")
    mk = {r[0]: [float(x) for x in r[2:5]] for r in rows}
    assert set(mk) == {x.getName() for x in m.getMarkerSet()}, "marker sets differ"
    d_mk = worst([(math.dist(mk[x.getName()], [x.get_location()[i] for i in range(3)]), x.getName()) for x in m.getMarkerSet()])
    mean_mk = sum(math.dist(mk[x.getName()], [x.get_location()[i] for i in range(3)]) for x in m.getMarkerSet()) / m.getMarkerSet().getSize()
    # Static pose (OpenSim's MarkerPlacer output: rad / m).
    labels, _, srows = table(P["static_mot"])
    _, rows = csv(f"{work}/my/static_pose.csv")
    sp = {r[0]: float(r[1]) for r in rows}
    rot = {c.getName(): c.getMotionType() != 2 for c in m.getCoordinateSet()}  # 2 = translational
    st_r, st_t = [], []
    for l, v in zip(labels, srows[0]):
        if l.endswith("/value"):
            n = l.split("/")[-2]
            (st_r if rot[n] else st_t).append((abs(sp[n] - v) * (DEG if rot[n] else 1), n))
    st_r, st_t = worst(st_r), worst(st_t)
    # IK over the trial. OpenSim writes rotational coordinates in degrees, coupled ones
    # (motion type 3) in radians.
    labels, times, irows = table(f"{work}/ik_out/ik.mot")
    deg = osim.Storage(f"{work}/ik_out/ik.mot").isInDegrees()
    (ik_r, ik_t, legs_r, legs_t), q_os, q_my, rows = ik_diffs(m, labels, irows, deg, f"{work}/my/ik.csv", rot)
    # (myodyn stamps frames from the rate, OpenSim with the file's rounded times)
    assert all(abs(float(r[0]) - t) < 1e-3 for r, t in zip(rows, times)), "frame times differ"
    q_os, q_my = list(zip(times, q_os)), list(zip(times, q_my))
    # IK alone: myodyn's IK on OpenSim's scaled model.
    with open(f"{work}/study_ik.toml", "w") as f:
        f.write(f'[model]\nosim = "{P["scaled"]}"\n'
                f'[markers]\nfile = "{P["trc"]}"\nik_tasks = "{P["ik"]}"\n[time]\nstart = {t_start}\nend = {t_end}\n')
    r2 = subprocess.run([binary, "run", f"{work}/study_ik.toml", "--out", f"{work}/my_ik"], capture_output=True, text=True)
    assert r2.returncode == 0, r2.stderr[-2000:]
    (a_r, a_t, a_lr, a_lt), _, q_alone, _ = ik_diffs(m, labels, irows, deg, f"{work}/my_ik/ik.csv", rot)
    q_alone = list(zip(times, q_alone))
    # Marker errors both ways.
    err_file = [x for x in os.listdir(f"{work}/ik_out") if x.endswith("_ik_marker_errors.sto")]
    el, _, er = table(f"{work}/ik_out/{err_file[0]}")
    os_rms_own = [r[el.index("marker_error_RMS")] for r in er]
    ev_os = evaluate(m, s, weights, q_os, trc_time, targets)
    for x in m2.updMarkerSet():
        x.set_location(osim.Vec3(*mk[x.getName()]))
    s2 = m2.initSystem()
    ev_my = evaluate(m2, s2, weights, q_my, trc_time, targets)
    ev_alone = evaluate(m, s, weights, q_alone, trc_time, targets)
    n = len(rows)
    mean = lambda v: sum(v) / len(v)
    lower = sum(1 for x, y in zip(ev_my, ev_os) if x[1] <= y[1])
    print(f"== {case}: {n} IK frames {t_start:.3f}-{t_end:.3f} s, {len(weights)} weighted markers, {len(factors)} measurements, "
          f"{m.getBodySet().getSize()} bodies, {len(mus)} muscles, {m.getMarkerSet().getSize()} markers")
    print(f"   scale factors (measurements): max rel {d_fac[0]:.1e} ({d_fac[1]})")
    print(f"   body masses: max rel {d_mass[0]:.1e} ({d_mass[1]}); inertias: max rel {d_in[0]:.1e} ({d_in[1]}); "
          f"scaled total {summ['scale']['mass_kg']['scaled']:.6f} kg vs OpenSim {m.getTotalMass(s):.6f}")
    print(f"   muscles: l_opt max rel {d_lopt[0]:.1e} ({d_lopt[1]}), l_ts max rel {d_lts[0]:.1e} ({d_lts[1]})")
    print(f"   placed markers: max {d_mk[0] * 1000:.3f} mm ({d_mk[1]}), mean {mean_mk * 1000:.3f} mm; static pose: max {st_r[0]:.3f} deg ({st_r[1]}), {st_t[0] * 1000:.3f} mm ({st_t[1]})")
    print(f"   IK coordinates: max {worst(ik_r)[0]:.3f} deg ({worst(ik_r)[1]}), {worst(ik_t)[0] * 1000:.3f} mm ({worst(ik_t)[1]}); "
          f"pelvis+legs max {worst(legs_r)[0]:.3f} deg ({worst(legs_r)[1]}), {worst(legs_t)[0] * 1000:.3f} mm")
    print(f"   marker RMS (OpenSim's definition) OpenSim: mean {mean(os_rms_own) * 1000:.3f} mm, max {max(os_rms_own) * 1000:.3f} mm "
          f"(re-evaluated here: mean {mean([e[0] for e in ev_os]) * 1000:.3f} mm); myodyn: mean {mean([e[0] for e in ev_my]) * 1000:.3f} mm, "
          f"max {max(e[0] for e in ev_my) * 1000:.3f} mm; largest per-frame difference {max(abs(x[0] - y[0]) for x, y in zip(ev_my, ev_os)) * 1000:.3f} mm; "
          f"myodyn's weighted cost ≤ OpenSim's in {lower}/{n} frames")
    lower_alone = sum(1 for x, y in zip(ev_alone, ev_os) if x[1] <= y[1] * (1 + 1e-9))
    print(f"   IK alone (myodyn's IK on OpenSim's scaled model): max {worst(a_r)[0]:.3f} deg ({worst(a_r)[1]}), {worst(a_t)[0] * 1000:.3f} mm; "
          f"pelvis+legs max {worst(a_lr)[0]:.3f} deg ({worst(a_lr)[1]}), {worst(a_lt)[0] * 1000:.3f} mm; marker RMS mean {mean([e[0] for e in ev_alone]) * 1000:.3f} mm, "
          f"max {max(e[0] for e in ev_alone) * 1000:.3f} mm; weighted cost ≤ OpenSim's in {lower_alone}/{n} frames "
          f"(worst ratio {max(x[1] / y[1] for x, y in zip(ev_alone, ev_os)):.6f})")
    print(f"   times: OpenSim 4.6 ScaleTool {t_scale:.2f} s + IK {t_ik:.2f} s; myodyn whole process (scale + IK, outputs written) {t_my:.2f} s "
          f"({(t_scale + t_ik) / t_my:.1f}x)")
    warns = [w for w in summ.get("warnings", []) if w.startswith("scale")]
    if warns:
        print("   myodyn scale warnings:", *warns, sep="\n     ")


for c in a.cases:
    run_case(c)
