//! Per-frame inverse dynamics with all joint reactions, leg3, both formulations.
//! Peer figure (issue 2): Pinocchio's C++ RNEA, 0.92 µs per frame on an equivalent 5-DOF leg,
//! without reactions.
use std::hint::black_box;
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_dynamics::planar::rigid::{point_kinematics, RigidState};
use myodyn_dynamics::planar::{natural, projection, JointLoads, PointKinematics, PointLoad, SegmentKinematics};
use myodyn_model::builtin::leg3_spec;

fn bench(c: &mut Criterion) {
    let m = leg3_spec().resolve(70.0, &[0.42, 0.43, 0.2]).unwrap();
    let st = RigidState {
        root: [[0.1, 0.9], [0.5, 0.1], [1.0, -2.0]],
        theta: vec![-1.2, -1.9, 0.1],
        omega: vec![2.0, -3.0, 1.0],
        alpha: vec![10.0, -20.0, 5.0],
    };
    let mut pk = PointKinematics::zeros(4);
    point_kinematics(&m, &st, &mut pk);
    let mut sk = SegmentKinematics::zeros(3);
    sk.fill_from_points(&m, &pk);
    let load = [PointLoad { segment: 2, force: [50.0, 700.0], point: [pk.r[3][0] - 0.05, 0.0], moment: 0.0 }];
    let mut out = JointLoads::zeros(3);
    let mut nd = natural::NaturalData::new(&m);
    let mut pd = projection::ProjectionData::new(&m);
    c.bench_function("leg3 inverse dynamics + reactions, natural", |b| {
        b.iter(|| natural::inverse_dynamics(&m, &mut nd, black_box(&pk), black_box(&load), &mut out).unwrap())
    });
    c.bench_function("leg3 inverse dynamics + reactions, projection", |b| {
        b.iter(|| projection::inverse_dynamics(&m, &mut pd, black_box(&sk), black_box(&load), &mut out).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
