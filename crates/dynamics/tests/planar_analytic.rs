//! Both planar formulations against each other and against analytic cases: single and double
//! pendulum under gravity, static equilibrium with a known load, and the work–energy balance.

use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{natural, power_terms, projection, JointLoads, PointKinematics, PointLoad, SegmentKinematics};
use myodyn_model::planar::{InertiaSpec, MassSpec, PlanarSpec, RootMode, SegmentSpec};
use myodyn_model::PlanarModel;

#[allow(clippy::too_many_arguments, reason = "one argument per column of a segment table")]
fn seg(name: &str, joint: &str, prox: &str, dist: &str, parent: Option<&str>, m: f64, c: f64, j: f64, l: f64) -> SegmentSpec {
    SegmentSpec {
        name: name.into(),
        joint: joint.into(),
        proximal: prox.into(),
        distal: dist.into(),
        parent: parent.map(Into::into),
        mass: MassSpec::Kg(m),
        com: c,
        com_perp: 0.0,
        inertia: InertiaSpec::KgM2(j),
        length: Some(l),
        attach: None,
    }
}

fn model(segs: Vec<SegmentSpec>, root: RootMode) -> PlanarModel {
    let n = segs.len();
    PlanarSpec { name: "test".into(), root_landmark: "o".into(), root, segments: segs, gravity: 9.81 }
        .resolve(70.0, &vec![1.0; n])
        .unwrap()
}

struct Both {
    nat: JointLoads,
    proj: JointLoads,
    sk: SegmentKinematics,
}

fn solve_both(m: &PlanarModel, st: &RigidState, loads: &[PointLoad]) -> Both {
    let mut pk = PointKinematics::zeros(m.points.len());
    point_kinematics(m, st, &mut pk);
    let mut sk = SegmentKinematics::zeros(m.n_segments());
    sk.fill_from_points(m, &pk);
    let mut nat = JointLoads::zeros(m.n_segments());
    let mut proj = JointLoads::zeros(m.n_segments());
    natural::inverse_dynamics(m, &mut natural::NaturalData::new(m), &pk, loads, &mut nat).unwrap();
    projection::inverse_dynamics(m, &mut projection::ProjectionData::new(m), &sk, loads, &mut proj).unwrap();
    Both { nat, proj, sk }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn single_pendulum_matches_analytic_torque_and_reaction() {
    let (m, c, j, l) = (3.0, 0.4, 0.05, 0.8);
    let md = model(vec![seg("bar", "pin", "o", "tip", None, m, c, j, l)], RootMode::Prescribed);
    let (th, w, al) = (-1.1, 2.3, -4.0);
    let st = RigidState { root: [[0.2, 1.0], [0.0; 2], [0.0; 2]], theta: vec![th], omega: vec![w], alpha: vec![al] };
    let b = solve_both(&md, &st, &[]);
    // τ = I_O α + m g r cos θ (moment about the fixed pivot, gravity along −y)
    let r = c * l;
    let tau = (j + m * r * r) * al + m * 9.81 * r * th.cos();
    // reaction = m a_C − m g
    let ax = -r * (th.sin() * al + th.cos() * w * w);
    let ay = r * (th.cos() * al - th.sin() * w * w);
    let rx = m * ax;
    let ry = m * ay + m * 9.81;
    for out in [&b.nat, &b.proj] {
        assert!(close(out.torque[0], tau, 1e-12 * tau.abs().max(1.0)), "{} vs {tau}", out.torque[0]);
        assert!(close(out.reaction[0][0], rx, 1e-11) && close(out.reaction[0][1], ry, 1e-11), "{:?}", out.reaction[0]);
    }
}

#[test]
fn double_pendulum_matches_lagrange_equations() {
    // Two uniform-ish links hanging from a fixed pivot; torques from the Lagrangian equations in
    // absolute angles (independent derivation from both formulations).
    let (m1, c1, j1, l1) = (2.0, 0.45, 0.04, 0.5);
    let (m2, c2, j2, l2) = (1.2, 0.3, 0.02, 0.4);
    let md = model(
        vec![seg("upper", "shoulder", "o", "e", None, m1, c1, j1, l1), seg("lower", "elbow", "e", "w", Some("upper"), m2, c2, j2, l2)],
        RootMode::Prescribed,
    );
    let (t1, t2, w1, w2, a1, a2) = (-0.7, -1.9, 1.5, -2.2, 3.0, -1.0);
    let st = RigidState { root: [[0.0; 2], [0.0; 2], [0.0; 2]], theta: vec![t1, t2], omega: vec![w1, w2], alpha: vec![a1, a2] };
    let b = solve_both(&md, &st, &[]);
    let g = 9.81;
    let (r1, r2) = (c1 * l1, c2 * l2);
    // generalized forces Q_i in absolute angles: Q1 = τ1 − τ2, Q2 = τ2
    let q1 = (j1 + m1 * r1 * r1 + m2 * l1 * l1) * a1 + m2 * l1 * r2 * ((t1 - t2).cos() * a2 + (t1 - t2).sin() * w2 * w2)
        + (m1 * r1 + m2 * l1) * g * t1.cos();
    let q2 = (j2 + m2 * r2 * r2) * a2 + m2 * l1 * r2 * ((t1 - t2).cos() * a1 - (t1 - t2).sin() * w1 * w1) + m2 * r2 * g * t2.cos();
    let tau2 = q2;
    let tau1 = q1 + tau2;
    for out in [&b.nat, &b.proj] {
        assert!(close(out.torque[0], tau1, 1e-11), "{} vs {tau1}", out.torque[0]);
        assert!(close(out.torque[1], tau2, 1e-11), "{} vs {tau2}", out.torque[1]);
    }
}

#[test]
fn static_leg_with_known_load_balances() {
    // A 3-segment chain at rest with a vertical load under the last segment: statics by hand.
    let md = model(
        vec![
            seg("thigh", "hip", "o", "k", None, 7.0, 0.43, 0.1, 0.42),
            seg("shank", "knee", "k", "a", Some("thigh"), 3.2, 0.43, 0.04, 0.41),
            seg("foot", "ankle", "a", "t", Some("shank"), 1.0, 0.5, 0.004, 0.2),
        ],
        RootMode::Prescribed,
    );
    let th = vec![-1.2, -1.8, 0.1];
    let st = RigidState { root: [[0.0, 0.9], [0.0; 2], [0.0; 2]], theta: th.clone(), omega: vec![0.0; 3], alpha: vec![0.0; 3] };
    let mut pk = PointKinematics::zeros(4);
    point_kinematics(&md, &st, &mut pk);
    let cop = [pk.r[3][0] - 0.05, pk.r[3][1] - 0.08];
    let load = PointLoad { segment: 2, force: [30.0, 400.0], point: cop, moment: 1.5 };
    let b = solve_both(&md, &st, &[load]);
    let g = 9.81;
    // ankle: moment about the ankle of the foot's weight and the load, balanced by τ_ankle
    let a = pk.r[2];
    let cf = b.sk.p[2];
    let cross = |r: [f64; 2], f: [f64; 2]| r[0] * f[1] - r[1] * f[0];
    let tau_a = -(cross([cf[0] - a[0], cf[1] - a[1]], [0.0, -g]) + cross([cop[0] - a[0], cop[1] - a[1]], load.force) + load.moment);
    let r_a = [-load.force[0], 1.0 * g - load.force[1]];
    for out in [&b.nat, &b.proj] {
        assert!(close(out.torque[2], tau_a, 1e-10), "{} vs {tau_a}", out.torque[2]);
        assert!(close(out.reaction[2][0], r_a[0], 1e-10) && close(out.reaction[2][1], r_a[1], 1e-10));
        // hip reaction balances all weights and the load
        let w = (7.0 + 3.2 + 1.0) * g;
        assert!(close(out.reaction[0][0], -30.0, 1e-10) && close(out.reaction[0][1], w - 400.0, 1e-10));
    }
}

fn random_leg_state(seed: u64) -> (PlanarModel, RigidState) {
    let mut s = seed;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 10_000) as f64 / 10_000.0 - 0.5
    };
    let md = model(
        vec![
            seg("thigh", "hip", "o", "k", None, 7.0 + rnd(), 0.43 + 0.1 * rnd(), 0.1 + 0.02 * rnd(), 0.42),
            seg("shank", "knee", "k", "a", Some("thigh"), 3.2, 0.43, 0.04, 0.41 + 0.05 * rnd()),
            seg("foot", "ankle", "a", "t", Some("shank"), 1.0, 0.5 + 0.1 * rnd(), 0.004, 0.2),
        ],
        RootMode::Prescribed,
    );
    let st = RigidState {
        root: [[rnd(), 0.9 + rnd()], [rnd(), rnd()], [5.0 * rnd(), 5.0 * rnd()]],
        theta: vec![-1.57 + rnd(), -1.57 + rnd(), 0.2 * rnd()],
        omega: vec![5.0 * rnd(), 5.0 * rnd(), 5.0 * rnd()],
        alpha: vec![40.0 * rnd(), 40.0 * rnd(), 40.0 * rnd()],
    };
    (md, st)
}

#[test]
fn formulations_agree_on_random_rigid_states() {
    for seed in 1..200u64 {
        let (md, st) = random_leg_state(seed * 7919);
        let mut pk = PointKinematics::zeros(4);
        point_kinematics(&md, &st, &mut pk);
        let load = PointLoad { segment: 2, force: [50.0, 700.0], point: [pk.r[3][0] - 0.1, pk.r[3][1] - 0.06], moment: -2.0 };
        let b = solve_both(&md, &st, &[load]);
        let scale_t = b.proj.torque.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let scale_r = b.proj.reaction.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..3 {
            assert!((b.nat.torque[i] - b.proj.torque[i]).abs() <= 1e-9 * scale_t, "seed {seed} joint {i}");
            for c in 0..2 {
                assert!((b.nat.reaction[i][c] - b.proj.reaction[i][c]).abs() <= 1e-9 * scale_r, "seed {seed} reaction {i}");
            }
        }
    }
}

#[test]
fn work_energy_balance_on_a_smooth_motion() {
    // d(T+V)/dt = joint power + root reaction power + ground reaction power at the material point
    // under the CoP (not dCoP/dt). Check with a central difference of the energy along a smooth
    // motion: error O(h²).
    let (md, _) = random_leg_state(42);
    let motion = |t: f64| {
        let th = [-1.5 + 0.4 * (2.0 * t).sin(), -1.7 + 0.5 * (3.0 * t).sin(), 0.1 + 0.3 * (1.5 * t).cos()];
        let w = [0.8 * (2.0 * t).cos(), 1.5 * (3.0 * t).cos(), -0.45 * (1.5 * t).sin()];
        let a = [-1.6 * (2.0 * t).sin(), -4.5 * (3.0 * t).sin(), -0.675 * (1.5 * t).cos()];
        let root = [[0.1 * t, 0.9 + 0.02 * (4.0 * t).sin()], [0.1, 0.08 * (4.0 * t).cos()], [0.0, -0.32 * (4.0 * t).sin()]];
        RigidState { root, theta: th.to_vec(), omega: w.to_vec(), alpha: a.to_vec() }
    };
    // a ground load whose point of application moves along the foot (like a CoP)
    let load_at = |pk: &PointKinematics, t: f64| {
        let f = 0.3 + 0.4 * t;
        let a = pk.r[2];
        let b = pk.r[3];
        PointLoad { segment: 2, force: [40.0 * t, 600.0], point: [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]) - 0.05], moment: 0.5 }
    };
    let energy = |t: f64| {
        let st = motion(t);
        let mut pk = PointKinematics::zeros(4);
        point_kinematics(&md, &st, &mut pk);
        let load = load_at(&pk, t);
        let b = solve_both(&md, &st, &[load]);
        (power_terms(&md, &b.sk, &[load], &b.proj, st.root[1]), power_terms(&md, &b.sk, &[load], &b.nat, st.root[1]))
    };
    for &t in &[0.1, 0.37, 0.8] {
        let h = 1e-4;
        let (ep, _) = energy(t + h);
        let (em, _) = energy(t - h);
        let de = ((ep.kinetic + ep.potential) - (em.kinetic + em.potential)) / (2.0 * h);
        let (p, pn) = energy(t);
        for pt in [p, pn] {
            let power = pt.joint + pt.root + pt.external;
            assert!((power - de).abs() < 1e-5 * de.abs().max(10.0), "t={t}: power {power} vs dE/dt {de}");
        }
    }
}
