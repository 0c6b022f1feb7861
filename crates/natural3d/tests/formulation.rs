//! Checks of the natural-coordinate formulation on the sample leg: constraint Jacobian vs
//! finite differences, tree solve vs dense solve, power balance, constraint satisfaction.

use myodyn_natural3d::inverse::{
    constraint_jacobian, constraint_values, generalized_forces, kinetic_energy,
};
use myodyn_natural3d::kinematics::{body_motions, joint_angles_from_q, natural_from_motions};
use myodyn_natural3d::samples::{leg, leg_motion};
use myodyn_natural3d::{inverse_dynamics, BodyMotion, Data, ExternalLoad, Model};
use nalgebra::{DMatrix, DVector, Vector3};

fn state(model: &Model, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>, [f64; 12]) {
    let (z, zd, zdd) = leg_motion(t);
    let mut m = vec![BodyMotion::default(); model.bodies.len()];
    body_motions(model, &z, &zd, &zdd, &mut m);
    let (mut q, mut qd, mut qdd) = (
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
        vec![0.0; model.n_q],
    );
    natural_from_motions(model, &m, &mut q, &mut qd, &mut qdd);
    (q, qd, qdd, zd)
}

fn phis(model: &Model, q: &[f64]) -> Vec<[f64; 3]> {
    (0..model.bodies.len())
        .map(|b| joint_angles_from_q(model, b, q))
        .collect()
}

fn grf(t: f64) -> ExternalLoad {
    ExternalLoad {
        body: 3,
        force: Vector3::new(80.0 * t.sin(), -30.0, 600.0 + 100.0 * t.cos()),
        point: Vector3::new(0.12, -0.1, 0.0),
        moment: Vector3::new(0.0, 0.0, 4.0),
    }
}

#[test]
fn jacobian_equals_five_point_differences() {
    let model = leg();
    for &t in &[0.0, 0.37, 1.1] {
        let (q, _, _, _) = state(&model, t);
        let phi = phis(&model, &q);
        let base = Vector3::new(q[0], q[1], q[2]);
        let jac = constraint_jacobian(&model, &q, &phi);
        let h = 1e-3;
        let mut worst = 0.0f64;
        for j in 0..model.n_q {
            let at = |s: f64| {
                let mut qq = q.clone();
                qq[j] += s * h;
                constraint_values(&model, &qq, &phi, base)
            };
            let (m2, m1, p1, p2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
            for i in 0..jac.nrows() {
                // exact for polynomials of degree ≤ 4 (the constraints are at most quartic)
                let fd = (m2[i] - 8.0 * m1[i] + 8.0 * p1[i] - p2[i]) / (12.0 * h);
                worst = worst.max((fd - jac[(i, j)]).abs());
            }
        }
        assert!(worst < 1e-11, "t = {t}: max |Φ_q − FD| = {worst:e}");
        // the kinematics is consistent: Φ(q) = 0
        let phi0 = constraint_values(&model, &q, &phi, base);
        let max = phi0.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(max < 1e-12, "t = {t}: max |Φ| = {max:e}");
    }
}

#[test]
fn velocity_constraints_hold_for_the_scleronomic_rows() {
    let model = leg();
    let (q, qd, _, _) = state(&model, 0.5);
    let phi = phis(&model, &q);
    let jac = constraint_jacobian(&model, &q, &phi);
    let v = &jac * DVector::from_column_slice(&qd);
    // rigid rows and joint point rows of non-root bodies do not depend on time
    let mut row = 0;
    for (b, body) in model.bodies.iter().enumerate() {
        let nr = body.spec.kind.n_rigid();
        let upto = if b == 0 { nr } else { nr + 3 };
        for i in row..row + upto {
            assert!(v[i].abs() < 1e-12, "row {i}: Φ_q q̇ = {:e}", v[i]);
        }
        row += nr + 6;
    }
}

#[test]
fn tree_solve_equals_dense_solve() {
    let model = leg();
    let mut data = Data::new(&model);
    for &t in &[0.0, 0.3, 0.9] {
        let (q, qd, qdd, _) = state(&model, t);
        let loads = [grf(t)];
        inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &loads, 0).unwrap();
        let phi = phis(&model, &q);
        let jac = constraint_jacobian(&model, &q, &phi);
        assert_eq!(jac.nrows(), jac.ncols());
        let f = DVector::from_vec(generalized_forces(&model, &q, &qd, &qdd, &loads));
        let lam = jac.transpose().lu().solve(&f).expect("non-singular");
        let mut k = 0;
        let mut worst = 0.0f64;
        let scale = lam.amax();
        for (b, body) in model.bodies.iter().enumerate() {
            let n = body.spec.kind.n_coords();
            for i in 0..n {
                worst = worst.max((lam[k + i] - data.lambda[b][i]).abs());
            }
            k += n;
        }
        assert!(
            worst < 1e-10 * scale,
            "t = {t}: tree vs dense λ differ by {worst:e} (scale {scale:e})"
        );
        let _ = DMatrix::<f64>::zeros(1, 1);
    }
}

#[test]
fn power_balance_of_the_generalised_forces() {
    // dT/dt = P_gravity + P_external + Σ τ_z ż (all generalised forces incl. the root residuals)
    let model = leg();
    let mut data = Data::new(&model);
    let t = 0.61;
    let (q, qd, qdd, zd) = state(&model, t);
    let load = grf(t);
    inverse_dynamics(&model, &mut data, &q, &qd, &qdd, &[load], 0).unwrap();
    let h = 1e-4;
    let ke = |s: f64| {
        let (q, qd, _, _) = state(&model, s);
        kinetic_energy(&model, &q, &qd)
    };
    let dtdt = (ke(t - 2.0 * h) - 8.0 * ke(t - h) + 8.0 * ke(t + h) - ke(t + 2.0 * h)) / (12.0 * h);
    // gravity power = g · Σ m v_com, from the generalised gravity force
    let zero = vec![0.0; model.n_q];
    let fg = generalized_forces(&model, &q, &zero, &zero, &[]);
    let fge = generalized_forces(&model, &q, &zero, &zero, &[load]);
    let pg: f64 = fg.iter().zip(&qd).map(|(a, b)| a * b).sum();
    let pe: f64 = fge
        .iter()
        .zip(&fg)
        .zip(&qd)
        .map(|((a, g), b)| (a - g) * b)
        .sum();
    let mut pj = 0.0;
    // root: translation residual force · ṫ and rotational generalised forces · θ̇
    let r = &data.joints[0];
    pj += r.force.dot(&Vector3::new(zd[0], zd[1], zd[2]));
    pj += r.torque[0] * zd[3] + r.torque[1] * zd[4] + r.torque[2] * zd[5];
    let mut k = 6;
    for b in 1..model.bodies.len() {
        let j = &model.bodies[b].spec.joint;
        for a in 0..3 {
            if j.driven[a] {
                pj += data.joints[b].torque[a] * zd[k];
                k += 1;
            }
        }
    }
    let err = (dtdt - pg - pe - pj).abs();
    assert!(
        err < 1e-6 * dtdt.abs().max(pj.abs()),
        "power balance: dT/dt {dtdt}, gravity {pg}, external {pe}, joints {pj}, error {err:e}"
    );
}
