//! Per-frame inverse dynamics on body12 (10 segments, 12 DOF), both formulations: flight (free
//! root, seed 000 eq. 10 with the residuals) and support (one ground contact, eq. 11).
//! Peer figure (issue 6): Pinocchio's C++ RNEA, 2.36 µs per frame on an equivalent 12-DOF planar
//! model without reactions.
//!
//! `CARGO_TARGET_DIR=... cargo bench -p myodyn-analysis --features bench --bench body12_id -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_analysis::jump::{contact_for, ContactMode};
use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{natural, projection, JointLoads, PointKinematics, SegmentKinematics};
use myodyn_model::builtin::body12_spec_scaled;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let m = body12_spec_scaled(1.78, [0.97, 0.06]).resolve(74.0, &[1.0; 10]).unwrap();
    let st = RigidState {
        root: [[0.1, 1.0], [0.2, 2.0], [1.0, -3.0]],
        theta: (0..10).map(|i| 0.3 * i as f64 - 1.2).collect(),
        omega: (0..10).map(|i| 0.5 - 0.1 * i as f64).collect(),
        alpha: (0..10).map(|i| 3.0 - 0.7 * i as f64).collect(),
    };
    let mut pk = PointKinematics::zeros(m.points.len());
    point_kinematics(&m, &st, &mut pk);
    let mut sk = SegmentKinematics::zeros(10);
    sk.fill_from_points(&m, &pk);
    let contact = [contact_for(ContactMode::FlatFoot, &sk)];
    let mut out = JointLoads::zeros(10);
    let mut pd = projection::ProjectionData::new(&m);
    let mut nd = natural::NaturalData::new(&m);
    c.bench_function("body12_flight_projection", |b| b.iter(|| projection::inverse_dynamics(&m, &mut pd, black_box(&sk), &[], &mut out).unwrap()));
    c.bench_function("body12_flight_natural", |b| b.iter(|| natural::inverse_dynamics(&m, &mut nd, black_box(&pk), &[], &mut out).unwrap()));
    c.bench_function("body12_support_projection", |b| b.iter(|| projection::inverse_dynamics_with_contacts(&m, &mut pd, black_box(&sk), &[], &contact, &mut out).unwrap()));
    c.bench_function("body12_support_natural", |b| b.iter(|| natural::inverse_dynamics_with_contacts(&m, &mut nd, black_box(&pk), &[], &contact, &mut out).unwrap()));
}

criterion_group!(benches, bench);
criterion_main!(benches);
