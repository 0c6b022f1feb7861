//! Tests of the stiff integrator RODAS4.

use crate::common;
use common::*;
use myodyn_ode::*;

/// Fixed steps: global error falls by 2^4 when h is halved (checks the coefficient set).
#[test]
fn fourth_order_convergence_with_fixed_steps() {
    let run = |h: f64| {
        let mut sys = FnSystem::new(1, |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -y[0] + t.sin();
            Ok(())
        });
        let opts = Rodas4Options {
            h0: Some(h),
            h_max: h,
            ..Rodas4Options::with_tol(1e-3, 1e6)
        };
        let sol = solve_rodas4(
            &mut sys,
            0.0,
            &[1.0],
            2.0,
            &opts,
            &mut SolveConfig::default(),
        )
        .unwrap();
        assert_eq!(sol.stats.rejected_steps, 0);
        let t = 2.0f64;
        (sol.y_final[0] - (1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos()))).abs()
    };
    let (e1, e2) = (run(0.1), run(0.05));
    let order = (e1 / e2).log2();
    assert!(
        (order - 4.0).abs() < 0.35,
        "observed order {order} (errors {e1:e}, {e2:e})"
    );
}

/// y' = −1000 (y − cos t) − sin t, y = cos t: stiff; RODAS4 takes far fewer steps than the
/// explicit method, whose step is bounded by its stability region (|hλ| ≲ 3.3).
#[test]
fn stiff_linear_problem_needs_few_steps() {
    let mk = || {
        FnSystem::new(1, |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -1000.0 * (y[0] - t.cos()) - t.sin();
            Ok(())
        })
    };
    let tol = 1e-6;
    let r = solve_rodas4(
        &mut mk(),
        0.0,
        &[1.0],
        10.0,
        &Rodas4Options::with_tol(tol, tol),
        &mut SolveConfig::default(),
    )
    .unwrap();
    let d = solve_dopri5(
        &mut mk(),
        0.0,
        &[1.0],
        10.0,
        &Dopri5Options::with_tol(tol, tol),
        &mut SolveConfig::default(),
    )
    .unwrap();
    // Global error: this Prothero–Robinson-type problem shows the order reduction of
    // Rosenbrock methods in the stiff limit (Hairer & Wanner II, Sec. IV.15), so allow a larger
    // multiple of the tolerance than for non-stiff problems.
    let err = (0..r.len())
        .map(|k| (r.y_at(k)[0] - r.t[k].cos()).abs())
        .fold(0.0, f64::max);
    assert!(err < 30.0 * tol, "max error {err:e}");
    eprintln!(
        "stiff linear: rodas4 {} steps / {} rhs, dopri5 {} steps / {} rhs",
        r.stats.accepted_steps,
        r.stats.rhs_evaluations,
        d.stats.accepted_steps,
        d.stats.rhs_evaluations
    );
    assert!(r.stats.accepted_steps * 5 < d.stats.accepted_steps);
    assert!(r.stats.accepted_steps < 500);
}

fn robertson_case(analytic: bool, rtol: f64) -> f64 {
    let (_h, rows) = read_golden("robertson_radau.csv");
    let te: Vec<f64> = rows.iter().map(|r| num(&r[0])).collect();
    let mut sys = Robertson { analytic };
    let opts = Rodas4Options::with_tol(rtol, vec![1e-6 * rtol, 1e-10 * rtol, 1e-6 * rtol]);
    let mut cfg = SolveConfig {
        t_eval: Some(&te),
        ..Default::default()
    };
    let sol = solve_rodas4(
        &mut sys,
        0.0,
        &[1.0, 0.0, 0.0],
        *te.last().unwrap(),
        &opts,
        &mut cfg,
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for (k, r) in rows.iter().enumerate() {
        for i in 0..3 {
            let ex = num(&r[i + 1]);
            worst = worst.max((sol.y_at(k)[i] - ex).abs() / ex.abs());
        }
        // Mass conservation y1 + y2 + y3 = 1 (linear invariant, kept by any RK/Rosenbrock
        // method up to rounding and the finite-difference Jacobian).
        let s: f64 = sol.y_at(k).iter().sum();
        assert!((s - 1.0).abs() < 1e-12, "mass {s}");
    }
    eprintln!("robertson analytic={analytic} rtol={rtol:e}: {} steps, {} rhs, {} jac, max rel error {worst:e}",
        sol.stats.accepted_steps, sol.stats.rhs_evaluations, sol.stats.jacobian_evaluations);
    worst
}

#[test]
fn robertson_matches_radau_reference() {
    let e6 = robertson_case(false, 1e-6);
    let e9 = robertson_case(false, 1e-9);
    let e9a = robertson_case(true, 1e-9);
    assert!(e6 < 1e-4, "{e6:e}");
    assert!(e9 < 1e-7, "{e9:e}");
    assert!(e9a < 1e-7, "{e9a:e}");
    assert!(e9 < e6 / 30.0);
}

fn vdp_case(rtol: f64) -> (f64, Stats) {
    let (_h, rows) = read_golden("vdp1000_radau.csv");
    let te: Vec<f64> = rows.iter().map(|r| num(&r[0])).collect();
    let mut sys = VanDerPol { mu: 1000.0 };
    let mut cfg = SolveConfig {
        t_eval: Some(&te),
        ..Default::default()
    };
    let opts = Rodas4Options::with_tol(rtol, rtol);
    let sol = solve_rodas4(&mut sys, 0.0, &[2.0, 0.0], 3000.0, &opts, &mut cfg).unwrap();
    let mut worst: f64 = 0.0;
    for (k, r) in rows.iter().enumerate() {
        worst = worst.max((sol.y_at(k)[0] - num(&r[1])).abs());
    }
    eprintln!(
        "vdp mu=1000 rtol={rtol:e}: {} steps ({} rejected), {} rhs, max |y1 error| {worst:e}",
        sol.stats.accepted_steps, sol.stats.rejected_steps, sol.stats.rhs_evaluations
    );
    (worst, sol.stats)
}

/// Van der Pol μ = 1000 over [0, 3000] (almost two relaxation periods of ≈ 1614). Errors in
/// y1 at the reference times (none of them on a fast transition).
#[test]
fn van_der_pol_mu1000_matches_radau_reference() {
    let (e6, s6) = vdp_case(1e-6);
    let (e9, _) = vdp_case(1e-9);
    assert!(e6 < 1e-3, "{e6:e}");
    assert!(e9 < 1e-6, "{e9:e}");
    assert!(s6.accepted_steps < 5000, "{s6:?}");
}

#[test]
fn dense_output_and_events_on_stiff_problem() {
    // Decay to the slow manifold y ≈ cos t; event when y crosses 0 (t = π/2 + kπ shifted by
    // O(1/1000)). The exact solution is cos t + (y0 − 1) e^{−1000 t}.
    let mut sys = FnSystem::new(1, |t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = -1000.0 * (y[0] - t.cos()) - t.sin();
        Ok(())
    });
    let tol = 1e-9;
    let mut cfg = SolveConfig {
        events: vec![Event::new(|_t, y: &[f64]| y[0])
            .direction(Direction::Falling)
            .terminal(true)],
        dense_output: true,
        ..Default::default()
    };
    let sol = solve_rodas4(
        &mut sys,
        0.0,
        &[1.0],
        10.0,
        &Rodas4Options::with_tol(tol, tol),
        &mut cfg,
    )
    .unwrap();
    assert_eq!(sol.status, Status::TerminalEvent(0));
    let half_pi = std::f64::consts::FRAC_PI_2;
    assert!((sol.t_final - half_pi).abs() < 1e-8, "{}", sol.t_final);
    let d = sol.dense.as_ref().unwrap();
    let (a, b) = d.range().unwrap();
    assert_eq!((a, b), (0.0, sol.t_final));
    let mut y = [0.0];
    let mut worst: f64 = 0.0;
    for k in 1..=500 {
        let t = 0.05 + (b - 0.05) * k as f64 / 500.0;
        d.eval(t, &mut y).unwrap();
        worst = worst.max((y[0] - t.cos()).abs());
    }
    assert!(worst < 1e-7, "dense error {worst:e}");
    for k in 0..sol.len() - 1 {
        d.eval(sol.t[k], &mut y).unwrap();
        assert!((y[0] - sol.y_at(k)[0]).abs() < 1e-14);
    }
}

#[test]
fn bad_jacobian_and_bad_options_are_errors() {
    // Analytic "Jacobian" with NaN.
    struct BadJac;
    impl OdeSystem for BadJac {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
            dy[0] = -y[0];
            Ok(())
        }
        fn jacobian(
            &mut self,
            _t: f64,
            _y: &[f64],
            j: &mut [f64],
            dt: &mut [f64],
        ) -> Result<bool, RhsError> {
            j[0] = f64::NAN;
            dt[0] = 0.0;
            Ok(true)
        }
    }
    let e = solve_rodas4(
        &mut BadJac,
        0.0,
        &[1.0],
        1.0,
        &Rodas4Options::default(),
        &mut SolveConfig::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("jacobian"), "{e}");
    let e = Rodas4::new(
        2,
        Rodas4Options {
            fac_max: 0.5,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("fac_max"), "{e}");
}

/// The hook may modify the state for RODAS4 too; the next step re-evaluates f and J.
#[test]
fn rodas_hook_modification() {
    let mut sys = FnSystem::new(2, |_t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = -y[1];
        dy[1] = y[0];
        Ok(())
    });
    let mut cfg = SolveConfig {
        on_step: Some(Box::new(|_t, y: &mut [f64]| {
            let r = (y[0] * y[0] + y[1] * y[1]).sqrt();
            y[0] /= r;
            y[1] /= r;
            StepAction::Modified
        })),
        ..Default::default()
    };
    let sol = solve_rodas4(
        &mut sys,
        0.0,
        &[1.0, 0.0],
        5.0,
        &Rodas4Options::with_tol(1e-6, 1e-6),
        &mut cfg,
    )
    .unwrap();
    assert!(((sol.y_final[0].powi(2) + sol.y_final[1].powi(2)).sqrt() - 1.0).abs() < 1e-15);
    assert!((sol.y_final[0] - 5f64.cos()).abs() < 1e-4);
    assert_eq!(sol.stats.jacobian_evaluations, sol.stats.accepted_steps);
}
