//! Benchmarks: pendulum 1.2 s with DOPRI5 at rtol = atol = 1e-6 (the forward-dynamics span of
//! issue 5), and Van der Pol μ = 1000 / Robertson with RODAS4.

use criterion::{criterion_group, criterion_main, Criterion};
use myodyn_ode::*;
use std::hint::black_box;

#[path = "../tests/common/leg.rs"]
#[allow(dead_code)]
mod leg;

struct Pendulum;
impl OdeSystem for Pendulum {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = -9.81 / 0.5 * y[0].sin();
        Ok(())
    }
}

struct VanDerPol;
impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = 1000.0 * (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

struct Robertson;
impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        dy[2] = 3e7 * y[1] * y[1];
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

fn benches(c: &mut Criterion) {
    let opts = Dopri5Options::with_tol(1e-6, 1e-6);
    let s = solve_dopri5(
        &mut Pendulum,
        0.0,
        &[1.2, 0.0],
        1.2,
        &opts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    eprintln!("pendulum 1.2 s, DOPRI5 rtol=atol=1e-6: {:?}", s.stats);
    let mut st = Dopri5::new(2, opts.clone()).unwrap();
    c.bench_function("dopri5_pendulum_1.2s_tol1e-6_stepper", |b| {
        b.iter(|| {
            st.init(&mut Pendulum, 0.0, black_box(&[1.2, 0.0]), 1.2)
                .unwrap();
            while !st.step(&mut Pendulum).unwrap() {}
            black_box(st.y()[0])
        })
    });
    c.bench_function("dopri5_pendulum_1.2s_tol1e-6_solve", |b| {
        b.iter(|| {
            let s = solve_dopri5(
                &mut Pendulum,
                0.0,
                black_box(&[1.2, 0.0]),
                1.2,
                &opts,
                &mut SolveConfig::default(),
            )
            .unwrap();
            black_box(s.y_final[0])
        })
    });

    let y0 = [leg::PHI0[0], leg::PHI0[1], leg::PHI0[2], 0.0, 0.0, 0.0];
    let s = solve_dopri5(
        &mut leg::Leg3,
        0.0,
        &y0,
        1.2,
        &opts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    eprintln!("3-segment leg 1.2 s, DOPRI5 rtol=atol=1e-6: {:?}", s.stats);
    let mut st6 = Dopri5::new(6, opts.clone()).unwrap();
    c.bench_function("dopri5_leg3_1.2s_tol1e-6_stepper", |b| {
        b.iter(|| {
            st6.init(&mut leg::Leg3, 0.0, black_box(&y0), 1.2).unwrap();
            while !st6.step(&mut leg::Leg3).unwrap() {}
            black_box(st6.y()[0])
        })
    });

    let ropts = Rodas4Options::with_tol(1e-6, 1e-6);
    let s = solve_rodas4(
        &mut VanDerPol,
        0.0,
        &[2.0, 0.0],
        3000.0,
        &ropts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    eprintln!(
        "van der pol mu=1000, [0, 3000], RODAS4 rtol=atol=1e-6: {:?}",
        s.stats
    );
    let mut rs = Rodas4::new(2, ropts.clone()).unwrap();
    c.bench_function("rodas4_vdp1000_3000s_tol1e-6", |b| {
        b.iter(|| {
            rs.init(&mut VanDerPol, 0.0, black_box(&[2.0, 0.0]), 3000.0)
                .unwrap();
            while !rs.step(&mut VanDerPol).unwrap() {}
            black_box(rs.y()[0])
        })
    });
    let r3 = Rodas4Options::with_tol(1e-6, vec![1e-12, 1e-16, 1e-12]);
    let s = solve_rodas4(
        &mut Robertson,
        0.0,
        &[1.0, 0.0, 0.0],
        4e5,
        &r3,
        &mut SolveConfig::default(),
    )
    .unwrap();
    eprintln!("robertson [0, 4e5], RODAS4 rtol=1e-6: {:?}", s.stats);
    let mut rr = Rodas4::new(3, r3).unwrap();
    c.bench_function("rodas4_robertson_4e5_tol1e-6", |b| {
        b.iter(|| {
            rr.init(&mut Robertson, 0.0, black_box(&[1.0, 0.0, 0.0]), 4e5)
                .unwrap();
            while !rr.step(&mut Robertson).unwrap() {}
            black_box(rr.y()[0])
        })
    });
}

criterion_group!(ode, benches);
criterion_main!(ode);
