//! Per-frame inverse dynamics on body12 (10 segments, 12 DOF), both formulations: flight (free
//! root, seed 000 eq. 10 with the residuals) and support (one ground contact, eq. 11).
//! Peer figure (issue 6): Pinocchio's C++ RNEA, 2.36 µs per frame on an equivalent 12-DOF planar
//! model without reactions.
//!
//! `CARGO_TARGET_DIR=... cargo bench -p myodyn-analysis --features bench --bench body12_id -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_analysis::jump::{contact_for, ContactMode};
use myodyn_dynamics::planar::{natural, projection, JointLoads};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let (m, pk, sk) = myodyn_analysis::kernels::body12_bench_state().unwrap();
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
