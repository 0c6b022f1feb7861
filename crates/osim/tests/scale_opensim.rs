//! Scaling (OpenSim ScaleTool) and IK with couplers and locks against OpenSim 4.6 on the two
//! pipelines of ../shared/data/opensim-models. Goldens: tools/golden/osim_scale.py
//! (crates/osim/tests/golden/osim_scale_<case>.json; ScaleTool + the first 5 IK frames).
use myodyn_osim::scale::{scale_model, ScaleSetup};
use myodyn_osim::{run_ik, Dynamics, IkOptions, IkTasks, MotionType, OsimModel};
use serde_json::Value;
use std::path::PathBuf;

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/opensim-models/")).join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

fn golden(case: &str) -> Value {
    let p = format!("{}/tests/golden/osim_scale_{case}.json", env!("CARGO_MANIFEST_DIR"));
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

fn v3(v: &Value) -> [f64; 3] {
    let a = v.as_array().unwrap();
    [a[0].as_f64().unwrap(), a[1].as_f64().unwrap(), a[2].as_f64().unwrap()]
}

/// Worst relative difference `|a − b| / max(|b|, floor)` tracked with its label.
#[derive(Default)]
struct Worst(f64, String);
impl Worst {
    fn add(&mut self, a: f64, b: f64, floor: f64, what: impl FnOnce() -> String) {
        let d = (a - b).abs() / b.abs().max(floor);
        assert!(d.is_finite(), "{}: {a} vs {b}", what());
        if d > self.0 {
            self.0 = d;
            self.1 = what();
        }
    }
}

struct Case {
    /// Scaled, markers placed.
    model: OsimModel,
    /// Scaled, markers not yet placed.
    pre: OsimModel,
    res: myodyn_osim::ScaleResult,
    setup: ScaleSetup,
    statics: myodyn_mocap::MarkerSet,
    g: Value,
}

fn run_case(case: &str, model: &str, setup: &str) -> Option<Case> {
    let (mp, sp) = (shared(model)?, shared(setup)?);
    let mut m = OsimModel::from_file(&mp).unwrap();
    let s = ScaleSetup::from_file(&sp).unwrap();
    let st = myodyn_mocap::trc::read(s.marker_file.as_ref().unwrap()).unwrap();
    let mut pre = m.clone();
    let res = scale_model(&mut m, &s, Some(&st)).unwrap();
    let mut s2 = s.clone();
    s2.placer = None;
    scale_model(&mut pre, &s2, Some(&st)).unwrap();
    Some(Case { model: m, pre, res, setup: s, statics: st, g: golden(case) })
}

/// Scale factors, masses, inertias, frames, muscles: all of OpenSim's scaling arithmetic.
fn check_scaling(c: &Case, tol: f64) {
    let g = &c.g;
    // Measurement factors (full precision from OpenSim's log) and pair lengths.
    let mut w = Worst::default();
    let gm = g["measurements"].as_object().unwrap();
    assert_eq!(gm.len(), c.res.factors.measurements.len());
    for r in &c.res.factors.measurements {
        let o = &gm[&r.name];
        w.add(r.factor, o["factor"].as_f64().unwrap(), 1e-300, || format!("measurement {}", r.name));
        for (k, p) in r.pairs.iter().enumerate() {
            let gp = &o["pairs"][k];
            w.add(p.2, gp[2].as_f64().unwrap(), 1e-300, || format!("{} model length", r.name));
            w.add(p.3, gp[3].as_f64().unwrap(), 1e-300, || format!("{} experimental length", r.name));
        }
    }
    println!("measurements: worst relative {:.2e} ({})", w.0, w.1);
    assert!(w.0 < 1e-12, "measurement factors: {:.3e} at {}", w.0, w.1);
    // Body factors against the applied ScaleSet file (6 significant digits).
    for (name, f) in g["scale_factors_6_digits"].as_object().unwrap() {
        let Some(b) = c.model.body_index(name) else { continue };
        let f = v3(f);
        for k in 0..3 {
            let mine = c.res.factors.factors[b][k];
            assert!((mine - f[k]).abs() <= 5e-6 * f[k].abs(), "{name} axis {k}: {mine} vs {}", f[k]);
        }
    }
    // Scaled model.
    let sm = &g["scaled"];
    let mut w = Worst::default();
    for (name, b) in sm["bodies"].as_object().unwrap() {
        let bi = c.model.body_index(name).unwrap();
        let body = &c.model.bodies[bi];
        w.add(body.mass, b["mass"].as_f64().unwrap(), 1e-300, || format!("{name} mass"));
        let com = v3(&b["com"]);
        for k in 0..3 {
            w.add(body.com[k], com[k], 1e-3, || format!("{name} com {k}"));
        }
        let i = b["inertia"].as_array().unwrap();
        let scale = i[0].as_f64().unwrap().abs().max(i[1].as_f64().unwrap().abs()).max(i[2].as_f64().unwrap().abs());
        for (k, (r, cc)) in [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)].into_iter().enumerate() {
            w.add(body.inertia[(r, cc)], i[k].as_f64().unwrap(), scale, || format!("{name} inertia {k}"));
        }
    }
    println!("bodies: worst relative {:.2e} ({})", w.0, w.1);
    assert!(w.0 < tol, "bodies: {:.3e} at {}", w.0, w.1);
    let total = sm["total_mass"].as_f64().unwrap();
    assert!((c.model.total_mass() - total).abs() < 1e-9 * total);
    let mut w = Worst::default();
    for (name, j) in sm["joints"].as_object().unwrap() {
        let jt = c.model.joints.iter().find(|x| &x.name == name).unwrap();
        let (p, ch) = (v3(&j["parent_translation"]), v3(&j["child_translation"]));
        for k in 0..3 {
            w.add(jt.parent_frame.p[k], p[k], 1e-2, || format!("{name} parent {k}"));
            w.add(jt.child_frame.p[k], ch[k], 1e-2, || format!("{name} child {k}"));
        }
    }
    println!("joint frames: worst {:.2e} ({})", w.0, w.1);
    assert!(w.0 < tol, "joint frames: {:.3e} at {}", w.0, w.1);
    let mut w = Worst::default();
    for (name, mu) in sm["muscles"].as_object().unwrap() {
        let m = c.model.muscles.iter().find(|x| &x.name == name).unwrap();
        w.add(m.optimal_fiber_length, mu["optimal_fiber_length"].as_f64().unwrap(), 1e-300, || format!("{name} l_opt"));
        w.add(m.tendon_slack_length, mu["tendon_slack_length"].as_f64().unwrap(), 1e-300, || format!("{name} l_ts"));
    }
    println!("muscles: worst relative {:.2e} ({})", w.0, w.1);
    assert!(w.0 < tol, "muscles: {:.3e} at {}", w.0, w.1);
}

/// Weighted IK cost `Σ w‖x_exp − x(q)‖² + Σ w_c (q_c − v_c)²` of `model` at `q` on frame 0.
fn ik_cost(model: &OsimModel, target: &myodyn_mocap::MarkerSet, tasks: &IkTasks, q: &[f64]) -> f64 {
    let z = vec![0.0; q.len()];
    let mut d = Dynamics::new(model);
    d.kinematics(q, &z, &z);
    let mut c = 0.0;
    for t in &tasks.markers {
        let (Some(mi), Some(fi)) = (model.markers.iter().position(|x| x.name == t.marker), target.index_of(&t.marker)) else { continue };
        let (e, x) = (target.positions[fi][0], d.marker_position(mi));
        if e.iter().all(|v| v.is_finite()) {
            c += t.weight * (0..3).map(|a| (e[a] - x[a]).powi(2)).sum::<f64>();
        }
    }
    for t in &tasks.coordinates {
        c += t.weight * (q[model.coordinate_index(&t.coordinate).unwrap()] - t.value).powi(2);
    }
    c
}

/// OpenSim's static pose (MarkerPlacer output motion: state paths, rad / m, 8 decimals).
fn opensim_static_pose(c: &Case) -> Vec<f64> {
    let mut q = c.model.default_q();
    let mut n = 0;
    for (path, v) in c.g["static_pose"].as_object().unwrap() {
        let Some(name) = path.strip_suffix("/value").and_then(|p| p.rsplit('/').next()) else { continue };
        q[c.model.coordinate_index(name).unwrap()] = v.as_f64().unwrap();
        n += 1;
    }
    assert_eq!(n, c.model.coordinates.len());
    q
}

/// Marker placement. Returns (|Δq| worst vs OpenSim's static pose, our cost, OpenSim's cost,
/// worst marker difference when markers are moved at OpenSim's pose).
fn check_placement(c: &Case) -> (f64, f64, f64, f64) {
    let g = &c.g;
    let pl = c.res.placement.as_ref().unwrap();
    let qos = opensim_static_pose(c);
    let mut dq = (0.0, String::new());
    for (ci, co) in c.model.coordinates.iter().enumerate() {
        let d = (pl.q[ci] - qos[ci]).abs();
        if d > dq.0 {
            dq = (d, co.name.clone());
        }
    }
    // The markers OpenSim keeps (those of the static file), their bodies and fixed flags.
    let gmk = g["scaled"]["markers"].as_object().unwrap();
    assert_eq!(gmk.len(), c.model.markers.len(), "marker count after deleting unused ones");
    for m in &c.model.markers {
        let o = &gmk[&m.name];
        assert_eq!(o["body"].as_str().unwrap(), c.model.bodies[m.body].name, "{}", m.name);
        assert_eq!(o["fixed"].as_bool().unwrap(), m.fixed, "{}", m.name);
    }
    // Same objective at both poses (markers before placement).
    let pla = c.setup.placer.as_ref().unwrap();
    let range = pla.time_range.or(c.setup.time_range).unwrap();
    let (target, move_target, _) = myodyn_osim::scale::static_targets(&c.statics, range).unwrap();
    let (xml, file) = pla.tasks_xml.clone().unwrap();
    let tasks = IkTasks::from_str_named(&xml, &file, &c.pre).unwrap();
    let (mine, theirs) = (ik_cost(&c.pre, &target, &tasks, &pl.q), ik_cost(&c.pre, &target, &tasks, &qos));
    // Moving the markers at OpenSim's pose reproduces OpenSim's placed markers.
    let mut at_os = c.pre.clone();
    at_os.markers.retain(|m| c.statics.index_of(&m.name).is_some());
    myodyn_osim::scale::move_markers(&mut at_os, &c.statics.labels, &move_target, &qos);
    let mut dm = (0.0, String::new());
    for m in &at_os.markers {
        let l = v3(&gmk[&m.name]["location"]);
        let d = (0..3).map(|k| (m.location[k] - l[k]).powi(2)).sum::<f64>().sqrt();
        if d > dm.0 {
            dm = (d, m.name.clone());
        }
    }
    println!(
        "static pose: worst |Δq| {:.2e} ({}); cost here {mine:.8e}, at OpenSim's pose {theirs:.8e} ({} iterations); markers moved at OpenSim's pose: worst {:.2e} m ({})",
        dq.0, dq.1, pl.iterations, dm.0, dm.1
    );
    (dq.0, mine, theirs, dm.0)
}

/// IK of the walking trial's first frames with the model scaled by this crate vs OpenSim's
/// IK with OpenSim's scaled model.
fn check_ik(c: &Case, setup: &str) -> f64 {
    let g = &c.g;
    let sp = shared(setup).unwrap();
    // OpenSim's scaled model = this crate's scaling (equal to ~1e-15) with OpenSim's placed
    // markers: the comparison is then of IK alone.
    let mut model = c.model.clone();
    for m in model.markers.iter_mut() {
        let l = v3(&g["scaled"]["markers"][&m.name]["location"]);
        m.location = nalgebra::Vector3::new(l[0], l[1], l[2]);
    }
    let model = &model;
    let tasks = IkTasks::from_file(&sp, model).unwrap();
    let txt = std::fs::read_to_string(&sp).unwrap();
    let mf = txt.split("<marker_file>").nth(1).unwrap().split("</marker_file>").next().unwrap().trim();
    let trc = myodyn_mocap::trc::read(&sp.parent().unwrap().join(mf)).unwrap();
    let t = g["ik"]["time"].as_array().unwrap();
    let (t0, t1) = (t[0].as_f64().unwrap(), t[t.len() - 1].as_f64().unwrap());
    let ik = run_ik(model, &trc, &tasks, &IkOptions { time_range: Some([t0, t1]), ..Default::default() }).unwrap();
    assert_eq!(ik.time.len(), t.len());
    let mut worst = (0.0, String::new());
    let mut legs: f64 = 0.0;
    for (name, v) in g["ik"]["q"].as_object().unwrap() {
        let ci = model.coordinate_index(name).unwrap();
        for (f, x) in v.as_array().unwrap().iter().enumerate() {
            let d = (ik.q[ci][f] - x.as_f64().unwrap()).abs();
            if ["pelvis", "hip", "knee", "ankle"].iter().any(|p| name.starts_with(p)) {
                legs = legs.max(d);
            }
            if d > worst.0 {
                worst = (d, format!("{name} frame {f}"));
            }
        }
    }
    // Same objective at both solutions, per frame.
    let mut worst_ratio: f64 = 0.0;
    for f in 0..ik.time.len() {
        let fi = trc.time.iter().position(|&t| (t - ik.time[f]).abs() < 0.5 / trc.rate_hz).unwrap();
        let one = myodyn_mocap::MarkerSet {
            source: trc.source.clone(),
            rate_hz: trc.rate_hz,
            frame_numbers: vec![trc.frame_numbers[fi]],
            time: vec![trc.time[fi]],
            labels: trc.labels.clone(),
            positions: trc.positions.iter().map(|p| vec![p[fi]]).collect(),
            file_units: trc.file_units.clone(),
        };
        let mine: Vec<f64> = ik.q.iter().map(|c| c[f]).collect();
        let mut theirs = mine.clone();
        for (name, v) in g["ik"]["q"].as_object().unwrap() {
            theirs[model.coordinate_index(name).unwrap()] = v[f].as_f64().unwrap();
        }
        let (cm, ct) = (ik_cost(model, &one, &tasks, &mine), ik_cost(model, &one, &tasks, &theirs));
        worst_ratio = worst_ratio.max(cm / ct);
        if f == 0 {
            println!("IK frame 0 cost here {cm:.10e}, at OpenSim's solution {ct:.10e}");
        }
    }
    println!("IK: worst cost ratio here / OpenSim {worst_ratio:.12}");
    assert!(worst_ratio <= 1.0 + 1e-9, "IK cost above OpenSim's: ratio {worst_ratio}");
    // Couplers hold exactly; locked coordinates stay at their defaults.
    for cp in &model.couplers {
        for f in 0..ik.time.len() {
            let want = cp.eval(ik.q[cp.independent][f]).0;
            assert!((ik.q[cp.dependent][f] - want).abs() < 1e-12, "coupler {}", cp.name);
        }
    }
    for (ci, co) in model.coordinates.iter().enumerate() {
        if co.locked {
            assert!(ik.q[ci].iter().all(|&v| v == co.default_value), "{} locked", co.name);
        }
    }
    println!("IK: worst |Δq| {:.2e} ({}); pelvis and legs {legs:.2e}; RMS marker error frame 0 {:.4e} m", worst.0, worst.1, ik.rms_error[0]);
    legs
}

#[test]
fn rajagopal_scale_and_ik_match_opensim() {
    let Some(c) = run_case(
        "rajagopal",
        "Models/Rajagopal/Rajagopal2016.osim",
        "Pipelines/Rajagopal/Scale/scale_setup_walk_scaleOnly.xml",
    ) else {
        return;
    };
    assert_eq!(c.res.markers_from_set, 65);
    assert!(c.model.couplers.iter().any(|k| c.model.coordinates[k.dependent].motion_type != MotionType::Translational));
    check_scaling(&c, 1e-9);
    let (_dq, mine, theirs, dm) = check_placement(&c);
    assert!(mine <= theirs * (1.0 + 1e-12), "placement pose: cost {mine:e} above OpenSim's {theirs:e}");
    assert!(dm < 1e-6, "markers moved at OpenSim's pose: {dm:e} m from OpenSim's");
    // Cost at or below OpenSim's in every frame is asserted in check_ik; the coordinates the
    // markers barely determine (forearm pronation) settle in another local minimum.
    let dik = check_ik(&c, "Pipelines/Rajagopal/IK/ik_setup_walk.xml");
    println!("pelvis and leg coordinates within {dik:.2e} of OpenSim's");
}

#[test]
fn gait2354_scale_and_ik_match_opensim() {
    let Some(c) = run_case(
        "gait2354",
        "Models/Gait2354_Simbody/gait2354_simbody.osim",
        "Pipelines/Gait2354_Simbody/subject01_Setup_Scale.xml",
    ) else {
        return;
    };
    check_scaling(&c, 1e-9);
    let (_dq, mine, theirs, dm) = check_placement(&c);
    assert!(mine <= theirs * (1.0 + 1e-12), "placement pose: cost {mine:e} above OpenSim's {theirs:e}");
    assert!(dm < 1e-6, "markers moved at OpenSim's pose: {dm:e} m from OpenSim's");
    let dik = check_ik(&c, "Pipelines/Gait2354_Simbody/subject01_Setup_IK.xml");
    println!("pelvis and leg coordinates within {dik:.2e} of OpenSim's");
}

