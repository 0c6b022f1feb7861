//! Criterion bench of the kinematic-consistency step.
//!
//! * planar 4-point chain, 1000 frames (the original bench);
//! * per frame, the constraint structures of the two body44 examples (synthetic squat-like
//!   motion, 3 mm marker noise): the jump's lower body (18 points, 33 distances: rigid pelvis of
//!   6, thigh and shank triangles, rigid feet) and the walk's (17 points, 28 distances), fast
//!   Schur route and the dense reference route;
//! * whole runs of the jump structure at 100, 1,000 and 10,000 frames (cost per frame should be
//!   flat).
//!
//! Per-frame cost = reported time / frames.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use myodyn_kinematics::*;
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

fn planar(c: &mut Criterion) {
    let nf = 1000;
    let l = [0.42, 0.40, 0.15];
    let mut pts: Vec<Vec<[f64; 2]>> = (0..4).map(|_| Vec::with_capacity(nf)).collect();
    for f in 0..nf {
        let t = f as f64 / 100.0;
        let q = [-1.57 + 0.4 * t.sin(), -1.6 + 0.5 * t.cos(), 0.1 * t.sin()];
        let mut p = [1.2 * t, 0.9];
        pts[0].push(p);
        for s in 0..3 {
            // deterministic pseudo-noise of a few mm
            let e = 0.004 * (((f * 31 + s * 17) % 97) as f64 / 48.5 - 1.0);
            p = [p[0] + l[s] * q[s].cos(), p[1] + l[s] * q[s].sin()];
            pts[s + 1].push([p[0] + e, p[1] - e]);
        }
    }
    let links = [Link::new(0, 1), Link::new(1, 2), Link::new(2, 3)];
    c.bench_function("make_consistent planar 4-point chain, 1000 frames", |b| {
        b.iter(|| {
            make_consistent(black_box(&pts), &links, &[], &ConsistencyOptions::default()).unwrap()
        })
    });
}

fn per_frame(c: &mut Criterion) {
    let mut g = c.benchmark_group("consistency per frame");
    g.sample_size(10);
    for (name, with_t12) in [("jump 18 points 33 distances", true), ("walk 17 points 28 distances", false)] {
        let nf = 200;
        let (pts, links, bodies) = common::legs_problem(nf, 0.003, 17, with_t12);
        g.throughput(Throughput::Elements(nf as u64));
        g.bench_function(BenchmarkId::new("schur", name), |b| {
            b.iter(|| {
                make_consistent(black_box(&pts), &links, &bodies, &ConsistencyOptions::default())
                    .unwrap()
            })
        });
        // the reference costs ~30 ms per frame: a few frames only
        let few: Vec<Vec<[f64; 3]>> = pts.iter().map(|p| p[..5].to_vec()).collect();
        let dense = ConsistencyOptions {
            solver: ConsistencySolver::DensePinv,
            ..ConsistencyOptions::default()
        };
        g.throughput(Throughput::Elements(5));
        g.bench_function(BenchmarkId::new("dense reference", name), |b| {
            b.iter(|| make_consistent(black_box(&few), &links, &bodies, &dense).unwrap())
        });
    }
    g.finish();
}

fn whole_runs(c: &mut Criterion) {
    let mut g = c.benchmark_group("consistency whole run, jump structure");
    g.sample_size(10);
    for nf in [100usize, 1_000, 10_000] {
        let (pts, links, bodies) = common::legs_problem(nf, 0.003, 23, true);
        g.throughput(Throughput::Elements(nf as u64));
        g.bench_with_input(BenchmarkId::from_parameter(nf), &nf, |b, _| {
            b.iter(|| {
                make_consistent(black_box(&pts), &links, &bodies, &ConsistencyOptions::default())
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group!(benches, planar, per_frame, whole_runs);
criterion_main!(benches);
