//! Load sharing: KKT conditions checked here, agreement with Clarabel, infeasibility decided by
//! the independent LP, pseudo-inverse, min-max, warm starts, and the muscle-level engine on leg9.
#![allow(clippy::needless_range_loop)]
use crate::common;
use common::Rng;
use myodyn_muscle::leg9::leg9_poses;
use myodyn_muscle::sharing::lp;
use myodyn_muscle::sharing::{power_cost, Criterion, FrameResult, LoadSharing, Reserves};
use myodyn_muscle::{leg9, Leg9Scale, Outcome, Problem, SharingOptions, Workspace};

struct Owned {
    k: usize,
    n: usize,
    ng: usize,
    a: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    w: Vec<f64>,
}

impl Owned {
    fn prob(&self) -> Problem<'_> {
        Problem {
            k: self.k,
            n: self.n,
            ng: self.ng,
            a: &self.a,
            g: &self.g,
            b: &self.b,
            lb: &self.lb,
            ub: &self.ub,
            w: &self.w,
            n_main: self.n,
        }
    }
}

/// Random problem shaped like a muscle problem: moment arms × forces; feasible by construction
/// when `scale_b` ≤ 1 (b = A x* + G y* with x* inside the bounds).
fn random_problem(rng: &mut Rng, k: usize, n: usize, ng: usize, scale_b: f64) -> Owned {
    let a: Vec<f64> = (0..k * n).map(|_| rng.uniform(-60.0, 60.0)).collect();
    let g: Vec<f64> = (0..k * ng).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let lb: Vec<f64> = (0..n)
        .map(|_| {
            if rng.uniform(0.0, 1.0) < 0.3 {
                rng.uniform(0.0, 0.1)
            } else {
                0.0
            }
        })
        .collect();
    let ub: Vec<f64> = lb.iter().map(|l| l + rng.uniform(0.3, 1.0)).collect();
    let w: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 3.0)).collect();
    let xs: Vec<f64> = (0..n).map(|j| rng.uniform(lb[j], ub[j])).collect();
    let ys: Vec<f64> = (0..ng).map(|_| rng.uniform(-50.0, 50.0)).collect();
    let b: Vec<f64> = (0..k)
        .map(|i| {
            let s: f64 = (0..n).map(|j| a[i * n + j] * xs[j]).sum::<f64>()
                + (0..ng).map(|j| g[i * ng + j] * ys[j]).sum::<f64>();
            s * scale_b
        })
        .collect();
    Owned {
        k,
        n,
        ng,
        a,
        g,
        b,
        lb,
        ub,
        w,
    }
}

/// KKT conditions checked from the returned (x, y, μ), independent of the solver's word.
fn check_kkt(p: &Problem, pw: f64, x: &[f64], y: &[f64], mu: &[f64]) {
    assert!(
        p.residual(x, y) <= 1e-8,
        "equations: residual {}",
        p.residual(x, y)
    );
    for j in 0..p.n {
        assert!(
            x[j] >= p.lb[j] && x[j] <= p.ub[j],
            "bounds at {j}: {} ∉ [{}, {}]",
            x[j],
            p.lb[j],
            p.ub[j]
        );
    }
    let vmax = (0..p.n)
        .map(|j| {
            (0..p.k)
                .map(|i| (p.a[i * p.n + j] * mu[i]).abs())
                .sum::<f64>()
        })
        .fold(1.0f64, f64::max);
    let tol = 1e-9 * vmax;
    for c in 0..p.ng {
        let s: f64 = (0..p.k).map(|i| p.g[i * p.ng + c] * mu[i]).sum();
        let mag: f64 = (0..p.k)
            .map(|i| (p.g[i * p.ng + c] * mu[i]).abs())
            .sum::<f64>()
            .max(1.0);
        assert!(s.abs() <= 1e-9 * mag, "Gᵀμ [{c}] = {s}");
    }
    for j in 0..p.n {
        let v: f64 = (0..p.k).map(|i| p.a[i * p.n + j] * mu[i]).sum();
        let grad = pw * p.w[j] * x[j].powf(pw - 1.0);
        let s = grad - v;
        let at_lb = x[j] <= p.lb[j];
        let at_ub = x[j] >= p.ub[j];
        if at_lb && !at_ub {
            assert!(s >= -tol, "dual sign at lb, j={j}: {s}");
        } else if at_ub && !at_lb {
            assert!(s <= tol, "dual sign at ub, j={j}: {s}");
        } else if !at_lb && !at_ub {
            assert!(
                s.abs() <= tol.max(1e-9 * grad.abs()),
                "stationarity j={j}: {s}"
            );
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-300)
}

#[test]
fn power_costs_match_clarabel_and_kkt_hold() {
    let mut rng = Rng(0xfeed_beef);
    let mut ws = Workspace::new();
    let opts = SharingOptions {
        warm_start: false,
        ..Default::default()
    };
    let (mut worst_cost, mut worst_x, mut count) = (0.0f64, 0.0f64, 0);
    for &(k, n, ng) in &[(3, 9, 0), (3, 9, 2), (10, 18, 0), (8, 14, 5)] {
        for &pw in &[2.0, 3.0, 2.5] {
            for _ in 0..15 {
                let o = random_problem(&mut rng, k, n, ng, 1.0);
                let p = o.prob();
                let mut x = vec![0.0; n];
                let mut y = vec![0.0; ng];
                let out = ws.solve_power(&p, pw, &opts, &mut x, &mut y).unwrap();
                assert!(
                    matches!(out, Outcome::Solved { .. }),
                    "{out:?} (k={k}, n={n}, p={pw})"
                );
                check_kkt(&p, pw, &x, &y, ws.multipliers());
                let (xr, _yr, cr) = lp::reference_power(&p, pw)
                    .unwrap()
                    .expect("clarabel solves it");
                let c = power_cost(&o.w, &x, pw);
                worst_cost = worst_cost.max(rel(c, cr));
                assert!(rel(c, cr) < 1e-6, "cost {c} vs clarabel {cr}");
                let xm = x.iter().fold(1.0f64, |m, v| m.max(v.abs()));
                let dx = x
                    .iter()
                    .zip(&xr)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
                    / xm;
                worst_x = worst_x.max(dx);
                assert!(
                    dx < 1e-6,
                    "x differs from clarabel by {dx} (k={k}, n={n}, ng={ng}, p={pw})"
                );
                count += 1;
            }
        }
    }
    println!("{count} problems: worst relative cost diff {worst_cost:e}, worst x diff {worst_x:e}");
}

#[test]
fn infeasible_frames_are_decided_by_the_lp() {
    let mut rng = Rng(7);
    let mut ws = Workspace::new();
    let opts = SharingOptions::default();
    let (mut n_inf, mut n_ok) = (0, 0);
    for i in 0..60 {
        // Scale b beyond what the bounds allow for about half of the problems.
        let scale = if i % 2 == 0 {
            1.0
        } else {
            rng.uniform(1.5, 20.0)
        };
        let o = random_problem(&mut rng, 3, 9, if i % 3 == 0 { 1 } else { 0 }, scale);
        let p = o.prob();
        let mut x = vec![0.0; p.n];
        let mut y = vec![0.0; p.ng];
        let out = ws.solve_power(&p, 3.0, &opts, &mut x, &mut y).unwrap();
        let f = lp::feasibility(&p).unwrap();
        let thr = opts.feasibility_tolerance * p.b.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        match &out {
            Outcome::Solved { .. } => {
                assert!(f.l1 <= thr, "solved but LP says residual {}", f.l1);
                n_ok += 1;
            }
            Outcome::Infeasible { residual_torque } => {
                assert!(f.l1 > thr);
                let r1: f64 = residual_torque.iter().map(|r| r.abs()).sum();
                assert!(rel(r1, f.l1) < 1e-5, "{r1} vs {}", f.l1);
                for j in 0..p.n {
                    assert!(x[j] >= p.lb[j] && x[j] <= p.ub[j]);
                }
                n_inf += 1;
            }
            other => panic!("unexpected {other:?} (LP l1 = {})", f.l1),
        }
        // Min-max on the same problem (zero lower bounds → simplex fast path) agrees with the LP.
        let lb0 = vec![0.0; p.n];
        let p0 = Problem { lb: &lb0, ..p };
        let f0 = lp::feasibility(&p0).unwrap();
        let out = ws.solve_minmax(&p0, &opts, &mut x, &mut y).unwrap();
        match out {
            Outcome::Solved { .. } => {
                assert!(f0.l1 <= thr);
                assert!(p0.residual(&x, &y) <= 1e-8);
            }
            Outcome::Infeasible { .. } => assert!(f0.l1 > thr),
            other => panic!("min-max: unexpected {other:?}"),
        }
    }
    println!("{n_ok} solved, {n_inf} infeasible");
    assert!(n_inf >= 10 && n_ok >= 25);
}

#[test]
fn warm_start_over_smooth_sequence_matches_cold() {
    let mut rng = Rng(99);
    let o = random_problem(&mut rng, 3, 9, 0, 0.5);
    let mut warm = Workspace::new();
    let mut cold = Workspace::new();
    let ow = SharingOptions::default();
    let oc = SharingOptions {
        warm_start: false,
        ..Default::default()
    };
    let (mut it_w, mut it_c) = (0, 0);
    for f in 0..100 {
        let t = f as f64 * 0.02;
        let b: Vec<f64> =
            o.b.iter()
                .enumerate()
                .map(|(i, v)| v * (1.0 + 0.3 * (t + i as f64).sin()))
                .collect();
        let p = Problem { b: &b, ..o.prob() };
        let (mut xw, mut xc) = (vec![0.0; 9], vec![0.0; 9]);
        let ow_out = warm.solve_power(&p, 2.0, &ow, &mut xw, &mut []).unwrap();
        let oc_out = cold.solve_power(&p, 2.0, &oc, &mut xc, &mut []).unwrap();
        if let (Outcome::Solved { iterations: a }, Outcome::Solved { iterations: c }) =
            (&ow_out, &oc_out)
        {
            it_w += a;
            it_c += c;
            for (a, c) in xw.iter().zip(&xc) {
                assert!((a - c).abs() < 1e-9);
            }
            check_kkt(&p, 2.0, &xw, &[], warm.multipliers());
        } else {
            assert_eq!(
                std::mem::discriminant(&ow_out),
                std::mem::discriminant(&oc_out)
            );
        }
    }
    println!("Newton iterations over 100 frames: warm {it_w}, cold {it_c}");
    assert!(it_w <= it_c);
}

#[test]
fn pseudo_inverse_matches_nalgebra_and_reports_failures() {
    let mut rng = Rng(3);
    let mut ws = Workspace::new();
    let opts = SharingOptions::default();
    let (mut solved, mut failed, mut first_try) = (0, 0, 0);
    for _ in 0..200 {
        let o = random_problem(&mut rng, 3, 9, 0, 1.0);
        let p = o.prob();
        let mut x = vec![0.0; 9];
        let out = ws.solve_pseudo_inverse(&p, &opts, &mut x, &mut []).unwrap();
        match out {
            Outcome::Solved { iterations } => {
                solved += 1;
                assert!(p.residual(&x, &[]) <= 1e-8);
                assert!(x.iter().all(|v| *v >= 0.0));
                if iterations == 1 {
                    // Untouched H⁺b equals nalgebra's SVD pseudo-inverse solution.
                    first_try += 1;
                    let a = nalgebra::DMatrix::from_row_slice(3, 9, &o.a);
                    let b = nalgebra::DVector::from_column_slice(&o.b);
                    let xr = a.pseudo_inverse(1e-14).unwrap() * b;
                    for j in 0..9 {
                        assert!((x[j] - xr[j]).abs() < 1e-9 * (1.0 + xr[j].abs()));
                    }
                }
            }
            Outcome::PseudoInverseFailed { residual_torque } => {
                failed += 1;
                let r = residual_torque.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                assert!(r > 1e-8);
                assert!((r - p.residual(&x, &[])).abs() < 1e-9 * (1.0 + r));
            }
            other => panic!("{other:?}"),
        }
    }
    println!("pseudo-inverse: {solved} solved ({first_try} without clipping), {failed} failed");
    assert!(solved > 0 && failed > 0);
}

#[test]
fn minmax_is_optimal_by_independent_bisection_check() {
    let mut rng = Rng(11);
    let mut ws = Workspace::new();
    let opts = SharingOptions::default();
    for _ in 0..20 {
        let mut o = random_problem(&mut rng, 3, 9, 0, 0.5);
        o.lb.iter_mut().for_each(|l| *l = 0.0);
        o.ub.iter_mut().for_each(|u| *u = 1.0);
        let p = o.prob();
        let mut x = vec![0.0; 9];
        let out = ws.solve_minmax(&p, &opts, &mut x, &mut []).unwrap();
        assert!(out.is_solved(), "{out:?}");
        assert!(p.residual(&x, &[]) <= 1e-8);
        let t = x.iter().fold(0.0f64, |m, v| m.max(*v));
        assert!(x.iter().all(|v| *v >= 0.0 && *v <= 1.0));
        // Same optimum as Clarabel's LP.
        let c = lp::minmax(&p).unwrap().unwrap();
        assert!(
            (c.t - t).abs() < 1e-7 * t.max(1e-3),
            "t = {t}, clarabel {}",
            c.t
        );
        // Independent: the feasibility LP with every upper bound at t(1 − 1e-5) must fail.
        let ub: Vec<f64> = vec![t * (1.0 - 1e-5); 9];
        let f = lp::feasibility(&Problem { ub: &ub, ..p }).unwrap();
        assert!(
            f.l1 > 1e-9,
            "a smaller maximum is feasible: t = {t}, l1 = {}",
            f.l1
        );
        // And the p = 2 optimum has a maximum ≥ t.
        let mut x2 = vec![0.0; 9];
        ws.reset();
        ws.solve_power(&p, 2.0, &opts, &mut x2, &mut []).unwrap();
        assert!(x2.iter().fold(0.0f64, |m, v| m.max(*v)) >= t - 1e-9);
    }
}

#[test]
fn malformed_problems_are_errors_not_panics() {
    let mut ws = Workspace::new();
    let opts = SharingOptions::default();
    let a = [1.0, 2.0];
    let ok = Problem {
        k: 1,
        n: 2,
        ng: 0,
        a: &a,
        g: &[],
        b: &[1.0],
        lb: &[0.0, 0.0],
        ub: &[1.0, 1.0],
        w: &[1.0, 1.0],
        n_main: 2,
    };
    let mut x = [0.0; 2];
    assert!(ws
        .solve_power(&ok, 2.0, &opts, &mut x, &mut [])
        .unwrap()
        .is_solved());
    let e = ws
        .solve_power(
            &Problem {
                b: &[1.0, 2.0],
                ..ok
            },
            2.0,
            &opts,
            &mut x,
            &mut [],
        )
        .unwrap_err();
    assert!(e.to_string().contains("b has 2 entries, expected 1"), "{e}");
    assert!(ws
        .solve_power(
            &Problem {
                lb: &[-1.0, 0.0],
                ..ok
            },
            2.0,
            &opts,
            &mut x,
            &mut []
        )
        .is_err());
    assert!(ws
        .solve_power(
            &Problem {
                w: &[0.0, 1.0],
                ..ok
            },
            2.0,
            &opts,
            &mut x,
            &mut []
        )
        .is_err());
    assert!(ws
        .solve_power(
            &Problem {
                a: &[f64::NAN, 1.0],
                ..ok
            },
            2.0,
            &opts,
            &mut x,
            &mut []
        )
        .is_err());
    assert!(ws.solve_power(&ok, 1.0, &opts, &mut x, &mut []).is_err());
    assert!(ws
        .solve_power(&ok, 2.0, &opts, &mut [0.0; 3], &mut [])
        .is_err());
    // Rank-deficient G.
    let g = [1.0, 2.0, 2.0, 4.0];
    let a2 = [1.0, 0.0, 0.0, 1.0];
    let pg = Problem {
        k: 2,
        n: 2,
        ng: 2,
        a: &a2,
        g: &g,
        b: &[1.0, 1.0],
        lb: &[0.0; 2],
        ub: &[1.0; 2],
        w: &[1.0; 2],
        n_main: 2,
    };
    assert!(ws
        .solve_power(&pg, 2.0, &opts, &mut x, &mut [0.0; 2])
        .is_err());
}

fn leg_frame(
    hip: f64,
    knee: f64,
    ankle: f64,
) -> (myodyn_muscle::MuscleSet, Vec<f64>, Vec<f64>, Vec<f64>) {
    let set = leg9(Leg9Scale::model()).unwrap();
    let poses = leg9_poses(&Leg9Scale::model(), [0.0, 0.9], 0.0, hip, knee, ankle);
    let mut arms = vec![0.0; 27];
    set.moment_arms(&poses, &mut arms).unwrap();
    let l: Vec<f64> = set
        .muscles
        .iter()
        .map(|m| m.path.length(&poses).unwrap())
        .collect();
    (set, arms, l, vec![0.0; 9])
}

#[test]
fn leg9_all_criteria_meet_joint_equations() {
    let (set, arms, l, v) = leg_frame(0.3, -0.5, 0.1);
    // Stance-like torques (N·m): hip extension, knee extension, plantarflexion.
    let tau = [-40.0, 35.0, -60.0];
    for crit in [
        Criterion::PseudoInverse,
        Criterion::CubicStress { hill: false },
        Criterion::CubicStress { hill: true },
        Criterion::Activation { exponent: 2.0 },
        Criterion::Activation { exponent: 3.0 },
        Criterion::MinMax,
    ] {
        for reserves in [None, Some(Reserves::default())] {
            let mut ls = LoadSharing::new(crit, SharingOptions::default(), reserves).unwrap();
            let mut out = FrameResult::default();
            ls.solve_frame(&set, &arms, &l, &v, &tau, &mut out).unwrap();
            assert!(
                out.outcome.is_solved(),
                "{crit:?} {reserves:?}: {:?}",
                out.outcome
            );
            for i in 0..3 {
                let s: f64 = (0..9).map(|j| arms[i * 9 + j] * out.forces[j]).sum::<f64>()
                    + out.reserve_torques[i];
                assert!(
                    (s - tau[i]).abs() < 1e-8,
                    "{crit:?}: joint {i}: {s} vs {}",
                    tau[i]
                );
            }
            assert!(
                out.forces.iter().all(|f| *f >= -1e-12),
                "{crit:?}: {:?}",
                out.forces
            );
            if !matches!(crit, Criterion::PseudoInverse) {
                assert!(out
                    .activations
                    .iter()
                    .all(|a| (-1e-12..=1.0 + 1e-12).contains(a)));
                // Reserves are far costlier than muscles: barely used when muscles suffice.
                assert!(
                    out.reserve_torques.iter().all(|r| r.abs() < 1.0),
                    "{crit:?}: {:?}",
                    out.reserve_torques
                );
            }
            if matches!(
                crit,
                Criterion::Activation { .. } | Criterion::CubicStress { .. }
            ) {
                let p = ls.last_problem(3);
                let pw = match crit {
                    Criterion::Activation { exponent } => exponent,
                    _ => 3.0,
                };
                check_kkt(&p, pw, ls.last_x(), &[], ls.workspace().multipliers());
            }
        }
    }
}

#[test]
fn leg9_impossible_torque_is_infeasible_and_reserves_rescue_it() {
    let (set, arms, l, v) = leg_frame(0.0, -0.2, 0.0);
    let tau = [0.0, 0.0, -5000.0];
    let mut ls = LoadSharing::new(
        Criterion::Activation { exponent: 2.0 },
        SharingOptions::default(),
        None,
    )
    .unwrap();
    let mut out = FrameResult::default();
    ls.solve_frame(&set, &arms, &l, &v, &tau, &mut out).unwrap();
    let Outcome::Infeasible { residual_torque } = &out.outcome else {
        panic!("{:?}", out.outcome)
    };
    assert!(residual_torque[2] < -1000.0, "{residual_torque:?}");
    let mut ls = LoadSharing::new(
        Criterion::Activation { exponent: 2.0 },
        SharingOptions::default(),
        Some(Reserves::default()),
    )
    .unwrap();
    ls.solve_frame(&set, &arms, &l, &v, &tau, &mut out).unwrap();
    assert!(out.outcome.is_solved());
    assert!(out.reserve_torques[2] < -1000.0);
}
