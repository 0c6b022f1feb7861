//! Per-frame load-sharing and geometry benchmarks.
//!
//! Run: `CARGO_TARGET_DIR=… cargo bench -p myodyn-muscle --features bench --bench sharing -- --warm-up-time 1 --measurement-time 3`
use criterion::{criterion_group, criterion_main, Criterion as Bench};
use myodyn_muscle::leg9::leg9_poses;
use myodyn_muscle::sharing::{Criterion, FrameResult, LoadSharing};
use myodyn_muscle::{
    leg9, BodyPose, BodyVel, Leg9Scale, MuscleSet, Problem, SharingOptions, Workspace,
};
use std::hint::black_box;

const FRAMES: usize = 200;

struct Frame {
    arms: Vec<f64>,
    l: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
}

fn gait_poses(scale: &Leg9Scale, t: f64) -> [BodyPose; 4] {
    let w = 2.0 * std::f64::consts::PI;
    leg9_poses(
        scale,
        [t, 0.9],
        0.05 * (w * t).sin(),
        0.3 * (w * t).sin(),
        -0.6 + 0.5 * (w * t + 1.0).sin(),
        0.15 * (w * t + 2.0).sin(),
    )
}

/// Smooth gait-like frames whose torques come from a smooth activation pattern (feasible).
fn frames(set: &MuscleSet) -> Vec<Frame> {
    let scale = Leg9Scale::model();
    let dt = 0.01;
    (0..FRAMES)
        .map(|f| {
            let t = f as f64 * dt;
            let poses = gait_poses(&scale, t);
            let pp = gait_poses(&scale, t + 1e-6);
            let pm = gait_poses(&scale, t - 1e-6);
            let mut arms = vec![0.0; 27];
            set.moment_arms(&poses, &mut arms).unwrap();
            let l: Vec<f64> = set
                .muscles
                .iter()
                .map(|m| m.path.length(&poses).unwrap())
                .collect();
            let v: Vec<f64> = set
                .muscles
                .iter()
                .map(|m| (m.path.length(&pp).unwrap() - m.path.length(&pm).unwrap()) / 2e-6)
                .collect();
            let act: Vec<f64> = (0..9)
                .map(|j| 0.2 + 0.15 * (6.0 * t + j as f64).sin())
                .collect();
            let tau: Vec<f64> = (0..3)
                .map(|i| {
                    (0..9)
                        .map(|j| {
                            let (fa, fp) = set.muscles[j]
                                .hill
                                .rigid_tendon_force(l[j], v[j])
                                .unwrap_or((0.0, 0.0));
                            arms[i * 9 + j] * (act[j] * fa + fp)
                        })
                        .sum()
                })
                .collect();
            Frame { arms, l, v, tau }
        })
        .collect()
}

fn bench_leg9(c: &mut Bench) {
    let set = leg9(Leg9Scale::model()).unwrap();
    let fr = frames(&set);
    for (name, crit) in [
        (
            "leg9 9x3 activation p=2",
            Criterion::Activation { exponent: 2.0 },
        ),
        (
            "leg9 9x3 activation p=3",
            Criterion::Activation { exponent: 3.0 },
        ),
        (
            "leg9 9x3 cubic stress",
            Criterion::CubicStress { hill: false },
        ),
        (
            "leg9 9x3 cubic stress hill",
            Criterion::CubicStress { hill: true },
        ),
        ("leg9 9x3 pseudo-inverse", Criterion::PseudoInverse),
        ("leg9 9x3 min-max", Criterion::MinMax),
    ] {
        let mut ls = LoadSharing::new(crit, SharingOptions::default(), None).unwrap();
        let mut out = FrameResult::default();
        let mut f = 0;
        let mut failed = 0usize;
        c.bench_function(name, |b| {
            b.iter(|| {
                let fr = &fr[f % FRAMES];
                f += 1;
                ls.solve_frame(&set, &fr.arms, &fr.l, &fr.v, &fr.tau, &mut out)
                    .unwrap();
                if !out.outcome.is_solved() {
                    failed += 1;
                }
                black_box(&out.forces);
            })
        });
        eprintln!("{name}: {failed} unsolved frame solves");
        assert!(
            failed == 0 || matches!(crit, Criterion::PseudoInverse),
            "{name}: {failed} unsolved frames"
        );
    }
}

fn bench_18x10(c: &mut Bench) {
    // 18 variables, 10 equations, smooth sequence; feasible by construction.
    let (k, n) = (10, 18);
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let a: Vec<f64> = (0..k * n).map(|_| 100.0 * (rnd() - 0.5)).collect();
    let phase: Vec<f64> = (0..n).map(|_| 6.0 * rnd()).collect();
    let bs: Vec<Vec<f64>> = (0..FRAMES)
        .map(|f| {
            let t = f as f64 * 0.01;
            let x: Vec<f64> = (0..n)
                .map(|j| 0.3 + 0.2 * (4.0 * t + phase[j]).sin())
                .collect();
            (0..k)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect()
        })
        .collect();
    let lb = vec![0.0; n];
    let ub = vec![1.0; n];
    let w = vec![1.0; n];
    for p in [2.0, 3.0] {
        let mut ws = Workspace::new();
        let opts = SharingOptions::default();
        let mut x = vec![0.0; n];
        let mut f = 0;
        c.bench_function(&format!("18x10 power p={p}"), |bch| {
            bch.iter(|| {
                let b = &bs[f % FRAMES];
                f += 1;
                let prob = Problem {
                    k,
                    n,
                    ng: 0,
                    a: &a,
                    g: &[],
                    b,
                    lb: &lb,
                    ub: &ub,
                    w: &w,
                    n_main: n,
                };
                let o = ws.solve_power(&prob, p, &opts, &mut x, &mut []).unwrap();
                assert!(o.is_solved());
                black_box(&x);
            })
        });
    }
}

fn bench_18x10_minmax(c: &mut Bench) {
    let (k, n) = (10, 18);
    let mut s = 0x0123_4567_89ab_cdefu64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let a: Vec<f64> = (0..k * n).map(|_| 100.0 * (rnd() - 0.5)).collect();
    let phase: Vec<f64> = (0..n).map(|_| 6.0 * rnd()).collect();
    let bs: Vec<Vec<f64>> = (0..FRAMES)
        .map(|f| {
            let t = f as f64 * 0.01;
            let x: Vec<f64> = (0..n)
                .map(|j| 0.3 + 0.2 * (4.0 * t + phase[j]).sin())
                .collect();
            (0..k)
                .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
                .collect()
        })
        .collect();
    let (lb, ub, w) = (vec![0.0; n], vec![1.0; n], vec![1.0; n]);
    let mut ws = Workspace::new();
    let opts = SharingOptions::default();
    let mut x = vec![0.0; n];
    let mut f = 0;
    c.bench_function("18x10 min-max", |bch| {
        bch.iter(|| {
            let b = &bs[f % FRAMES];
            f += 1;
            let prob = Problem {
                k,
                n,
                ng: 0,
                a: &a,
                g: &[],
                b,
                lb: &lb,
                ub: &ub,
                w: &w,
                n_main: n,
            };
            let o = ws.solve_minmax(&prob, &opts, &mut x, &mut []).unwrap();
            assert!(o.is_solved());
            black_box(&x);
        })
    });
}

fn bench_geometry(c: &mut Bench) {
    let set = leg9(Leg9Scale::model()).unwrap();
    let poses = gait_poses(&Leg9Scale::model(), 0.3);
    let vels = [
        BodyVel {
            origin: [1.0, 0.1],
            omega: 0.5,
        },
        BodyVel {
            origin: [1.0, 0.1],
            omega: 2.0,
        },
        BodyVel {
            origin: [1.2, 0.0],
            omega: -3.0,
        },
        BodyVel {
            origin: [0.8, 0.3],
            omega: 1.0,
        },
    ];
    let coms: Vec<[f64; 2]> = poses.iter().map(|p| p.point([0.1, 0.0])).collect();
    let mut arms = vec![0.0; 27];
    let mut cols = vec![0.0; 9 * 12];
    c.bench_function(
        "leg9 geometry: 9 lengths+velocities, 27 moment arms, 9 B columns",
        |b| {
            b.iter(|| {
                let mut s = 0.0;
                for (j, m) in set.muscles.iter().enumerate() {
                    let k = m.path.kinematics(black_box(&poses), &vels).unwrap();
                    s += k.length + k.velocity;
                    m.path
                        .b_column(&poses, &coms, &mut cols[j * 12..(j + 1) * 12])
                        .unwrap();
                }
                set.moment_arms(&poses, &mut arms).unwrap();
                black_box((s, &arms, &cols));
            })
        },
    );
}

criterion_group!(
    benches,
    bench_leg9,
    bench_18x10,
    bench_18x10_minmax,
    bench_geometry
);
criterion_main!(benches);
