//! Branched planar trees with a free root (flight), ground contacts (support) and attached
//! joints: the natural and projection formulations against each other and against momentum
//! balances computed by hand.

use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{natural, projection, Contact, JointLoads, PointKinematics, PointLoad, SegmentKinematics};
use myodyn_model::planar::{InertiaSpec, MassSpec, PlanarSpec, RootMode, SegmentSpec};
use myodyn_model::PlanarModel;

#[allow(clippy::too_many_arguments)]
fn seg(name: &str, prox: &str, dist: &str, parent: Option<&str>, m: f64, c: [f64; 2], j: f64, l: f64, attach: Option<[f64; 2]>) -> SegmentSpec {
    SegmentSpec {
        name: name.into(),
        joint: format!("{name}_joint"),
        proximal: prox.into(),
        distal: dist.into(),
        parent: parent.map(Into::into),
        mass: MassSpec::Kg(m),
        com: c[0],
        com_perp: c[1],
        inertia: InertiaSpec::KgM2(j),
        length: Some(l),
        attach,
    }
}

/// trunk (root segment, H → neck), thigh–shank–foot from H, an arm attached to the trunk at a
/// point that is not a trunk landmark, a head on the trunk's distal landmark.
fn body(root: RootMode) -> PlanarModel {
    PlanarSpec {
        name: "tree".into(),
        root_landmark: "H".into(),
        root,
        segments: vec![
            seg("trunk", "H", "N", None, 30.0, [0.55, 0.05], 1.4, 0.55, None),
            seg("thigh", "H", "K", Some("trunk"), 8.0, [0.43, 0.0], 0.12, 0.42, None),
            seg("shank", "K", "A", Some("thigh"), 3.5, [0.43, -0.02], 0.05, 0.42, None),
            seg("foot", "A", "T", Some("shank"), 1.0, [0.5, 0.1], 0.005, 0.2, None),
            seg("arm", "S", "W", Some("trunk"), 4.0, [0.45, 0.0], 0.1, 0.6, Some([0.92, 0.12])),
            seg("head", "N", "V", Some("trunk"), 5.0, [0.5, 0.0], 0.03, 0.22, None),
        ],
        gravity: 9.81,
    }
    .resolve(70.0, &[1.0; 6])
    .unwrap()
}

fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407) | 1;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % 100_000) as f64 / 100_000.0 - 0.5
    }
}

fn random_state(m: &PlanarModel, seed: u64) -> RigidState {
    let mut r = rng(seed);
    let n = m.n_segments();
    RigidState {
        root: [[r(), 1.0 + r()], [2.0 * r(), 2.0 * r()], [10.0 * r(), 10.0 * r()]],
        theta: (0..n).map(|_| 6.0 * r()).collect(),
        omega: (0..n).map(|_| 8.0 * r()).collect(),
        alpha: (0..n).map(|_| 60.0 * r()).collect(),
    }
}

fn kin(m: &PlanarModel, st: &RigidState) -> (PointKinematics, SegmentKinematics) {
    let mut pk = PointKinematics::zeros(m.points.len());
    point_kinematics(m, st, &mut pk);
    let mut sk = SegmentKinematics::zeros(m.n_segments());
    sk.fill_from_points(m, &pk);
    (pk, sk)
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |a, b| a.max(b.abs()))
}

#[test]
fn attached_joint_on_a_prescribed_tree_agrees() {
    let m = body(RootMode::Prescribed);
    assert_eq!(m.attachments().len(), 1);
    for seed in 0..100 {
        let st = random_state(&m, seed);
        let (pk, sk) = kin(&m, &st);
        let load = [PointLoad { segment: 3, force: [80.0, 900.0], point: [pk.r[4][0], pk.r[4][1] - 0.05], moment: 1.0 }];
        let mut a = JointLoads::zeros(6);
        let mut b = JointLoads::zeros(6);
        natural::inverse_dynamics(&m, &mut natural::NaturalData::new(&m), &pk, &load, &mut a).unwrap();
        projection::inverse_dynamics(&m, &mut projection::ProjectionData::new(&m), &sk, &load, &mut b).unwrap();
        let st_ = max_abs(b.torque.iter().copied());
        let sr = max_abs(b.reaction.iter().flatten().copied());
        for i in 0..6 {
            assert!((a.torque[i] - b.torque[i]).abs() <= 1e-9 * st_, "seed {seed} torque {i}: {} vs {}", a.torque[i], b.torque[i]);
            for c in 0..2 {
                assert!((a.reaction[i][c] - b.reaction[i][c]).abs() <= 1e-9 * sr, "seed {seed} reaction {i}");
            }
        }
    }
}

/// Total external force minus rate of linear momentum, and the moment about the root point of
/// external forces minus the rate of angular momentum about it, by hand.
fn momentum_residual(m: &PlanarModel, sk: &SegmentKinematics, root: [f64; 2], loads: &[PointLoad]) -> [f64; 3] {
    let mut r = [0.0; 3];
    for (i, s) in m.segments.iter().enumerate() {
        let c = [sk.p[i][0] - root[0], sk.p[i][1] - root[1]];
        let f = [-s.mass * sk.pdd[i][0], -s.mass * (sk.pdd[i][1] + m.gravity)];
        r[0] += f[0];
        r[1] += f[1];
        r[2] += c[0] * f[1] - c[1] * f[0] - s.inertia * sk.pdd[i][2];
    }
    for l in loads {
        let d = [l.point[0] - root[0], l.point[1] - root[1]];
        r[0] += l.force[0];
        r[1] += l.force[1];
        r[2] += d[0] * l.force[1] - d[1] * l.force[0] + l.moment;
    }
    r
}

#[test]
fn flight_torques_agree_in_the_kinetic_energy_metric_and_residuals_are_the_momentum_balance() {
    // Random kinematics are not a possible flight (they violate the momentum balance): both
    // formulations must project them the same way (seed 000 eq. 10) and report the same
    // residuals, equal to the momentum balance by hand.
    let m = body(RootMode::Free);
    for seed in 0..100 {
        let st = random_state(&m, 1000 + seed);
        let (pk, sk) = kin(&m, &st);
        let mut a = JointLoads::zeros(6);
        let mut b = JointLoads::zeros(6);
        natural::inverse_dynamics(&m, &mut natural::NaturalData::new(&m), &pk, &[], &mut a).unwrap();
        projection::inverse_dynamics(&m, &mut projection::ProjectionData::new(&m), &sk, &[], &mut b).unwrap();
        let st_ = max_abs(b.torque.iter().copied());
        for i in 0..6 {
            assert!((a.torque[i] - b.torque[i]).abs() <= 1e-8 * st_, "seed {seed} torque {i}: {} vs {}", a.torque[i], b.torque[i]);
        }
        let want = momentum_residual(&m, &sk, pk.r[0], &[]);
        let scale = max_abs(want.iter().copied());
        for c in 0..3 {
            assert!((a.residual[c] - want[c]).abs() <= 1e-9 * scale, "natural residual {c}: {:?} vs {want:?}", a.residual);
            assert!((b.residual[c] - want[c]).abs() <= 1e-9 * scale, "projection residual {c}: {:?} vs {want:?}", b.residual);
        }
    }
}

#[test]
fn support_phase_contact_reaction_closes_the_balance_and_formulations_agree() {
    let m = body(RootMode::Free);
    for seed in 0..100 {
        let st = random_state(&m, 5000 + seed);
        let (pk, sk) = kin(&m, &st);
        let contact = [Contact { segment: 3, point: pk.r[3] }]; // flat foot: reaction about the ankle
        let mut a = JointLoads::zeros(6);
        let mut b = JointLoads::zeros(6);
        natural::inverse_dynamics_with_contacts(&m, &mut natural::NaturalData::new(&m), &pk, &[], &contact, &mut a).unwrap();
        projection::inverse_dynamics_with_contacts(&m, &mut projection::ProjectionData::new(&m), &sk, &[], &contact, &mut b).unwrap();
        let st_ = max_abs(b.torque.iter().copied());
        for i in 0..6 {
            assert!((a.torque[i] - b.torque[i]).abs() <= 1e-9 * st_, "seed {seed} torque {i}");
        }
        let sc = max_abs(b.contact[0].iter().copied());
        for c in 0..3 {
            assert!((a.contact[0][c] - b.contact[0][c]).abs() <= 1e-9 * sc, "seed {seed} contact {c}");
        }
        // the computed ground reaction, applied as a measured load, leaves no residual and the
        // same torques (an independent route through the flight equations)
        let r = b.contact[0];
        let load = [PointLoad { segment: 3, force: [r[0], r[1]], point: contact[0].point, moment: r[2] }];
        let mut c = JointLoads::zeros(6);
        projection::inverse_dynamics(&m, &mut projection::ProjectionData::new(&m), &sk, &load, &mut c).unwrap();
        assert!(max_abs(c.residual.iter().copied()) <= 1e-9 * sc, "residual {:?}", c.residual);
        for i in 0..6 {
            assert!((c.torque[i] - b.torque[i]).abs() <= 1e-9 * st_, "seed {seed} torque {i} via load");
        }
        let want = momentum_residual(&m, &sk, pk.r[0], &load);
        assert!(max_abs(want.iter().copied()) <= 1e-9 * sc);
    }
}

#[test]
fn contacts_on_a_prescribed_root_are_refused() {
    let m = body(RootMode::Prescribed);
    let st = random_state(&m, 3);
    let (pk, sk) = kin(&m, &st);
    let mut out = JointLoads::zeros(6);
    let c = [Contact { segment: 3, point: pk.r[3] }];
    let e = projection::inverse_dynamics_with_contacts(&m, &mut projection::ProjectionData::new(&m), &sk, &[], &c, &mut out).unwrap_err();
    assert!(e.to_string().contains("unknowns"), "{e}");
    assert!(natural::inverse_dynamics_with_contacts(&m, &mut natural::NaturalData::new(&m), &pk, &[], &c, &mut out).is_err());
}
