//! Criterion benches: zero-lag filtering of 10^5 samples, residual analysis of one signal.
use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_signal::*;
use std::hint::black_box;

fn signal(n: usize, fs: f64) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            (2.0 * std::f64::consts::PI * 1.1 * t).sin()
                + 0.01 * ((i * 7919 % 1000) as f64 / 500.0 - 1.0)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let x = signal(100_000, 1000.0);
    for order in [2usize, 8] {
        let mut f = SosFiltFilt::butter_lowpass(order, 6.0, 1000.0).unwrap();
        let mut out = vec![0.0; x.len()];
        c.bench_function(
            &format!("sosfiltfilt 1e5 samples order {order} (reused filter)"),
            |b| b.iter(|| f.apply(black_box(&x), &mut out).unwrap()),
        );
        c.bench_function(
            &format!("lowpass_zero_lag 1e5 samples order {order}"),
            |b| b.iter(|| lowpass_zero_lag(black_box(&x), 1000.0, 6.0, order).unwrap()),
        );
    }
    let y = signal(1000, 100.0);
    c.bench_function("residual_analysis 1000 samples, 200 cut-offs", |b| {
        b.iter(|| residual_analysis(black_box(&y), 100.0, &ResidualOptions::default()).unwrap())
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
