//! Muscle path geometry, muscle curves and actuator-set reading.
use myodyn_osim::{
    active_multipliers, rigid_tendon_capacity, ActuatorKind, ActuatorSet, Dynamics, OsimModel,
    PathGeometry,
};
use std::path::PathBuf;

fn model() -> Option<OsimModel> {
    let d = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc/subject01.osim"
    ));
    if !d.exists() {
        println!("SKIPPED (data absent): {}", d.display());
        return None;
    }
    Some(OsimModel::from_file(d).unwrap())
}

fn lengths(m: &OsimModel, q: &[f64]) -> Vec<f64> {
    let mut d = Dynamics::new(m);
    let z = vec![0.0; q.len()];
    d.kinematics(q, &z, &z);
    let mut g = PathGeometry::new(m);
    g.update(&d, q, &z).unwrap();
    g.length.clone()
}

/// Moment arms (−∂L/∂q, analytic, conditional and moving points included) against central
/// differences of the path length, at poses spanning the knee range where the moving and
/// conditional points of the quadriceps and hamstrings change.
#[test]
fn moment_arms_equal_minus_length_derivative_and_speed_is_consistent() {
    let Some(m) = model() else { return };
    let nc = m.coordinates.len();
    let knee = m.coordinate_index("knee_angle_r").unwrap();
    let mut worst: f64 = 0.0;
    for (s, knee_angle) in [-0.1f64, -0.6, -1.2, -1.9].iter().enumerate() {
        let mut q: Vec<f64> = (0..nc).map(|c| 0.1 * ((c + s) as f64).sin()).collect();
        q[knee] = *knee_angle;
        q[m.coordinate_index("knee_angle_l").unwrap()] = *knee_angle * 0.7;
        let u: Vec<f64> = (0..nc).map(|c| 0.5 * ((c * 3 + s) as f64).cos()).collect();
        let mut d = Dynamics::new(&m);
        let z = vec![0.0; nc];
        d.kinematics(&q, &u, &z);
        let mut g = PathGeometry::new(&m);
        g.update(&d, &q, &u).unwrap();
        let h = 1e-6;
        for c in 0..nc {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[c] += h;
            qm[c] -= h;
            let (lp, lm) = (lengths(&m, &qp), lengths(&m, &qm));
            for k in 0..m.muscles.len() {
                let fd = -(lp[k] - lm[k]) / (2.0 * h);
                let e = (g.moment_arm[k][c] - fd).abs();
                // A conditional point switching inside ±h would break the difference: skip.
                if e > 1e-5 {
                    let mut qq = q.clone();
                    qq[c] += 2.0 * h;
                    let l2 = lengths(&m, &qq);
                    let fd2 = -(l2[k] - lp[k]) / h;
                    assert!(
                        (g.moment_arm[k][c] - fd2).abs() < 1e-4,
                        "{} / {}: analytic {} vs fd {fd} / {fd2}",
                        m.muscles[k].name,
                        m.coordinates[c].name,
                        g.moment_arm[k][c]
                    );
                    continue;
                }
                worst = worst.max(e);
            }
        }
        // Lengthening speed: dL/dt along q + u t.
        let dt = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&u).map(|(a, b)| a + b * dt).collect();
        let qm: Vec<f64> = q.iter().zip(&u).map(|(a, b)| a - b * dt).collect();
        let (lp, lm) = (lengths(&m, &qp), lengths(&m, &qm));
        for k in 0..m.muscles.len() {
            let fd = (lp[k] - lm[k]) / (2.0 * dt);
            assert!(
                (g.speed[k] - fd).abs() < 1e-6,
                "{} speed {} vs {fd}",
                m.muscles[k].name,
                g.speed[k]
            );
        }
    }
    println!("worst |r − (−∂L/∂q)| = {worst:.2e} m");
    assert!(worst < 1e-7);
    // Knee moment arm of the vasti (extensors): negative in OpenSim's knee_angle sign (flexion negative).
    let vasti = m.muscles.iter().position(|x| x.name == "vasti_r").unwrap();
    let mut q = vec![0.0; nc];
    q[knee] = -0.5;
    let mut d = Dynamics::new(&m);
    d.kinematics(&q, &vec![0.0; nc], &vec![0.0; nc]);
    let mut g = PathGeometry::new(&m);
    g.update(&d, &q, &vec![0.0; nc]).unwrap();
    println!(
        "vasti_r knee moment arm at −0.5 rad: {:.4} m",
        g.moment_arm[vasti][knee]
    );
    assert!(g.moment_arm[vasti][knee].abs() > 0.02 && g.moment_arm[vasti][knee].abs() < 0.07);
}

#[test]
fn muscle_curves_and_rigid_tendon_capacity() {
    let Some(m) = model() else { return };
    let mus = &m.muscles[0];
    // Millard (OpenSim's curves): f_L(1) = 1, f_V(0) = 1, shortening reduces, lengthening increases.
    let (fl, fv) = active_multipliers(mus, 1.0, 0.0).unwrap();
    assert!((fl - 1.0).abs() < 1e-12 && (fv - 1.0).abs() < 1e-12, "{fl} {fv}");
    let am = |l, v| active_multipliers(mus, l, v).unwrap();
    assert!(am(1.0, -0.5).1 < 0.3 && am(1.0, 0.5).1 > 1.2);
    assert!(am(0.5, 0.0).0 < 0.15 && am(1.6, 0.0).0 < 0.3);
    // Thelen 2003 closed forms.
    let mut th = mus.clone();
    th.kind = myodyn_osim::MuscleKind::Thelen2003;
    let (fl, fv) = active_multipliers(&th, 1.3, -0.25).unwrap();
    assert!((fl - (-(0.09f64) / 0.45).exp()).abs() < 1e-15);
    assert!((fv - (0.75 / 2.0)).abs() < 1e-15, "{fv}");
    // Lengthening: (1 + k F_len v)/(1 + k v), k = (2 + 2/A_f)/(F_len − 1), up to 0.95 F_len, then
    // OpenSim's linear extension (continuous there).
    let k = (2.0 + 2.0 / 0.25) / 0.4;
    let (_, fv) = active_multipliers(&th, 1.0, 0.05).unwrap();
    assert!((fv - (1.0 + k * 1.4 * 0.05) / (1.0 + k * 0.05)).abs() < 1e-15, "{fv}");
    let v0 = (0.95 * 1.4 - 1.0) / (k * (1.4 - 0.95 * 1.4));
    let below = active_multipliers(&th, 1.0, v0 * (1.0 - 1e-9)).unwrap().1;
    let above = active_multipliers(&th, 1.0, v0 * (1.0 + 1e-9)).unwrap().1;
    assert!((below - 1.33).abs() < 1e-6 && (above - 1.33).abs() < 1e-6, "{below} {above}");
    assert!(active_multipliers(&th, 1.0, 10.0).unwrap().1 > 1.4);
    // Capacity: at l_MT = l_TS + l_opt cos α_opt the fibre is optimal: F₀ = F_max f_L(1) cos α'
    // with OpenSim's α' = asin(h / l̃_M), h = l_opt sin α_opt in metres (its projection quirk).
    let l_mt =
        mus.tendon_slack_length + mus.optimal_fiber_length * mus.pennation_angle_at_optimal.cos();
    let (f0, ln, vn, ca) = rigid_tendon_capacity(mus, l_mt, 0.0).unwrap();
    assert!(
        (ln - 1.0).abs() < 1e-12
            && vn == 0.0
            && (ca - mus.pennation_angle_at_optimal.cos()).abs() < 1e-12
    );
    let (fl1, fv0) = active_multipliers(mus, 1.0, 0.0).unwrap();
    let quirk = (mus.optimal_fiber_length * mus.pennation_angle_at_optimal.sin() / ln).asin().cos();
    assert!(
        (f0 - mus.max_isometric_force * fl1 * fv0 * quirk).abs() < 1e-9,
        "{f0}"
    );
    // Slack path: no capacity.
    assert_eq!(
        rigid_tendon_capacity(mus, 0.5 * mus.tendon_slack_length, 0.0).unwrap().0,
        0.0
    );
}

#[test]
fn actuator_set_reads_the_example_and_rejects_bad_input() {
    let Some(m) = model() else { return };
    let d = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc/gait10dof_Reserve_Actuators.xml"
    ));
    let a = ActuatorSet::from_file(&d, &m).unwrap();
    assert_eq!(a.actuators.len(), 10);
    assert_eq!(a.actuators[1].name, "FY");
    assert_eq!(a.actuators[1].optimal_force, 2.0);
    assert!(matches!(a.actuators[2].kind, ActuatorKind::Torque { .. }));
    assert!(
        matches!(a.actuators[3].kind, ActuatorKind::Coordinate { coordinate } if m.coordinates[coordinate].name == "hip_flexion_r")
    );
    let bad = r#"<OpenSimDocument><ForceSet><objects>
<CoordinateActuator name="r"><coordinate>nope</coordinate></CoordinateActuator></objects></ForceSet></OpenSimDocument>"#;
    let e = ActuatorSet::from_str_named(bad, "acts.xml", &m)
        .unwrap_err()
        .to_string();
    assert!(e.contains("acts.xml:2") && e.contains("nope"), "{e}");
    let bad = r#"<OpenSimDocument><ForceSet><objects><McKibbenActuator name="k"/></objects></ForceSet></OpenSimDocument>"#;
    let e = ActuatorSet::from_str_named(bad, "acts.xml", &m)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("McKibbenActuator") && e.contains("not supported"),
        "{e}"
    );
    let bad = r#"<OpenSimDocument><ForceSet><objects><CoordinateActuator name="r"><coordinate>hip_flexion_r</coordinate><optimal_force>-1</optimal_force></CoordinateActuator></objects></ForceSet></OpenSimDocument>"#;
    let e = ActuatorSet::from_str_named(bad, "acts.xml", &m)
        .unwrap_err()
        .to_string();
    assert!(e.contains("optimal_force"), "{e}");
    // An element named as a force of the model is skipped, the model's kept (OpenSim's
    // ForceSet::append), with a warning naming it and its line.
    let dup = format!(
        r#"<OpenSimDocument><ForceSet><objects>
<CoordinateActuator name="{}"><coordinate>hip_flexion_r</coordinate></CoordinateActuator>
<CoordinateActuator name="extra"><coordinate>hip_flexion_r</coordinate></CoordinateActuator></objects></ForceSet></OpenSimDocument>"#,
        m.muscles[0].name
    );
    let a = ActuatorSet::from_str_named(&dup, "acts.xml", &m).unwrap();
    assert_eq!(a.actuators.iter().map(|a| a.name.as_str()).collect::<Vec<_>>(), ["extra"]);
    assert_eq!(a.warnings.len(), 1);
    assert_eq!((a.warnings[0].line, a.warnings[0].name.as_str()), (2, m.muscles[0].name.as_str()));
    let so = myodyn_osim::StaticOptimization::new(&m, &a);
    assert_eq!(so.warnings, a.warnings);
    // A PointActuator without force_is_global acts in ground (OpenSim 4.6's AnalyzeTool on
    // Rajagopal's rra_actuators.xml, see bench/opensim/README.md); written out, it is read.
    let pa = |flag: &str| {
        format!(
            r#"<OpenSimDocument Version="30000"><ForceSet><objects><PointActuator name="FX"><body>pelvis</body>
<direction>1 0 0</direction>{flag}</PointActuator></objects></ForceSet></OpenSimDocument>"#
        )
    };
    for (flag, global) in [("", true), ("<force_is_global>false</force_is_global>", false), ("<force_is_global>true</force_is_global>", true)] {
        let a = ActuatorSet::from_str_named(&pa(flag), "acts.xml", &m).unwrap();
        assert!(
            matches!(a.actuators[0].kind, ActuatorKind::Point { force_is_global, point_is_global: false, .. } if force_is_global == global),
            "{flag}"
        );
    }
}
