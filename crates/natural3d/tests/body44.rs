//! body44: structure, tree solve vs dense solve and power balance on the 44-DOF model; the
//! real walking trial (OpenSim gait10dof18musc subject01) through the lower-limb pipeline.

use myodyn_natural3d::body44::{
    body44_model, foot_forces_from_external_loads, run_legs, write_outputs, LegsOptions, Subject,
};
use myodyn_natural3d::inverse::{constraint_jacobian, generalized_forces, kinetic_energy};
use myodyn_natural3d::kinematics::{body_motions, joint_angles_from_q, natural_from_motions};
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad, Model};
use nalgebra::{DVector, Vector3};
use std::path::Path;

const DATA: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/opensim-gait10dof18musc"
);

fn motion(model: &Model, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.n_dof;
    let (mut z, mut zd, mut zdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let (a, b, w, c) = (
            if i == 1 { 0.9 } else { 0.0 },
            0.3 + 0.01 * i as f64,
            1.0 + 0.13 * i as f64,
            0.7 * i as f64,
        );
        let (s, co) = (w * t + c).sin_cos();
        z[i] = a + b * s;
        zd[i] = b * w * co;
        zdd[i] = -b * w * w * s;
    }
    (z, zd, zdd)
}

fn natural(model: &Model, z: &[f64], zd: &[f64], zdd: &[f64]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut m = vec![BodyMotion::default(); model.bodies.len()];
    body_motions(model, z, zd, zdd, &mut m);
    let (mut q, mut qd, mut qdd) = (
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
    );
    natural_from_motions(model, &m, &mut q, &mut qd, &mut qdd);
    (q, qd, qdd)
}

#[test]
fn body44_has_16_segments_15_joints_44_dof() {
    let m = body44_model(Subject {
        mass_kg: 68.0,
        height_m: 1.68,
    })
    .unwrap();
    assert_eq!(m.bodies.len(), 16);
    assert_eq!(m.n_dof, 44);
    assert_eq!(m.n_constraints(), m.n_q);
    let total: f64 = m.bodies.iter().map(|b| b.spec.inertia.mass).sum();
    assert!((total - 68.0).abs() < 1e-9, "segment masses sum to {total}");
    assert!(body44_model(Subject {
        mass_kg: -1.0,
        height_m: 1.7
    })
    .is_err());
}

#[test]
fn body44_tree_solve_equals_dense_solve_and_power_balances() {
    let model = body44_model(Subject {
        mass_kg: 68.0,
        height_m: 1.68,
    })
    .unwrap();
    let mut data = Data::new(&model);
    let t = 0.4;
    let (z, zd, zdd) = motion(&model, t);
    let (q, qd, qdd) = natural(&model, &z, &zd, &zdd);
    let foot = model.body_index("foot_r").unwrap();
    let load = ExternalLoad {
        body: foot,
        force: Vector3::new(50.0, 700.0, -20.0),
        point: Vector3::new(0.3, 0.0, 0.1),
        moment: Vector3::new(0.0, 3.0, 0.0),
    };
    inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[load], 0).unwrap();
    let phi: Vec<[f64; 3]> = (0..model.bodies.len())
        .map(|b| joint_angles_from_q(&model, b, &q))
        .collect();
    let jac = constraint_jacobian(&model, &q, &phi);
    let f = DVector::from_vec(generalized_forces(&model, &q, &qd, &qdd, &[load]));
    let lam = jac.transpose().lu().solve(&f).unwrap();
    let mut k = 0;
    let scale = lam.amax();
    for (b, body) in model.bodies.iter().enumerate() {
        for i in 0..body.spec.kind.n_coords() {
            assert!(
                (lam[k + i] - data.lambda[b][i]).abs() < 1e-9 * scale,
                "body {b} multiplier {i}"
            );
        }
        k += body.spec.kind.n_coords();
    }
    // power balance: dT/dt = P_g + P_ext + Σ τ ż
    let h = 1e-4;
    let ke = |s: f64| {
        let (z, zd, zdd) = motion(&model, s);
        let (q, qd, _) = natural(&model, &z, &zd, &zdd);
        kinetic_energy(&model, &q, &qd)
    };
    let dtdt = (ke(t - 2.0 * h) - 8.0 * ke(t - h) + 8.0 * ke(t + h) - ke(t + 2.0 * h)) / (12.0 * h);
    let zero = vec![0.0; model.n_q];
    let fg = generalized_forces(&model, &q, &zero, &zero, &[]);
    let fe = generalized_forces(&model, &q, &zero, &zero, &[load]);
    let pg: f64 = fg.iter().zip(&qd).map(|(a, b)| a * b).sum();
    let pe: f64 = fe
        .iter()
        .zip(&fg)
        .zip(&qd)
        .map(|((a, g), b)| (a - g) * b)
        .sum();
    let r = &data.joints[0];
    let mut pj = r.force.dot(&Vector3::new(zd[0], zd[1], zd[2]))
        + r.torque[0] * zd[3]
        + r.torque[1] * zd[4]
        + r.torque[2] * zd[5];
    let mut kz = 6;
    for b in 1..model.bodies.len() {
        for a in 0..3 {
            if model.bodies[b].spec.joint.driven[a] {
                pj += data.joints[b].torque[a] * zd[kz];
                kz += 1;
            }
        }
    }
    let err = (dtdt - pg - pe - pj).abs();
    assert!(
        err < 1e-6 * dtdt.abs().max(pj.abs()).max(1.0),
        "power balance error {err:e} (dT/dt {dtdt})"
    );
}

fn osim_mass(path: &Path) -> f64 {
    let text = std::fs::read_to_string(path).unwrap();
    text.split("<mass>")
        .skip(1)
        .map(|s| {
            s.split("</mass>")
                .next()
                .unwrap()
                .trim()
                .parse::<f64>()
                .unwrap()
        })
        .sum()
}

#[test]
fn real_walking_trial_lengths_constant_and_sagittal_torques_dominate() {
    let dir = Path::new(DATA);
    let walk = dir.join("ExperimentalData/subject01_walk.trc");
    if !walk.exists() {
        println!("SKIPPED (data absent): {}", walk.display());
        return;
    }
    let w = myodyn_mocap::trc::read(&walk).unwrap();
    let s = myodyn_mocap::trc::read(&dir.join("ExperimentalData/subject01_static.trc")).unwrap();
    let forces = foot_forces_from_external_loads(
        &dir.join("ExperimentalData/subject01_walk_grf.xml"),
        &dir.join("ExperimentalData/subject01_walk_grf.mot"),
    )
    .unwrap();
    let mass = osim_mass(&dir.join("subject01.osim"));
    let r = run_legs(
        &w,
        &s,
        &forces,
        Subject {
            mass_kg: mass,
            height_m: 1.8,
        },
        &LegsOptions::default(),
    )
    .unwrap();
    println!("mass {mass:.2} kg; segment length variation before {:.4e} m, after {:.3e} m; landmark rms {:.4} m",
        r.length_variation_before, r.length_variation_after, r.landmark_rms_m);
    assert!(r.length_variation_before > 1e-3);
    assert!(r.length_variation_after < 1e-9);
    let peak = |name: &str| {
        let i = r.moment_columns.iter().position(|c| c == name).unwrap();
        r.moments[i].iter().fold(0.0f64, |a, v| a.max(v.abs())) / mass
    };
    for side in ["r", "l"] {
        let (hf, ha, hr) = (
            peak(&format!("hip_{side}_flexion")),
            peak(&format!("hip_{side}_adduction")),
            peak(&format!("hip_{side}_rotation")),
        );
        let kf = peak(&format!("knee_{side}_flexion"));
        let (af, ai) = (
            peak(&format!("ankle_{side}_dorsiflexion")),
            peak(&format!("ankle_{side}_inversion")),
        );
        println!("{side}: peak N m/kg hip flex {hf:.3} add {ha:.3} rot {hr:.3}; knee flex {kf:.3}; ankle dorsi {af:.3} inv {ai:.3}");
        assert!(hf > hr && af > ai, "{side}: sagittal torques dominate");
        // physiological walking magnitudes (Winter 2009: ankle plantarflexor peak ≈ 1.3–1.8 N m/kg)
        assert!(af > 0.8 && af < 2.5, "{side}: ankle peak {af}");
        assert!(kf > 0.2 && kf < 2.0 && hf > 0.3 && hf < 3.0);
    }
    let out = std::env::temp_dir().join("myodyn_natural3d_walk");
    write_outputs(&r, &out).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary["segment_length_variation_m"]["after"]
            .as_f64()
            .unwrap()
            < 1e-9
    );
    let moments = std::fs::read_to_string(out.join("joint_moments.csv")).unwrap();
    assert!(moments.lines().next().unwrap().contains("knee_r_flexion"));
    let reactions = std::fs::read_to_string(out.join("joint_reactions.csv")).unwrap();
    assert!(reactions.lines().next().unwrap().contains("hip_r_fx"));
}

/// The counts stated in the `body44` module docs (relation to seed 002's 33 bodies / 141
/// coordinates / 97 kinematic constraints): 159 coordinates, 63 rigid + 45 joint-point + 7
/// locked-rotation constraints = 115 kinematic constraints, 44 DOF = 6 root + 38 joint drivers,
/// and the full constraint set (159 equations) independent (Φ_q non-singular).
#[test]
fn coordinate_and_constraint_counts() {
    use myodyn_natural3d::BodyKind;
    let model = body44_model(Subject {
        mass_kg: 75.0,
        height_m: 1.78,
    })
    .unwrap();
    let kinds = |k: BodyKind| model.bodies.iter().filter(|b| b.spec.kind == k).count();
    let (two, three) = (
        kinds(BodyKind::TwoPointsOneVector),
        kinds(BodyKind::ThreePointsOneVector),
    );
    assert_eq!((two, three), (11, 5));
    assert_eq!(model.n_q, 159);
    assert_eq!(2 * two + 3 * three, 37, "points");
    let rigid: usize = model.bodies.iter().map(|b| b.spec.kind.n_rigid()).sum();
    let joints = model.bodies.len() - 1;
    let locked: usize = model
        .bodies
        .iter()
        .skip(1)
        .map(|b| b.spec.joint.driven.iter().filter(|d| !**d).count())
        .sum();
    let driven_rot: usize = model
        .bodies
        .iter()
        .skip(1)
        .map(|b| b.spec.joint.driven.iter().filter(|d| **d).count())
        .sum();
    assert_eq!((rigid, 3 * joints, locked, driven_rot), (63, 45, 7, 38));
    let kinematic = rigid + 3 * joints + locked;
    assert_eq!(kinematic, 115);
    assert_eq!(model.n_q - kinematic, 44);
    assert_eq!(model.n_dof, 6 + driven_rot);
    assert_eq!(model.n_constraints(), kinematic + model.n_dof);
    assert_eq!(model.n_constraints(), model.n_q);
    // independence: Φ_q (159 × 159) has full rank at a generic posture
    let (z, zd, zdd) = motion(&model, 0.37);
    let (q, _, _) = natural(&model, &z, &zd, &zdd);
    let phi: Vec<[f64; 3]> = (0..model.bodies.len())
        .map(|b| joint_angles_from_q(&model, b, &q))
        .collect();
    let sv = constraint_jacobian(&model, &q, &phi).singular_values();
    let (mx, mn) = (sv.max(), sv.min());
    assert!(mn > 1e-8 * mx, "Φ_q singular values {mn:e} .. {mx:e}");
}
