//! Kinematics and inverse dynamics checks: finite differences, an analytic pendulum, and an
//! independent Kane / Jᵀ route for the generalized forces.
use myodyn_osim::{AppliedLoad, Dynamics, OsimModel};
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

fn gait_model() -> Option<OsimModel> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc/subject01.osim"
    ));
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return None;
    }
    Some(OsimModel::from_file(p).unwrap())
}

const PENDULUM: &str = r#"<?xml version="1.0" encoding="UTF-8" ?>
<OpenSimDocument Version="40000">
  <Model name="pendulum">
    <gravity>0 -9.81 0</gravity>
    <BodySet><objects>
      <Body name="rod">
        <mass>2.5</mass>
        <mass_center>0 -0.6 0</mass_center>
        <inertia>0.02 0.01 0.03 0 0 0</inertia>
      </Body>
    </objects></BodySet>
    <JointSet><objects>
      <PinJoint name="hinge">
        <socket_parent_frame>ground_offset</socket_parent_frame>
        <socket_child_frame>rod_offset</socket_child_frame>
        <coordinates><Coordinate name="theta"><default_value>0</default_value><range>-3 3</range></Coordinate></coordinates>
        <frames>
          <PhysicalOffsetFrame name="ground_offset"><socket_parent>/ground</socket_parent><translation>0 2 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
          <PhysicalOffsetFrame name="rod_offset"><socket_parent>/bodyset/rod</socket_parent><translation>0 0 0</translation><orientation>0 0 0</orientation></PhysicalOffsetFrame>
        </frames>
      </PinJoint>
    </objects></JointSet>
  </Model>
</OpenSimDocument>"#;

#[test]
fn pendulum_matches_analytic_solution() {
    let m = OsimModel::from_str_named(PENDULUM, "<pendulum>").unwrap();
    let mut d = Dynamics::new(&m);
    let (mass, l, izz, g) = (2.5, 0.6, 0.03, 9.81);
    for &(q, qd, qdd) in &[(0.3, 1.2, -2.0), (-1.1, -0.4, 0.7), (2.0, 3.0, 5.0)] {
        d.kinematics(&[q], &[qd], &[qdd]);
        let mut tau = [0.0];
        d.inverse_dynamics(&[], &mut tau);
        let expect = (izz + mass * l * l) * qdd + mass * g * l * f64::sin(q);
        assert!(
            (tau[0] - expect).abs() < 1e-12,
            "tau {} vs {}",
            tau[0],
            expect
        );
        // Reaction on the rod at the hinge: m (a_c − g).
        let c = Vector3::new(l * q.sin(), -l * q.cos(), 0.0);
        let a_c = Vector3::new(
            l * (qdd * q.cos() - qd * qd * q.sin()),
            l * (qdd * q.sin() + qd * qd * q.cos()),
            0.0,
        );
        let f = mass * (a_c - Vector3::new(0.0, -g, 0.0));
        assert!((d.joints[0].force - f).norm() < 1e-12);
        assert!((d.joints[0].origin - Vector3::new(0.0, 2.0, 0.0)).norm() < 1e-15);
        assert!(
            (d.bodies[1].point(&Vector3::new(0.0, -l, 0.0)) - (Vector3::new(0.0, 2.0, 0.0) + c))
                .norm()
                < 1e-14
        );
        // External force at the COM cancelling gravity removes the gravity torque.
        let load = AppliedLoad {
            body: 1,
            force: Vector3::new(0.0, mass * g, 0.0),
            point: Vector3::new(0.0, 2.0, 0.0) + c,
            torque: Vector3::zeros(),
        };
        d.inverse_dynamics(&[load], &mut tau);
        assert!((tau[0] - (izz + mass * l * l) * qdd).abs() < 1e-12);
    }
}

fn test_state(n: usize, seed: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q: Vec<f64> = (0..n)
        .map(|i| 0.3 * ((i as f64 + 1.0) * seed).sin())
        .collect();
    let qd: Vec<f64> = (0..n)
        .map(|i| 1.5 * ((i as f64 + 2.0) * seed).cos())
        .collect();
    let qdd: Vec<f64> = (0..n)
        .map(|i| 4.0 * ((i as f64 + 0.5) * seed * 1.7).sin())
        .collect();
    (q, qd, qdd)
}

/// Rotation vector of a small rotation (accurate for tiny angles, unlike acos of the trace).
fn rot_log(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    if s < 1e-300 {
        return v;
    }
    v * (s.asin() / s)
}

#[test]
fn velocities_accelerations_and_partials_match_finite_differences() {
    let Some(m) = gait_model() else { return };
    let n = m.coordinates.len();
    let (q, qd, qdd) = test_state(n, 0.77);
    let mut d = Dynamics::new(&m);
    let mut dp = Dynamics::new(&m);
    let mut dm = Dynamics::new(&m);
    d.kinematics(&q, &qd, &qdd);
    let h = 1e-6;
    // Along the trajectory q(t) = q + qd t + qdd t²/2: velocity = d/dt position.
    let at = |t: f64| -> (Vec<f64>, Vec<f64>) {
        (
            (0..n)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect(),
            (0..n).map(|i| qd[i] + qdd[i] * t).collect(),
        )
    };
    let (qp, up) = at(h);
    let (qm, um) = at(-h);
    dp.kinematics(&qp, &up, &qdd);
    dm.kinematics(&qm, &um, &qdd);
    for b in 1..m.bodies.len() {
        let v_fd = (dp.bodies[b].p - dm.bodies[b].p) / (2.0 * h);
        assert!(
            (v_fd - d.bodies[b].v).norm() < 1e-7 * (1.0 + v_fd.norm()),
            "body {b} velocity"
        );
        let w_fd = rot_log(&(dp.bodies[b].r * dm.bodies[b].r.transpose())) / (2.0 * h);
        assert!(
            (w_fd - d.bodies[b].w).norm() < 1e-7 * (1.0 + w_fd.norm()),
            "body {b} angular velocity {w_fd} vs {}",
            d.bodies[b].w
        );
        let a_fd = (dp.bodies[b].v - dm.bodies[b].v) / (2.0 * h);
        assert!(
            (a_fd - d.bodies[b].a).norm() < 1e-6 * (1.0 + a_fd.norm()),
            "body {b} acceleration {a_fd} vs {}",
            d.bodies[b].a
        );
        let al_fd = (dp.bodies[b].w - dm.bodies[b].w) / (2.0 * h);
        assert!(
            (al_fd - d.bodies[b].alpha).norm() < 1e-6 * (1.0 + al_fd.norm()),
            "body {b} angular acceleration"
        );
    }
    // Joint motion subspaces (partial velocities of the child frame origin relative to the
    // parent, including the knee's spline-coupled translations) against position FD.
    for (ji, jt) in m.joints.iter().enumerate() {
        for (slot, &c) in jt.coordinates.iter().enumerate() {
            let mut qa = q.clone();
            let mut qb = q.clone();
            qa[c] += h;
            qb[c] -= h;
            dp.kinematics(&qa, &vec![0.0; n], &vec![0.0; n]);
            dm.kinematics(&qb, &vec![0.0; n], &vec![0.0; n]);
            let b = jt.child_body;
            let w_fd = rot_log(&(dp.bodies[b].r * dm.bodies[b].r.transpose())) / (2.0 * h);
            assert!(
                (w_fd - d.joints[ji].jw[slot]).norm() < 1e-8,
                "joint {} coord {c} angular",
                jt.name
            );
            // Velocity of the M origin due to q̇_c, minus the parent's contribution (zero:
            // the parent does not move when only this joint's coordinate changes).
            let v_fd = (dp.joints[ji].origin - dm.joints[ji].origin) / (2.0 * h);
            assert!(
                (v_fd - d.joints[ji].jv[slot]).norm() < 1e-8,
                "joint {} coord {c} linear {v_fd} vs {}",
                jt.name,
                d.joints[ji].jv[slot]
            );
        }
    }
}

/// Kane's equations with analytic partial velocities: τ_c = Σ_b (∂v_b/∂q̇_c)·m_b(a_b − g) +
/// (∂ω_b/∂q̇_c)·(I_b α_b + ω_b × I_b ω_b) − Σ_loads (∂v_p/∂q̇_c)·f + (∂ω/∂q̇_c)·t.
/// This sums over bodies directly (no inward recursion), so it checks the RNEA's inward pass.
fn kane(m: &OsimModel, d: &Dynamics, loads: &[AppliedLoad], c: usize) -> f64 {
    let ji = m.coordinates[c].joint;
    let slot = m.joints[ji]
        .coordinates
        .iter()
        .position(|&x| x == c)
        .unwrap();
    let (jw, jv, o) = (
        d.joints[ji].jw[slot],
        d.joints[ji].jv[slot],
        d.joints[ji].origin,
    );
    // Bodies in the subtree of joint ji.
    let mut in_sub = vec![false; m.bodies.len()];
    in_sub[m.joints[ji].child_body] = true;
    for jt in &m.joints[ji + 1..] {
        if in_sub[jt.parent_body] {
            in_sub[jt.child_body] = true;
        }
    }
    let mut tau = 0.0;
    for (b, body) in m.bodies.iter().enumerate() {
        if !in_sub[b] {
            continue;
        }
        let s = &d.bodies[b];
        let rc = s.r * body.com;
        let cpos = s.p + rc;
        let a_c = s.a + s.alpha.cross(&rc) + s.w.cross(&s.w.cross(&rc));
        let ig = s.r * body.inertia * s.r.transpose();
        let pv = jv + jw.cross(&(cpos - o));
        tau += pv.dot(&(body.mass * (a_c - m.gravity)))
            + jw.dot(&(ig * s.alpha + s.w.cross(&(ig * s.w))));
    }
    for l in loads {
        if in_sub[l.body] {
            tau -= (jv + jw.cross(&(l.point - o))).dot(&l.force) + jw.dot(&l.torque);
        }
    }
    tau
}

#[test]
fn rnea_equals_kane_with_analytic_partials() {
    let Some(m) = gait_model() else { return };
    let n = m.coordinates.len();
    let calcn = m.body_index("calcn_r").unwrap();
    let toes = m.body_index("toes_l").unwrap();
    let loads = [
        AppliedLoad {
            body: calcn,
            force: Vector3::new(80.0, 700.0, -20.0),
            point: Vector3::new(0.4, 0.0, 0.1),
            torque: Vector3::new(0.0, 5.0, 0.0),
        },
        AppliedLoad {
            body: toes,
            force: Vector3::new(-30.0, 200.0, 10.0),
            point: Vector3::new(0.9, 0.0, -0.1),
            torque: Vector3::new(0.0, -2.0, 0.0),
        },
    ];
    let mut d = Dynamics::new(&m);
    let mut tau = vec![0.0; n];
    for seed in [0.31, 0.77, 1.9] {
        let (q, qd, qdd) = test_state(n, seed);
        d.kinematics(&q, &qd, &qdd);
        d.inverse_dynamics(&loads, &mut tau);
        for c in 0..n {
            let k = kane(&m, &d, &loads, c);
            assert!(
                (tau[c] - k).abs() <= 1e-9 * (1.0 + k.abs()),
                "{}: rnea {} kane {}",
                m.coordinates[c].name,
                tau[c],
                k
            );
        }
    }
}

/// Lagrange's equations from energies only (positions → FD velocities), an independent route:
/// τ = d/dt ∂L/∂q̇ − ∂L/∂q with L = T − V evaluated by finite differences of the position-level
/// forward kinematics. Agreement is limited by the nested differences: ~5e-4 relative on the
/// knee (piecewise-cubic SimmSpline coupling), tolerance 1e-3 relative.
#[test]
fn rnea_equals_lagrangian_finite_differences() {
    let Some(m) = gait_model() else { return };
    let n = m.coordinates.len();
    let mut d = Dynamics::new(&m);
    let zeros = vec![0.0; n];
    // Kinetic + potential energy from positions only: velocities by central differences.
    let mut lagr = |q: &[f64], qd: &[f64]| -> f64 {
        let e = 1e-5;
        let qp: Vec<f64> = (0..n).map(|i| q[i] + e * qd[i]).collect();
        let qm: Vec<f64> = (0..n).map(|i| q[i] - e * qd[i]).collect();
        d.kinematics(&qp, &zeros, &zeros);
        let bp: Vec<_> = d.bodies.clone();
        d.kinematics(&qm, &zeros, &zeros);
        let bm: Vec<_> = d.bodies.clone();
        d.kinematics(q, &zeros, &zeros);
        let mut l = 0.0;
        for (b, body) in m.bodies.iter().enumerate().skip(1) {
            let cp = bp[b].point(&body.com);
            let cm = bm[b].point(&body.com);
            let v = (cp - cm) / (2.0 * e);
            let w = rot_log(&(bp[b].r * bm[b].r.transpose())) / (2.0 * e);
            let ig = d.bodies[b].r * body.inertia * d.bodies[b].r.transpose();
            let c = d.bodies[b].point(&body.com);
            l += 0.5 * body.mass * v.norm_squared()
                + 0.5 * w.dot(&(ig * w))
                + body.mass * m.gravity.dot(&c);
        }
        l
    };
    let (q, qd, qdd) = test_state(n, 0.77);
    let h = 1e-4;
    let mut tau_l = vec![0.0; n];
    for c in 0..n {
        // ∂L/∂q̇_c along the trajectory at t = ±h, then d/dt by central difference.
        let mut dldqd = |t: f64| {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect();
            let ut: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
            let mut a = ut.clone();
            let mut b = ut.clone();
            a[c] += h;
            b[c] -= h;
            (lagr(&qt, &a) - lagr(&qt, &b)) / (2.0 * h)
        };
        let ddt = (dldqd(h) - dldqd(-h)) / (2.0 * h);
        let mut qa = q.clone();
        let mut qb = q.clone();
        qa[c] += h;
        qb[c] -= h;
        let dldq = (lagr(&qa, &qd) - lagr(&qb, &qd)) / (2.0 * h);
        tau_l[c] = ddt - dldq;
    }
    let mut dd = Dynamics::new(&m);
    dd.kinematics(&q, &qd, &qdd);
    let mut tau = vec![0.0; n];
    dd.inverse_dynamics(&[], &mut tau);
    for c in 0..n {
        assert!(
            (tau[c] - tau_l[c]).abs() < 1e-3 * (1.0 + tau[c].abs()),
            "{}: rnea {} lagrange {}",
            m.coordinates[c].name,
            tau[c],
            tau_l[c]
        );
    }
}
