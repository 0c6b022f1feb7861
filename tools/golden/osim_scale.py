#!/usr/bin/env python3
"""Golden files for myodyn-osim's scaling (crates/osim/src/scale.rs): OpenSim's ScaleTool on the
two pipelines of ../shared/data/opensim-models, then its InverseKinematicsTool on the first
frames of each walking trial with the scaled model.

Cases (run on copies in a temporary directory; nothing is written into the data folder):
* rajagopal: Pipelines/Rajagopal/Scale/scale_setup_walk_scaleOnly.xml (mass 85.0668 kg,
  static_walk_1.trc, 0-0.3 s) with the generic Models/Rajagopal/Rajagopal2016.osim copied to
  the setup's `../generic_unscaled.osim`; IK: IK/ik_setup_walk.xml on motion_capture_walk.trc,
  time range cut to the first IK_FRAMES frames.
* gait2354: Pipelines/Gait2354_Simbody/subject01_Setup_Scale.xml with
  Models/Gait2354_Simbody/gait2354_simbody.osim; IK: subject01_Setup_IK.xml on
  subject01_walk1.trc, first IK_FRAMES frames of its time range.

Writes <outdir>/osim_scale_<case>.json: applied scale factors per body, body mass / mass
centre / inertia, joint frame offsets, marker bodies and locations, muscle optimal fibre and
tendon slack lengths, the static pose (MarkerPlacer output motion, rad / m), and the IK
coordinates (rad / m) per frame with OpenSim's marker errors; plus a provenance field (tool,
version, command).

Usage (from the repository root):
    /work/main/.venv-tools/bin/python tools/golden/osim_scale.py ../shared/data/opensim-models \
        crates/osim/tests/golden
"""
import json, os, shutil, sys, tempfile, time
import opensim as osim

IK_FRAMES = 5
data, outdir = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
cases = sys.argv[3:] or ["rajagopal", "gait2354"]


def read_mot(path):
    t = osim.TimeSeriesTable(path)
    labels = list(t.getColumnLabels())
    rows = [list(t.getRowAtIndex(i).to_numpy()) for i in range(t.getNumRows())]
    return labels, list(t.getIndependentColumn()), rows


def describe(model_path):
    m = osim.Model(model_path)
    s = m.initSystem()
    out = {"bodies": {}, "joints": {}, "markers": {}, "muscles": {}, "coordinates": {}}
    for b in m.getBodySet():
        I = b.getInertia()
        mo, pr = I.getMoments(), I.getProducts()
        out["bodies"][b.getName()] = {
            "mass": b.getMass(),
            "com": [b.getMassCenter()[i] for i in range(3)],
            # Ixx Iyy Izz Ixy Ixz Iyz
            "inertia": [mo[0], mo[1], mo[2], pr[0], pr[1], pr[2]],
        }
    for j in m.getJointSet():
        out["joints"][j.getName()] = {
            "parent_translation": [j.getParentFrame().findTransformInBaseFrame().p()[i] for i in range(3)],
            "child_translation": [j.getChildFrame().findTransformInBaseFrame().p()[i] for i in range(3)],
        }
    for mk in m.getMarkerSet():
        out["markers"][mk.getName()] = {
            "body": mk.getParentFrame().findBaseFrame().getName(),
            "location": [mk.get_location()[i] for i in range(3)],
            "fixed": bool(mk.get_fixed()),
        }
    for k in range(m.getMuscles().getSize()):
        mu = m.getMuscles().get(k)
        out["muscles"][mu.getName()] = {
            "optimal_fiber_length": mu.getOptimalFiberLength(),
            "tendon_slack_length": mu.getTendonSlackLength(),
            "length_default_pose": mu.getLength(s),
        }
    for c in m.getCoordinateSet():
        out["coordinates"][c.getName()] = c.getDefaultValue()
    out["total_mass"] = m.getTotalMass(s)
    return out


def run_case(case):
    work = tempfile.mkdtemp(prefix=f"osim_scale_{case}_")
    if case == "rajagopal":
        src = f"{data}/Pipelines/Rajagopal"
        shutil.copytree(f"{src}/Scale", f"{work}/Scale")
        shutil.copytree(f"{src}/IK", f"{work}/IK")
        os.makedirs(f"{work}/ExpData")
        for f in ["static_walk_1.trc", "motion_capture_walk.trc"]:
            shutil.copy(f"{src}/ExpData/{f}", f"{work}/ExpData/{f}")
        shutil.copy(f"{data}/Models/Rajagopal/Rajagopal2016.osim", f"{work}/generic_unscaled.osim")
        setup = f"{work}/Scale/scale_setup_walk_scaleOnly.xml"
        scale_set = f"{work}/Scale/scaleSet_applied_walk.xml"
        scaled = f"{work}/Scale/subject_scaled_walk.osim"
        static_mot = f"{work}/Scale/scale_output_walk.mot"
        ik_setup = f"{work}/IK/ik_setup_walk.xml"
        ik_dir = f"{work}/IK"
    else:
        src = f"{data}/Pipelines/Gait2354_Simbody"
        shutil.copytree(src, f"{work}/p")
        shutil.copy(f"{data}/Models/Gait2354_Simbody/gait2354_simbody.osim", f"{work}/p/gait2354_simbody.osim")
        setup = f"{work}/p/subject01_Setup_Scale.xml"
        scale_set = f"{work}/p/subject01_scaleSet_applied.xml"
        scaled = f"{work}/p/subject01_simbody.osim"
        static_mot = f"{work}/p/subject01_static_output.mot"
        ik_setup = f"{work}/p/subject01_Setup_IK.xml"
        ik_dir = f"{work}/p"
    os.chdir(work)
    log = f"{work}/scale.log"
    osim.Logger.addFileSink(log)
    generic = describe(f"{work}/generic_unscaled.osim" if case == "rajagopal" else f"{work}/p/gait2354_simbody.osim")
    t0 = time.perf_counter()
    tool = osim.ScaleTool(setup)
    ok = tool.run()
    t_scale = time.perf_counter() - t0
    assert ok, "ScaleTool failed"
    osim.Logger.removeFileSink()
    # The applied ScaleSet file holds 6 digits; the log holds each measurement's factor and
    # pair lengths at full precision (fmt's shortest round trip).
    measurements, cur = {}, None
    for l in open(log):
        if "Measurement '" in l:
            cur = l.split("Measurement '")[1].split("'")[0]
            measurements[cur] = {"pairs": []}
        elif "overall scale factor = " in l and cur:
            measurements[cur]["factor"] = float(l.split("= ")[-1])
        elif "): model = " in l and cur:
            names = l.split("(")[1].split(")")[0].split(", ")
            mod = float(l.split("model = ")[1].split(",")[0])
            exp = float(l.split("experimental = ")[1])
            measurements[cur]["pairs"].append([names[0], names[1], mod, exp])
    ss = osim.ScaleSet(scale_set)
    factors = {}
    for i in range(ss.getSize()):
        sc = ss.get(i)
        v = sc.getScaleFactors()
        factors[sc.getSegmentName()] = [v[0], v[1], v[2]]
    labels, times, rows = read_mot(static_mot)
    static_pose = dict(zip(labels, rows[0]))
    scaled_desc = describe(scaled)

    # IK on the first frames of the walking trial with the scaled model.
    ik = osim.InverseKinematicsTool(ik_setup)
    ik.set_model_file(scaled)
    trc = osim.TimeSeriesTableVec3(os.path.join(ik_dir, ik.get_marker_file()))
    tt = list(trc.getIndependentColumn())
    t_start = max(ik.getStartTime(), tt[0])
    i0 = next(i for i, t in enumerate(tt) if t >= t_start - 1e-9)
    t_end = tt[i0 + IK_FRAMES - 1]
    ik.setStartTime(t_start)
    ik.setEndTime(t_end)
    ik.setResultsDir(f"{work}/ik_out")
    ik.setOutputMotionFileName(f"{work}/ik_out/ik.mot")
    os.makedirs(f"{work}/ik_out", exist_ok=True)
    os.chdir(ik_dir)
    t0 = time.perf_counter()
    ok = ik.run()
    t_ik = time.perf_counter() - t0
    assert ok, "IK failed"
    ik_labels, ik_times, ik_rows = read_mot(f"{work}/ik_out/ik.mot")
    # OpenSim writes degrees for rotational coordinates: convert to rad via the model.
    m = osim.Model(scaled)
    m.initSystem()
    in_deg = osim.Storage(f"{work}/ik_out/ik.mot").isInDegrees()
    q = {}
    for k, name in enumerate(ik_labels):
        c = m.getCoordinateSet().get(name)
        conv = 3.141592653589793 / 180 if (in_deg and c.getMotionType() == 1) else 1.0
        q[name] = [r[k] * conv for r in ik_rows]
    err_file = [f for f in os.listdir(f"{work}/ik_out") if f.endswith("_ik_marker_errors.sto")]
    errors = None
    if err_file:
        el, et, er = read_mot(f"{work}/ik_out/{err_file[0]}")
        errors = {n: [r[k] for r in er] for k, n in enumerate(el)}
    result = {
        "provenance": {
            "tool": f"OpenSim {osim.__version__} (PyPI opensim) ScaleTool + InverseKinematicsTool",
            "command": "/work/main/.venv-tools/bin/python tools/golden/osim_scale.py " + " ".join(sys.argv[1:]),
            "setup": os.path.relpath(setup, work),
            "ik_setup": os.path.relpath(ik_setup, work),
            "ik_window_s": [t_start, t_end],
            "seconds": {"scale": t_scale, "ik": t_ik},
            "date": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
        },
        "scale_factors_6_digits": factors,
        "measurements": measurements,
        "generic": generic,
        "scaled": scaled_desc,
        "static_pose": static_pose,
        "ik": {"time": ik_times, "q": q, "errors": errors},
    }
    os.makedirs(outdir, exist_ok=True)
    with open(f"{outdir}/osim_scale_{case}.json", "w") as f:
        json.dump(result, f, indent=0, sort_keys=True)
    print(case, "scale", round(t_scale, 2), "s, ik", round(t_ik, 2), "s ->", work)


for c in cases:
    run_case(c)
