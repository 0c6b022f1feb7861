//! Forward dynamics (issue 5): energy conservation of passive motion, constraint drift with
//! stabilisation, agreement of the two formulations, and the inverse → forward round trip on an
//! exactly rigid synthetic motion with a free hip (the demo's leg raise, seed 003).

use myodyn_dynamics::forward::{mechanical_energy, simulate, Baumgarte, Drive, ForwardOptions, ForwardResult, Formulation, InitialState, Interpolation, RootJoint, Series};
use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{projection, JointLoads, PointKinematics, SegmentKinematics};
use myodyn_model::builtin::leg3_spec;
use myodyn_model::planar::MassSpec;
use myodyn_model::PlanarModel;
use std::f64::consts::{FRAC_PI_2, PI};

/// The benchmark leg (issue 5): thigh 7.5 kg / 0.42 m, shank 3.5 kg / 0.43 m, foot 1.1 kg /
/// 0.2 m, Dempster COM and gyration fractions.
fn bench_leg() -> PlanarModel {
    let mut spec = leg3_spec();
    for (s, (m, l)) in spec.segments.iter_mut().zip([(7.5, 0.42), (3.5, 0.43), (1.1, 0.2)]) {
        s.mass = MassSpec::Kg(m);
        s.length = Some(l);
    }
    spec.resolve(70.0, &[0.42, 0.43, 0.2]).unwrap()
}

fn release() -> InitialState {
    let th1 = -FRAC_PI_2 + 0.6;
    let th2 = th1 - 0.9;
    InitialState { root_position: [0.1, 0.9], root_velocity: [0.0; 2], theta: vec![th1, th2, th2 + FRAC_PI_2 + 0.1], omega: vec![0.0; 3] }
}

fn passive(f: Formulation, rtol: f64, atol: f64) -> ForwardOptions {
    ForwardOptions {
        formulation: f,
        root: RootJoint::Pinned,
        rtol,
        atol,
        output_times: (0..=120).map(|i| i as f64 * 0.01).collect(),
        ..Default::default()
    }
}

fn energy_error(model: &PlanarModel, r: &ForwardResult) -> (f64, f64) {
    let e: Vec<(f64, f64)> = r.points.iter().zip(&r.velocities).map(|(p, v)| mechanical_energy(model, p, v)).collect();
    let e0 = e[0].0 + e[0].1;
    let kmax = e.iter().map(|x| x.0).fold(0.0, f64::max);
    (e.iter().map(|x| (x.0 + x.1 - e0).abs()).fold(0.0, f64::max), kmax)
}

#[test]
fn passive_motion_conserves_energy_to_the_tolerance() {
    let model = bench_leg();
    for f in [Formulation::Projection, Formulation::Natural] {
        let mut errs = Vec::new();
        for tol in [1e-6, 1e-8, 1e-10] {
            let r = simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &passive(f, tol, tol)).unwrap();
            let (de, kmax) = energy_error(&model, &r);
            println!("{}: rtol = atol = {tol:e}: max |E − E0| = {de:.3e} J (peak kinetic {kmax:.3} J), {} steps, {} rhs", f.name(), r.stats.accepted_steps, r.stats.rhs_evaluations);
            assert!(kmax > 1.0, "the leg must swing: peak kinetic energy {kmax} J");
            errs.push(de / kmax);
        }
        // relative energy error at the tolerance's level, and it shrinks with the tolerance
        assert!(errs[0] < 1e-4 && errs[1] < 1e-6 && errs[2] < 1e-8, "{}: {errs:?}", f.name());
        assert!(errs[2] < errs[0] * 1e-2, "{}: energy error does not follow the tolerance: {errs:?}", f.name());
    }
}

#[test]
fn constraint_drift_with_stabilisation() {
    let model = bench_leg();
    let run = |baumgarte: Option<Baumgarte>, project: bool| {
        let mut o = passive(Formulation::Natural, 1e-6, 1e-6);
        o.baumgarte = baumgarte;
        o.project = project;
        simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &o).unwrap()
    };
    let none = run(None, false);
    let baum = run(Some(Baumgarte::default()), false);
    let both = run(Some(Baumgarte::default()), true);
    let proj = run(None, true);
    for (name, r) in [("none", &none), ("Baumgarte", &baum), ("projection", &proj), ("Baumgarte + projection", &both)] {
        println!(
            "natural, rtol = atol = 1e-6, stabilisation {name}: max violation {:.2e} m (per step before projection {:.2e} m), {} steps",
            r.max_constraint_violation, r.max_violation_before_projection, r.stats.accepted_steps
        );
    }
    assert!(both.max_constraint_violation < 1e-9, "{}", both.max_constraint_violation);
    assert!(proj.max_constraint_violation < 1e-9, "{}", proj.max_constraint_violation);
    assert!(both.violation.iter().all(|v| *v < 1e-9));
    // without stabilisation the violation grows; Baumgarte keeps it bounded below that
    assert!(none.max_constraint_violation > 1e-9, "unstabilised drift {} is implausibly small", none.max_constraint_violation);
    assert!(baum.max_constraint_violation < none.max_constraint_violation, "{} vs {}", baum.max_constraint_violation, none.max_constraint_violation);
}

fn max_point_diff(a: &ForwardResult, b: &ForwardResult) -> f64 {
    assert_eq!(a.time, b.time);
    a.points.iter().zip(&b.points).flat_map(|(p, q)| p.iter().zip(q).map(|(x, y)| (x[0] - y[0]).hypot(x[1] - y[1]))).fold(0.0, f64::max)
}

#[test]
fn formulations_agree_on_passive_motion() {
    let model = bench_leg();
    for tol in [1e-6, 1e-9] {
        let a = simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &passive(Formulation::Natural, tol, tol)).unwrap();
        let b = simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &passive(Formulation::Projection, tol, tol)).unwrap();
        let d = max_point_diff(&a, &b);
        println!("passive, rtol = atol = {tol:e}: max |natural − projection| landmark distance {d:.2e} m");
        assert!(d < 1e3 * tol, "{d}");
    }
    // RODAS4 (stiff option) on the same problem agrees too
    let mut o = passive(Formulation::Projection, 1e-8, 1e-8);
    let a = simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &o).unwrap();
    o.integrator = myodyn_dynamics::forward::Integrator::Rodas4;
    let b = simulate(&model, &Drive::default(), &release(), 0.0, 1.2, &o).unwrap();
    let d = max_point_diff(&a, &b);
    println!("RODAS4 vs DOPRI5 at 1e-8: {d:.2e} m, {} vs {} steps", b.stats.accepted_steps, a.stats.accepted_steps);
    assert!(d < 1e-5, "{d}");
}

// ---- the synthetic round trip (same motion as `myodyn demo`) ----

const DURATION: f64 = 1.2;

fn leg_raise(t: f64) -> RigidState {
    let w = 2.0 * PI / DURATION;
    let s = 0.5 * (1.0 - (w * t).cos());
    let sd = 0.5 * w * (w * t).sin();
    let sdd = 0.5 * w * w * (w * t).cos();
    let (f, fd, fdd) = (0.2 * (w * t).sin(), 0.2 * w * (w * t).cos(), -0.2 * w * w * (w * t).sin());
    let th1 = [-PI / 2.0 + 1.1 * s, 1.1 * sd, 1.1 * sdd];
    let th2 = [th1[0] - 0.15 - 1.0 * s, th1[1] - sd, th1[2] - sdd];
    let th3 = [th2[0] + PI / 2.0 + f, th2[1] + fd, th2[2] + fdd];
    RigidState {
        root: [[0.02 * s, 0.90 + 0.01 * s], [0.02 * sd, 0.01 * sd], [0.02 * sdd, 0.01 * sdd]],
        theta: vec![th1[0], th2[0], th3[0]],
        omega: vec![th1[1], th2[1], th3[1]],
        alpha: vec![th1[2], th2[2], th3[2]],
    }
}

/// Exact inverse dynamics at 100 Hz → drive (torques + hip reaction on the free hip).
fn round_trip_drive(model: &PlanarModel) -> (Vec<f64>, Drive) {
    let time: Vec<f64> = (0..=120).map(|i| i as f64 / 100.0).collect();
    let mut data = projection::ProjectionData::new(model);
    let mut pk = PointKinematics::zeros(model.points.len());
    let mut sk = SegmentKinematics::zeros(model.n_segments());
    let mut tau = vec![Vec::new(); 3];
    let mut hip = vec![Vec::new(); 2];
    for &t in &time {
        point_kinematics(model, &leg_raise(t), &mut pk);
        sk.fill_from_points(model, &pk);
        let mut l = JointLoads::zeros(3);
        projection::inverse_dynamics(model, &mut data, &sk, &[], &mut l).unwrap();
        for i in 0..3 {
            tau[i].push(l.torque[i]);
        }
        hip[0].push(l.reaction[0][0]);
        hip[1].push(l.reaction[0][1]);
    }
    let drive = Drive {
        torque: Some(Series::new(&time, &tau, Interpolation::Cubic, "torque").unwrap()),
        root_force: Some(Series::new(&time, &hip, Interpolation::Cubic, "hip reaction").unwrap()),
        point_load: None,
    };
    (time, drive)
}

fn exact_init(model: &PlanarModel) -> InitialState {
    let s = leg_raise(0.0);
    let _ = model;
    InitialState { root_position: s.root[0], root_velocity: s.root[1], theta: s.theta, omega: s.omega }
}

#[test]
fn round_trip_on_the_synthetic_leg_raise_with_a_free_hip() {
    let model = leg3_spec().resolve(70.0, &[0.44, 0.44, 0.15]).unwrap();
    let (time, drive) = round_trip_drive(&model);
    let mut pk = PointKinematics::zeros(4);
    point_kinematics(&model, &leg_raise(DURATION), &mut pk);
    let mut results = Vec::new();
    for f in [Formulation::Natural, Formulation::Projection] {
        let o = ForwardOptions { formulation: f, root: RootJoint::Free, rtol: 1e-8, atol: 1e-10, output_times: time.clone(), ..Default::default() };
        let r = simulate(&model, &drive, &exact_init(&model), 0.0, DURATION, &o).unwrap();
        let last = r.points.last().unwrap();
        let drift: Vec<f64> = (0..4).map(|k| (last[k][0] - pk.r[k][0]).hypot(last[k][1] - pk.r[k][1])).collect();
        let mut max_drift: f64 = 0.0;
        for (fr, t) in time.iter().enumerate() {
            let mut q = PointKinematics::zeros(4);
            point_kinematics(&model, &leg_raise(*t), &mut q);
            for k in 0..4 {
                max_drift = max_drift.max((r.points[fr][k][0] - q.r[k][0]).hypot(r.points[fr][k][1] - q.r[k][1]));
            }
        }
        println!(
            "{}: final drift hip {:.2e} knee {:.2e} ankle {:.2e} toe {:.2e} m; max over the motion {max_drift:.2e} m; {} steps, {} rhs, constraint violation {:.1e} m",
            f.name(),
            drift[0],
            drift[1],
            drift[2],
            drift[3],
            r.stats.accepted_steps,
            r.stats.rhs_evaluations,
            r.max_constraint_violation
        );
        assert!(drift.iter().all(|d| *d <= 1e-4), "{}: final landmark drift {drift:?} m exceeds 0.1 mm", f.name());
        results.push(r);
    }
    let d = max_point_diff(&results[0], &results[1]);
    println!("driven free-hip round trip: max |natural − projection| {d:.2e} m");
    assert!(d < 1e-7, "{d}");
}

#[test]
fn a_wrong_drive_is_detected_not_absorbed() {
    // The round trip is a real test: dropping the hip reaction lets the leg fall freely.
    let model = leg3_spec().resolve(70.0, &[0.44, 0.44, 0.15]).unwrap();
    let (time, mut drive) = round_trip_drive(&model);
    drive.root_force = None;
    let o = ForwardOptions { root: RootJoint::Free, output_times: time, ..Default::default() };
    let r = simulate(&model, &drive, &exact_init(&model), 0.0, DURATION, &o).unwrap();
    let hip_end = r.points.last().unwrap()[0];
    assert!(hip_end[1] < 0.90 - 3.0, "hip should fall ~7 m without its reaction, at {hip_end:?}");
}

#[test]
fn bad_inputs_are_errors() {
    let model = bench_leg();
    let mut init = release();
    init.theta.pop();
    let e = simulate(&model, &Drive::default(), &init, 0.0, 1.0, &ForwardOptions::default()).unwrap_err();
    assert!(e.to_string().contains("2 angles"), "{e}");
    let e = simulate(&model, &Drive::default(), &release(), 1.0, 1.0, &ForwardOptions::default()).unwrap_err();
    assert!(e.to_string().contains("t0 < t_end"), "{e}");
    let o = ForwardOptions { output_times: vec![0.0, 2.0], ..Default::default() };
    let e = simulate(&model, &Drive::default(), &release(), 0.0, 1.0, &o).unwrap_err();
    assert!(e.to_string().contains("outside"), "{e}");
    let d = Drive { torque: Some(Series::new(&[0.0, 1.0], &[vec![0.0, 1.0]], Interpolation::Linear, "t").unwrap()), ..Default::default() };
    let e = simulate(&model, &d, &release(), 0.0, 1.0, &ForwardOptions::default()).unwrap_err();
    assert!(e.to_string().contains("1 channels") && e.to_string().contains("3 segments"), "{e}");
}

#[test]
fn passive_motion_matches_pinocchio() {
    // Golden: tools/golden/forward_pinocchio.py --golden (Pinocchio ABA + SciPy RK45 at 1e-12).
    let text = include_str!("golden/forward_passive_leg3_pinocchio.json");
    let g: serde_json::Value = serde_json::from_str(text).unwrap();
    let init0: Vec<f64> = g["initial_absolute_angles_rad"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let mine = release();
    for i in 0..3 {
        assert!((init0[i] - mine.theta[i]).abs() < 1e-15, "initial angle {i}");
    }
    let samples = g["samples"].as_array().unwrap();
    let times: Vec<f64> = samples.iter().map(|s| s["t"].as_f64().unwrap()).collect();
    let model = bench_leg();
    for f in [Formulation::Projection, Formulation::Natural] {
        let o = ForwardOptions { formulation: f, root: RootJoint::Pinned, rtol: 1e-11, atol: 1e-12, output_times: times.clone(), ..Default::default() };
        let r = simulate(&model, &Drive::default(), &mine, 0.0, 1.2, &o).unwrap();
        let mut worst: f64 = 0.0;
        for (k, s) in samples.iter().enumerate() {
            let p = &r.points[k];
            let v = &r.velocities[k];
            for i in 0..3 {
                let s_ = &model.segments[i];
                let d = [p[s_.dist][0] - p[s_.prox][0], p[s_.dist][1] - p[s_.prox][1]];
                let dd = [v[s_.dist][0] - v[s_.prox][0], v[s_.dist][1] - v[s_.prox][1]];
                let th = d[1].atan2(d[0]);
                let w = (d[0] * dd[1] - d[1] * dd[0]) / (d[0] * d[0] + d[1] * d[1]);
                let gth = s["theta"][i].as_f64().unwrap();
                let gw = s["omega"][i].as_f64().unwrap();
                let dth = (th - gth + PI).rem_euclid(2.0 * PI) - PI;
                worst = worst.max(dth.abs()).max((w - gw).abs() / 10.0);
            }
        }
        println!("{} vs Pinocchio: max angle error {worst:.2e} rad (rate error / 10 s⁻¹ included)", f.name());
        assert!(worst < 1e-7, "{}: {worst}", f.name());
    }
}
