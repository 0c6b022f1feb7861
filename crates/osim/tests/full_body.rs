//! Full-body OpenSim models: Rajagopal2016 inverse dynamics against OpenSim 4.6 (couplers,
//! knee and patella rotation splines, universal wrists), the coupled-coordinate motion-type
//! and unit rules, locked / coupled coordinates in static optimization, actuator files.
use myodyn_osim::{
    window_frames, ActuatorKind, ActuatorSet, CoordinateTable, Dynamics, IdOptions, JointKind,
    MotionType, OsimModel, Processing, SoOptions, StaticOptimization,
};
use std::path::PathBuf;

fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/")).join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

/// Worst |τ_myodyn − τ_OpenSim| over a golden file of tools/golden/osim_id*.py.
fn worst_against_golden(model: &OsimModel, text: &str) -> f64 {
    let names: Vec<&str> = text
        .lines()
        .find_map(|l| l.strip_prefix("# coordinates (coordinate-set order): "))
        .expect("coordinate line")
        .split_whitespace()
        .collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| model.coordinate_index(n).expect("coordinate in model"))
        .collect();
    let nc = model.coordinates.len();
    assert_eq!(idx.len(), nc);
    let data: Vec<Vec<f64>> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("frame"))
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len() % 4, 0);
    assert!(data.len() >= 16, "at least 4 frames");
    let mut d = Dynamics::new(model);
    let mut tau = vec![0.0; nc];
    let mut worst: f64 = 0.0;
    for f in data.chunks(4) {
        let (mut q, mut u, mut a) = (vec![0.0; nc], vec![0.0; nc], vec![0.0; nc]);
        for (k, &i) in idx.iter().enumerate() {
            q[i] = f[0][k];
            u[i] = f[1][k];
            a[i] = f[2][k];
        }
        d.kinematics(&q, &u, &a);
        d.inverse_dynamics(&[], &mut tau);
        for (k, &i) in idx.iter().enumerate() {
            let diff = (tau[i] - f[3][k]).abs();
            assert!(diff < 1e-6, "{}: myodyn {} OpenSim {}", names[k], tau[i], f[3][k]);
            worst = worst.max(diff);
        }
    }
    worst
}

#[test]
fn rajagopal2016_inverse_dynamics_matches_opensim() {
    let Some(p) = shared("opensim-models/Models/Rajagopal/Rajagopal2016.osim") else { return };
    let m = OsimModel::from_file(&p).unwrap();
    assert_eq!(m.coordinates.len(), 39);
    assert_eq!(m.muscles.len(), 80);
    assert_eq!(m.couplers.len(), 2);
    assert_eq!(m.coordinate_actuators.len(), 17);
    assert_eq!(
        m.joints.iter().filter(|j| j.kind == JointKind::Universal).count(),
        2,
        "radius_hand_r / _l"
    );
    // The patella coordinate drives its joint through splines only: Coupled, `_force`.
    let beta = m.coordinate_index("knee_angle_r_beta").unwrap();
    assert_eq!(m.coordinates[beta].motion_type, MotionType::Coupled);
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    assert_eq!(m.coordinates[knee].motion_type, MotionType::Rotational);
    assert!(m.is_constrained(beta) && !m.is_constrained(knee));
    let worst = worst_against_golden(&m, include_str!("golden/osim_id_rajagopal2016.txt"));
    println!("Rajagopal2016: worst |Δτ| vs OpenSim InverseDynamicsSolver {worst:.3e}");
}

/// A leg with a knee (coordinate `knee`, pure rotation) and a patella whose rotation and
/// translation are splines of its own coordinate `pat` (Coupled), coupled to the knee
/// (`pat = 0.8 knee`); a locked ankle; two Thelen muscles over the knee, one via the patella.
/// Written after Leg6Dof9Musc / Rajagopal's patella; OpenSim 4.6 reads it (knee Rotational,
/// pat Coupled, ankle locked) and tools/golden/osim_so_coupled_locked.py ran its SO.
fn coupled_leg_xml() -> String {
    include_str!("golden/coupled_leg.osim").to_string()
}

#[test]
fn coupled_coordinate_is_read_in_radians_and_labelled_force() {
    let m = OsimModel::from_str_named(&coupled_leg_xml(), "leg.osim").unwrap();
    let pat = m.coordinate_index("pat").unwrap();
    let knee = m.coordinate_index("knee").unwrap();
    assert_eq!(m.coordinates[pat].motion_type, MotionType::Coupled);
    assert_eq!(m.coordinates[knee].motion_type, MotionType::Rotational);
    // An IK file as OpenSim writes it: inDegrees=yes, rotational columns in degrees, the
    // coupled one in radians (SimbodyEngine::scaleRotationalDofColumns converts Rotational
    // coordinates only).
    let n = 40;
    let mut text = format!(
        "ik\nversion=1\nnRows={n}\nnColumns=4\ninDegrees=yes\nendheader\ntime\tknee\tpat\tankle\n"
    );
    for k in 0..n {
        let t = k as f64 * 0.01;
        let kn = 0.6 + 0.4 * (3.0 * t).sin();
        text += &format!("{t}\t{}\t{}\t{}\n", kn.to_degrees(), 0.8 * kn, 0.1f64.to_degrees());
    }
    let dir = std::env::temp_dir().join(format!("myodyn_osim_coupled_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("ik.mot");
    std::fs::write(&f, text).unwrap();
    let st = myodyn_mocap::sto::read(&f).unwrap();
    let (c, missing) = CoordinateTable::from_storage(&m, &st).unwrap();
    assert!(missing.is_empty());
    for k in 0..n {
        let kn = c.values[knee][k];
        assert!((c.values[pat][k] - 0.8 * kn).abs() < 1e-9, "pat read as radians");
    }
    assert!((c.values[m.coordinate_index("ankle").unwrap()][0] - 0.1).abs() < 1e-9);
    let id = myodyn_osim::run_id(
        &m,
        &c,
        None,
        &IdOptions { processing: Processing::OpenSim { cutoff_hz: Some(6.0) } },
    )
    .unwrap();
    assert!(id.labels.contains(&"pat_force".to_string()), "{:?}", id.labels);
    assert!(id.labels.contains(&"knee_moment".to_string()));
    std::fs::remove_dir_all(&dir).ok();

    // Static optimization: the locked ankle and the coupled patella are not balanced
    // (OpenSim: !isConstrained); the patella's equation is folded into the knee's with the
    // coupler's Jacobian 0.8, so muscles crossing either one carry the knee.
    let acts = ActuatorSet::default();
    let so = StaticOptimization::new(&m, &acts);
    let r = so.run(&id, None, &SoOptions::default()).unwrap();
    assert_eq!(r.balanced_coordinates, vec![knee]);
    assert_eq!(r.solved.len(), id.time.len());
    // Check the folded equation independently: the knee-plus-0.8·patella generalized force
    // of the solved muscle forces equals the same combination of the inverse dynamics with
    // the constraint's accelerations, recomputed here by finite differences of the path
    // length along the constraint (moment arm about the knee along q_pat = 0.8 q_knee).
    let mut d = Dynamics::new(&m);
    let mut geo = myodyn_osim::PathGeometry::new(&m);
    let nc = m.coordinates.len();
    let mut checked = 0;
    for k in (0..id.time.len()).step_by(7) {
        if !r.solved[k] {
            continue;
        }
        let len_at = |d: &mut Dynamics, geo: &mut myodyn_osim::PathGeometry, qk: f64| {
            let mut q = vec![0.0; nc];
            q[knee] = qk;
            q[pat] = 0.8 * qk;
            q[m.coordinate_index("ankle").unwrap()] = 0.1;
            let z = vec![0.0; nc];
            d.kinematics(&q, &z, &z);
            geo.update(d, &q, &z).unwrap();
            geo.length.clone()
        };
        let h = 1e-6;
        let lp = len_at(&mut d, &mut geo, id.q[knee][k] + h);
        let lm = len_at(&mut d, &mut geo, id.q[knee][k] - h);
        let arm: Vec<f64> = (0..2).map(|j| -(lp[j] - lm[j]) / (2.0 * h)).collect();
        let muscle_gf: f64 = (0..2).map(|j| arm[j] * r.forces[j][k]).sum();
        // ID along the constraint: τ_knee + 0.8 τ_pat with u̇_pat = 0.8 u̇_knee.
        let mut q = vec![0.0; nc];
        let mut u = vec![0.0; nc];
        let mut a = vec![0.0; nc];
        for c in 0..nc {
            q[c] = id.q[c][k];
            u[c] = id.u[c][k];
        }
        a[knee] = id.udot[knee][k];
        a[pat] = 0.8 * a[knee];
        let mut tau = vec![0.0; nc];
        d.kinematics(&q, &u, &a);
        d.inverse_dynamics(&[], &mut tau);
        let need = tau[knee] + 0.8 * tau[pat];
        assert!(
            (muscle_gf - need).abs() < 1e-3 * need.abs().max(1.0),
            "frame {k}: muscles {muscle_gf} vs ID along the constraint {need}"
        );
        checked += 1;
    }
    assert!(checked > 0, "no solved frame checked");
}

#[test]
fn failed_frames_are_nan_and_flagged() {
    // One weak muscle cannot hold the leg up: every frame is infeasible.
    let xml = coupled_leg_xml().replace("3000", "1");
    let m = OsimModel::from_str_named(&xml, "leg.osim").unwrap();
    let nc = m.coordinates.len();
    let time: Vec<f64> = (0..10).map(|k| k as f64 * 0.01).collect();
    let mut q = vec![vec![0.0; 10]; nc];
    q[m.coordinate_index("knee").unwrap()] = vec![0.5; 10];
    q[m.coordinate_index("pat").unwrap()] = vec![0.4; 10];
    q[m.coordinate_index("ankle").unwrap()] = vec![0.1; 10];
    let z = vec![vec![0.0; 10]; nc];
    let id = myodyn_osim::run_id_processed(&m, time, q, z.clone(), z, None).unwrap();
    let acts = ActuatorSet::default();
    let r = StaticOptimization::new(&m, &acts).run(&id, None, &SoOptions::default()).unwrap();
    assert!(r.solved.iter().all(|s| !s));
    assert_eq!(r.failures.len(), 10);
    assert!(r.forces.iter().all(|c| c.iter().all(|v| v.is_nan())));
    assert!(r.reactions.iter().all(|c| c.iter().all(|v| v.is_nan())));
}

#[test]
fn actuator_file_defaults_fill_missing_properties() {
    // As gait2392_SO_Residual_Actuators.xml: a filled <defaults> block before <objects>.
    let m = OsimModel::from_str_named(&coupled_leg_xml(), "leg.osim").unwrap();
    let xml = r#"<?xml version="1.0"?><OpenSimDocument Version="20302"><ForceSet name="res">
<defaults>
  <CoordinateActuator name="default"><min_control> -infinity </min_control><max_control> infinity </max_control><coordinate> </coordinate><optimal_force> 1000 </optimal_force></CoordinateActuator>
  <PointActuator name="default"><body> </body><point>0 0 0</point><direction>1 0 0</direction><force_is_global>true</force_is_global><optimal_force>500</optimal_force></PointActuator>
</defaults>
<objects>
  <CoordinateActuator name="knee_res"><coordinate> knee </coordinate></CoordinateActuator>
  <PointActuator name="FX"><body> thigh </body><max_control>2</max_control></PointActuator>
</objects></ForceSet></OpenSimDocument>"#;
    let a = ActuatorSet::from_str_named(xml, "res.xml", &m).unwrap();
    assert_eq!(a.actuators.len(), 2);
    assert_eq!(a.actuators[0].optimal_force, 1000.0);
    assert_eq!(a.actuators[0].control_range, [f64::NEG_INFINITY, f64::INFINITY]);
    assert!(matches!(a.actuators[0].kind, ActuatorKind::Coordinate { coordinate } if coordinate == m.coordinate_index("knee").unwrap()));
    assert_eq!(a.actuators[1].optimal_force, 500.0);
    assert_eq!(a.actuators[1].control_range, [f64::NEG_INFINITY, 2.0]);
    match &a.actuators[1].kind {
        ActuatorKind::Point { direction, force_is_global, .. } => {
            assert_eq!(direction.x, 1.0);
            assert!(force_is_global);
        }
        k => panic!("{k:?}"),
    }
}

#[test]
fn pre_4_actuator_files_are_converted_as_opensim_does() {
    // As Hamner's Actuators_RRA.xml (no OpenSimDocument): what OpenSim 4.6 makes of it
    // (ForceSet(...).get(i).dump()): Force FX -> PointActuator body pelvis, point = point_B,
    // direction = -direction_A = (1,0,0), force_is_global true, controls -Inf..Inf;
    // Torque MX -> TorqueActuator bodyA = body_B, bodyB = body_A, axis = -direction_A;
    // GeneralizedForce -> CoordinateActuator, optimal_force from the element.
    let m = OsimModel::from_str_named(&coupled_leg_xml(), "leg.osim").unwrap();
    let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<ActuatorSet name="rra">
 <defaults>
  <Force name="default"><max_force> 10000 </max_force><min_force> -10000 </min_force><optimal_force> 1000 </optimal_force></Force>
  <GeneralizedForce name="default"><optimal_force> 300 </optimal_force><coordinate> </coordinate></GeneralizedForce>
 </defaults>
 <objects>
  <Force name="FX"><optimal_force> 5.0 </optimal_force><body_A> ground </body_A><point_A> 0 0 0 </point_A>
    <direction_A> -1 0 0 </direction_A><body_B> thigh </body_B><point_B> -0.07 0 0 </point_B></Force>
  <Torque name="MX"><optimal_force> 2.0 </optimal_force><body_A> ground </body_A><direction_A> -1 0 0 </direction_A><body_B> thigh </body_B></Torque>
  <GeneralizedForce name="knee"><coordinate> knee </coordinate></GeneralizedForce>
 </objects>
</ActuatorSet>"#;
    let a = ActuatorSet::from_str_named(xml, "Actuators_RRA.xml", &m).unwrap();
    assert_eq!(a.actuators.len(), 3);
    let thigh = m.body_index("thigh").unwrap();
    match &a.actuators[0].kind {
        ActuatorKind::Point { body, point, direction, force_is_global, point_is_global } => {
            assert_eq!(*body, thigh);
            assert_eq!(point.x, -0.07);
            assert_eq!((direction.x, direction.y, direction.z), (1.0, 0.0, 0.0));
            assert!(*force_is_global && !*point_is_global);
        }
        k => panic!("{k:?}"),
    }
    assert_eq!(a.actuators[0].optimal_force, 5.0);
    assert_eq!(a.actuators[0].control_range, [f64::NEG_INFINITY, f64::INFINITY]);
    match &a.actuators[1].kind {
        ActuatorKind::Torque { body_a, body_b, axis, torque_is_global } => {
            assert_eq!((*body_a, *body_b), (thigh, 0));
            assert_eq!(axis.x, 1.0);
            assert!(*torque_is_global);
        }
        k => panic!("{k:?}"),
    }
    assert_eq!(a.actuators[2].optimal_force, 300.0);
    assert!(matches!(a.actuators[2].kind, ActuatorKind::Coordinate { .. }));
}

#[test]
fn shipped_actuator_files_read() {
    for (rel, n) in [
        ("opensim-models/Pipelines/Gait2354_Simbody/gait2354_RRA_Actuators.xml", 0),
        ("opensim-models/Pipelines/Gait2354_Simbody/gait2354_CMC_Actuators.xml", 0),
    ] {
        let _ = n;
        let Some(p) = shared(rel) else { continue };
        let Some(mp) = shared("opensim-models/Pipelines/Gait2354_Simbody/OutputReference/subject01_simbody.osim") else { return };
        let m = OsimModel::from_file(&mp).unwrap();
        let a = ActuatorSet::from_file(&p, &m).unwrap();
        assert!(!a.actuators.is_empty(), "{rel}: read as empty");
        println!("{rel}: {} actuators", a.actuators.len());
    }
}

#[test]
fn window_keeps_a_frame_stamped_just_before_start() {
    // OpenSim stamps its first processed frame 5e-7 s before the data's first time.
    let t = [-5e-7, 0.01, 0.02, 0.03, 0.04];
    let tol = myodyn_osim::half_sample(&t);
    assert!((tol - 0.005).abs() < 1e-6);
    assert_eq!(window_frames(&t, Some(0.0), None, tol), 0..5);
    assert_eq!(window_frames(&t, Some(0.0), Some(0.02), tol), 0..3);
    assert_eq!(window_frames(&t, Some(0.016), Some(0.024), tol), 2..3);
    assert_eq!(window_frames(&t, Some(1.0), None, tol), 5..5);
    assert_eq!(window_frames(&t, Some(0.0), None, 0.0), 1..5, "without tolerance it is dropped");
}

#[test]
fn joint_types_are_supported_or_refused_by_name() {
    let wrap = |joint: &str| {
        format!(
            r#"<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="t">
<BodySet><objects><Body name="b"><mass>1</mass><mass_center>0.1 0.2 0.3</mass_center><inertia>0.1 0.2 0.3 0.01 0.02 0.03</inertia></Body></objects></BodySet>
<JointSet><objects>{joint}</objects></JointSet></Model></OpenSimDocument>"#
        )
    };
    let sockets = "<socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame>";
    for tag in ["BallJoint", "FreeJoint", "EllipsoidJoint", "ScapulothoracicJoint"] {
        let x = wrap(&format!(r#"<{tag} name="j">{sockets}<coordinates/></{tag}>"#));
        let e = OsimModel::from_str_named(&x, "t.osim").unwrap_err().to_string();
        assert!(e.contains(&format!("<{tag}> 'j'")) && e.contains("not supported"), "{e}");
    }
    // A GimbalJoint is the CustomJoint of body-fixed x-y-z rotations; a PlanarJoint the one of
    // rotation z then translations x, y; a UniversalJoint of rotations x then y; a
    // SliderJoint of translation x: same generalized forces for the same motion.
    let lin = r#"<LinearFunction name="function"><coefficients>1 0</coefficients></LinearFunction>"#;
    let zero = r#"<Constant name="function"><value>0</value></Constant>"#;
    let custom = |spec: [(&str, &str); 6], coords: &[&str]| {
        let names = ["rotation1", "rotation2", "rotation3", "translation1", "translation2", "translation3"];
        let st: String = names
            .iter()
            .zip(spec)
            .map(|(n, (c, ax))| {
                format!(
                    r#"<TransformAxis name="{n}"><coordinates>{c}</coordinates><axis>{ax}</axis>{}</TransformAxis>"#,
                    if c.is_empty() { zero } else { lin }
                )
            })
            .collect();
        let cs: String = coords.iter().map(|c| format!(r#"<Coordinate name="{c}"/>"#)).collect();
        wrap(&format!(
            r#"<CustomJoint name="j">{sockets}<coordinates>{cs}</coordinates><SpatialTransform>{st}</SpatialTransform></CustomJoint>"#
        ))
    };
    let fixed = |tag: &str, coords: &[&str]| {
        let cs: String = coords.iter().map(|c| format!(r#"<Coordinate name="{c}"/>"#)).collect();
        wrap(&format!(r#"<{tag} name="j">{sockets}<coordinates>{cs}</coordinates></{tag}>"#))
    };
    let cases: Vec<(String, String, usize)> = vec![
        (
            fixed("GimbalJoint", &["a", "b", "c"]),
            custom([("a", "1 0 0"), ("b", "0 1 0"), ("c", "0 0 1"), ("", "1 0 0"), ("", "0 1 0"), ("", "0 0 1")], &["a", "b", "c"]),
            3,
        ),
        (
            fixed("UniversalJoint", &["a", "b"]),
            custom([("a", "1 0 0"), ("b", "0 1 0"), ("", "0 0 1"), ("", "1 0 0"), ("", "0 1 0"), ("", "0 0 1")], &["a", "b"]),
            2,
        ),
        (
            fixed("PlanarJoint", &["a", "b", "c"]),
            custom([("a", "0 0 1"), ("", "1 0 0"), ("", "0 1 0"), ("b", "1 0 0"), ("c", "0 1 0"), ("", "0 0 1")], &["a", "b", "c"]),
            3,
        ),
        (
            fixed("SliderJoint", &["a"]),
            custom([("", "1 0 0"), ("", "0 1 0"), ("", "0 0 1"), ("a", "1 0 0"), ("", "0 1 0"), ("", "0 0 1")], &["a"]),
            1,
        ),
    ];
    for (xa, xb, n) in cases {
        let ma = OsimModel::from_str_named(&xa, "a.osim").unwrap();
        let mb = OsimModel::from_str_named(&xb, "b.osim").unwrap();
        assert_eq!(ma.coordinates.len(), n);
        for (ca, cb) in ma.coordinates.iter().zip(&mb.coordinates) {
            assert_eq!(ca.motion_type, cb.motion_type);
        }
        let q: Vec<f64> = (0..n).map(|i| 0.3 + 0.2 * i as f64).collect();
        let u: Vec<f64> = (0..n).map(|i| 1.0 - 0.7 * i as f64).collect();
        let a: Vec<f64> = (0..n).map(|i| -2.0 + 1.5 * i as f64).collect();
        let (mut da, mut db) = (Dynamics::new(&ma), Dynamics::new(&mb));
        let (mut ta, mut tb) = (vec![0.0; n], vec![0.0; n]);
        da.kinematics(&q, &u, &a);
        da.inverse_dynamics(&[], &mut ta);
        db.kinematics(&q, &u, &a);
        db.inverse_dynamics(&[], &mut tb);
        for i in 0..n {
            assert!((ta[i] - tb[i]).abs() < 1e-12, "{}: {ta:?} vs {tb:?}", ma.joints[0].name);
        }
    }
}


#[test]
fn coupled_and_locked_static_optimization_matches_opensim() {
    // OpenSim 4.6 SO (tools/golden/osim_so_coupled_locked.py) on the motion its own writer
    // made (patella coordinate in radians in an inDegrees=yes file): it balances the knee
    // only, with the patella's equation folded in and the ankle locked.
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/");
    let m = OsimModel::from_file(format!("{dir}coupled_leg.osim")).unwrap();
    let st = myodyn_mocap::sto::read(std::path::Path::new(&format!("{dir}coupled_leg_motion.mot"))).unwrap();
    let (c, _) = CoordinateTable::from_storage(&m, &st).unwrap();
    let id = myodyn_osim::run_id(&m, &c, None, &IdOptions { processing: Processing::OpenSim { cutoff_hz: Some(6.0) } }).unwrap();
    let acts = ActuatorSet::default();
    let r = StaticOptimization::new(&m, &acts).run(&id, None, &SoOptions::default()).unwrap();
    let gold = myodyn_mocap::sto::read(std::path::Path::new(&format!("{dir}coupled_leg_so_forces.sto"))).unwrap();
    assert!(r.solved.iter().all(|s| *s));
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (j, name) in ["quad", "ham"].iter().enumerate() {
        let g = &gold.columns[gold.index_of(name).expect("column")];
        let peak = g.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (k, &tg) in gold.time.iter().enumerate() {
            let Some(i) = r.time.iter().position(|&t| (t - tg).abs() < 1e-6) else { continue };
            let d = (r.forces[j][i] - g[k]).abs();
            worst = worst.max(d / peak);
            compared += 1;
        }
    }
    assert!(compared >= 2 * 50, "frames compared: {compared}");
    println!("coupled leg SO: worst |ΔF| / peak vs OpenSim {worst:.2e}");
    assert!(worst < 0.01, "worst relative difference {worst}");
}
