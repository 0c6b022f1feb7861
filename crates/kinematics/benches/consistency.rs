//! Criterion bench: kinematic consistency of a planar 4-point chain (per frame cost = total / frames).
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_kinematics::*;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let nf = 1000;
    let l = [0.42, 0.40, 0.15];
    let mut pts = vec![Vec::with_capacity(nf); 4];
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

criterion_group!(benches, bench);
criterion_main!(benches);
