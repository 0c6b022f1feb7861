//! Correctness tests of the Dormand–Prince 5(4) integrator.

use crate::common;
use common::*;
use myodyn_ode::*;

fn no_cfg() -> SolveConfig<'static> {
    SolveConfig::default()
}

#[test]
fn exponential_decay_error_scales_with_tolerance() {
    let mut errs = Vec::new();
    for &tol in &[1e-4, 1e-6, 1e-8, 1e-10] {
        let mut sys = FnSystem::new(1, |_t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -2.0 * y[0];
            Ok(())
        });
        let opts = Dopri5Options::with_tol(tol, tol * 1e-3);
        let sol = solve_dopri5(&mut sys, 0.0, &[3.0], 2.0, &opts, &mut no_cfg()).unwrap();
        let exact = 3.0 * (-4.0f64).exp();
        let err = (sol.y_final[0] - exact).abs() / exact;
        assert!(err < 10.0 * tol, "tol {tol}: relative error {err}");
        errs.push(err);
    }
    for w in errs.windows(2) {
        assert!(
            w[1] < w[0] / 10.0,
            "error does not decrease with tolerance: {errs:?}"
        );
    }
}

#[test]
fn harmonic_oscillator_error_scales_with_tolerance() {
    let w = 2.0 * std::f64::consts::PI; // 1 Hz
    let mut prev = f64::INFINITY;
    for &tol in &[1e-5, 1e-7, 1e-9, 1e-11] {
        let mut sys = oscillator(w);
        let opts = Dopri5Options::with_tol(tol, tol);
        let sol = solve_dopri5(&mut sys, 0.0, &[1.0, 0.0], 5.0, &opts, &mut no_cfg()).unwrap();
        let t = sol.t_final;
        let err = (sol.y_final[0] - (w * t).cos())
            .abs()
            .max((sol.y_final[1] + w * (w * t).sin()).abs() / w);
        // Global error over 5 periods: within a modest multiple of the tolerance.
        assert!(err < 50.0 * tol, "tol {tol}: error {err}");
        assert!(
            err < prev / 10.0,
            "tol {tol}: error {err} vs previous {prev}"
        );
        prev = err;
    }
}

/// Fixed steps (h_max = h0 = h, huge atol so every step is accepted): the global error must
/// fall by 2^5 when h is halved — this checks every Butcher coefficient.
#[test]
fn fifth_order_convergence_with_fixed_steps() {
    let run = |h: f64| {
        let mut sys = FnSystem::new(1, |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -y[0] + t.sin();
            Ok(())
        });
        let opts = Dopri5Options {
            h0: Some(h),
            h_max: h,
            ..Dopri5Options::with_tol(1e-3, 1e6)
        };
        let sol = solve_dopri5(&mut sys, 0.0, &[1.0], 2.0, &opts, &mut no_cfg()).unwrap();
        assert_eq!(sol.stats.rejected_steps, 0);
        // y = 1.5 e^{-t} + (sin t − cos t)/2
        let t = 2.0f64;
        (sol.y_final[0] - (1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos()))).abs()
    };
    let (e1, e2) = (run(0.1), run(0.05));
    let order = (e1 / e2).log2();
    assert!(
        (order - 5.0).abs() < 0.35,
        "observed order {order} (errors {e1:e}, {e2:e})"
    );
}

fn golden_pendulum(tag: &str, rtol: f64, atol: f64) {
    let (header, rows) = read_golden(&format!("pendulum_rk45_{tag}.csv"));
    let steps: Vec<[f64; 3]> = rows
        .iter()
        .filter(|r| r[0] == "step")
        .map(|r| [num(&r[1]), num(&r[2]), num(&r[3])])
        .collect();
    let events: Vec<f64> = rows
        .iter()
        .filter(|r| r[0] == "event")
        .map(|r| num(&r[1]))
        .collect();
    let dense: Vec<[f64; 3]> = rows
        .iter()
        .filter(|r| r[0] == "dense")
        .map(|r| [num(&r[1]), num(&r[2]), num(&r[3])])
        .collect();
    let nfev = header_value(&header, "nfev") as usize;

    let mut sys = pendulum();
    let opts = Dopri5Options::with_tol(rtol, atol);
    let mut cfg = SolveConfig {
        events: vec![Event::new(|_t, y: &[f64]| y[0])],
        dense_output: true,
        ..Default::default()
    };
    let sol = solve_dopri5(&mut sys, 0.0, &[1.2, 0.0], 3.0, &opts, &mut cfg).unwrap();
    // Same step sequence as SciPy: identical count and step times.
    assert_eq!(
        sol.len(),
        steps.len(),
        "step count: ours {} vs scipy {}",
        sol.len() - 1,
        steps.len() - 1
    );
    assert_eq!(
        sol.stats.rhs_evaluations, nfev,
        "rhs evaluations vs scipy nfev"
    );
    let d = sol.dense.as_ref().unwrap();
    let mut max_dt: f64 = 0.0;
    let mut max_rel: f64 = 0.0;
    let mut y = [0.0; 2];
    for (k, s) in steps.iter().enumerate() {
        max_dt = max_dt.max((sol.t[k] - s[0]).abs());
        // Compare at SciPy's step times (our dense output), in units of the local tolerance.
        d.eval(s[0], &mut y).unwrap();
        for i in 0..2 {
            max_rel = max_rel.max((y[i] - s[i + 1]).abs() / (atol + rtol * s[i + 1].abs()));
        }
    }
    eprintln!("{tag}: max |t_ours - t_scipy| = {max_dt:e} s, max state difference = {max_rel:e} tolerances");
    // Same formulas; only the floating-point summation order differs from NumPy's dot, and
    // the controller h·err^(-1/5) propagates those last-bit differences into the step sizes.
    assert!(max_dt < 1e-8, "step times differ by {max_dt:e}");
    assert!(
        max_rel < 1e-2,
        "states differ by {max_rel:e} local tolerances"
    );
    // Events on the same dense polynomial.
    assert_eq!(sol.events.len(), events.len());
    for (e, t) in sol.events.iter().zip(&events) {
        assert!((e.t - t).abs() < 1e-11, "event {} vs scipy {}", e.t, t);
    }
    // Dense output vs SciPy's dense output between the steps.
    for s in &dense {
        d.eval(s[0], &mut y).unwrap();
        for i in 0..2 {
            let r = (y[i] - s[i + 1]).abs() / (atol + rtol * s[i + 1].abs());
            assert!(r < 1e-2, "dense at t = {}: {r:e} tolerances", s[0]);
        }
    }
}

#[test]
fn pendulum_matches_scipy_rk45_tol1e6() {
    golden_pendulum("tol1e-6", 1e-6, 1e-6);
}

#[test]
fn pendulum_matches_scipy_rk45_tol1e9() {
    golden_pendulum("tol1e-9", 1e-9, 1e-12);
}

#[test]
fn pendulum_energy_conserved_to_tolerance() {
    // Over 1.2 s (the span of the forward-dynamics target) and 10 s (~7 periods; the global
    // error of a non-symplectic method grows roughly linearly with time).
    let mut drift = Vec::new();
    for &(t_end, factor) in &[(1.2, 5.0), (10.0, 50.0)] {
        for &tol in &[1e-6, 1e-8, 1e-10] {
            let mut sys = pendulum();
            let opts = Dopri5Options::with_tol(tol, tol);
            let sol =
                solve_dopri5(&mut sys, 0.0, &[1.2, 0.0], t_end, &opts, &mut no_cfg()).unwrap();
            let e0 = pendulum_energy(&[1.2, 0.0]);
            let scale = G * L; // J/kg
            let d = (0..sol.len())
                .map(|k| (pendulum_energy(sol.y_at(k)) - e0).abs())
                .fold(0.0, f64::max)
                / scale;
            eprintln!("t_end {t_end} tol {tol:e}: max relative energy error {d:e}");
            assert!(
                d < factor * tol,
                "t_end {t_end} tol {tol}: relative energy drift {d:e}"
            );
            if t_end > 5.0 {
                drift.push(d);
            }
        }
    }
    assert!(drift[2] < drift[0] / 100.0, "{drift:?}");
}

/// y1' = y2, y2' = y3, y3' = 6 ⇒ y1 = t³ + 1: the quartic continuous extension is exact.
#[test]
fn dense_output_exact_for_cubic_and_matches_step_points() {
    let mut sys = FnSystem::new(3, |_t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = y[2];
        dy[2] = 6.0;
        Ok(())
    });
    let opts = Dopri5Options {
        h_max: 0.3,
        ..Dopri5Options::with_tol(1e-6, 1e-6)
    };
    let mut cfg = SolveConfig {
        dense_output: true,
        ..Default::default()
    };
    let sol = solve_dopri5(&mut sys, 0.0, &[1.0, 0.0, 0.0], 2.0, &opts, &mut cfg).unwrap();
    assert!(sol.stats.accepted_steps >= 7);
    let d = sol.dense.as_ref().unwrap();
    assert_eq!(d.segments(), sol.stats.accepted_steps);
    let mut y = [0.0; 3];
    for k in 0..=400 {
        let t = 2.0 * k as f64 / 400.0;
        d.eval(t, &mut y).unwrap();
        let ex = [t * t * t + 1.0, 3.0 * t * t, 6.0 * t];
        for i in 0..3 {
            assert!(
                (y[i] - ex[i]).abs() < 1e-13 * (1.0 + ex[i].abs()),
                "t {t}, comp {i}: {} vs {}",
                y[i],
                ex[i]
            );
        }
    }
    // At step points the dense output equals the step values (both ends of each segment).
    for k in 0..sol.len() {
        d.eval(sol.t[k], &mut y).unwrap();
        for (a, b) in y.iter().zip(sol.y_at(k)) {
            assert!((a - b).abs() < 1e-14 * (1.0 + a.abs()));
        }
    }
    assert!(d.eval(2.1, &mut y).is_err());
    assert!(d.eval(1.0, &mut [0.0; 2]).is_err());
}

/// The continuous extension of a smooth non-polynomial problem is 4th-order accurate: its
/// error stays within a few tolerances, the same as the step points.
#[test]
fn dense_output_accuracy_on_oscillator() {
    let w = 3.0;
    let mut sys = oscillator(w);
    let te: Vec<f64> = (0..=1000).map(|k| k as f64 * 0.004).collect();
    let mut cfg = SolveConfig {
        t_eval: Some(&te),
        ..Default::default()
    };
    let tol = 1e-8;
    let sol = solve_dopri5(
        &mut sys,
        0.0,
        &[1.0, 0.0],
        4.0,
        &Dopri5Options::with_tol(tol, tol),
        &mut cfg,
    )
    .unwrap();
    assert_eq!(sol.t, te);
    let err = (0..sol.len())
        .map(|k| (sol.y_at(k)[0] - (w * sol.t[k]).cos()).abs())
        .fold(0.0, f64::max);
    assert!(err < 20.0 * tol, "dense error {err:e}");
}

#[test]
fn falling_ball_impact_located_to_1e_10_and_restart() {
    // y = [height (m), vertical velocity (m/s)], y'' = -g.
    let mut sys = FnSystem::new(2, |_t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[1];
        dy[1] = -G;
        Ok(())
    });
    let opts = Dopri5Options::with_tol(1e-6, 1e-8);
    let mut cfg = SolveConfig {
        events: vec![Event::new(|_t, y: &[f64]| y[0])
            .direction(Direction::Falling)
            .terminal(true)],
        ..Default::default()
    };
    let sol = solve_dopri5(&mut sys, 0.0, &[10.0, 0.0], 5.0, &opts, &mut cfg).unwrap();
    let t_hit = (2.0 * 10.0 / G).sqrt();
    assert_eq!(sol.status, Status::TerminalEvent(0));
    assert_eq!(sol.events.len(), 1);
    assert!(
        (sol.t_final - t_hit).abs() < 1e-10,
        "impact at {} vs {}",
        sol.t_final,
        t_hit
    );
    assert!(
        sol.y_final[0] <= 0.0 && sol.y_final[0] > -1e-12,
        "height at event {}",
        sol.y_final[0]
    );
    assert_eq!(*sol.t.last().unwrap(), sol.t_final);
    // Bounce with restitution 0.5 and restart from the event state: the same event must not
    // fire again immediately.
    let v = -0.5 * sol.y_final[1];
    let y0 = [0.0, v];
    let sol2 = solve_dopri5(&mut sys, sol.t_final, &y0, 5.0, &opts, &mut cfg).unwrap();
    let flight = 2.0 * v / G;
    assert!(
        (sol2.t_final - (sol.t_final + flight)).abs() < 1e-10,
        "{} vs {}",
        sol2.t_final,
        sol.t_final + flight
    );
}

#[test]
fn oscillator_zero_crossings_direction_filter() {
    let mut sys = oscillator(1.0);
    let opts = Dopri5Options::with_tol(1e-12, 1e-14);
    let mut cfg = SolveConfig {
        events: vec![
            Event::new(|_t, y: &[f64]| y[0]),
            Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Rising),
            Event::new(|t, _y: &[f64]| t - 2.5),
        ],
        ..Default::default()
    };
    let sol = solve_dopri5(&mut sys, 0.0, &[1.0, 0.0], 10.0, &opts, &mut cfg).unwrap();
    let pi = std::f64::consts::PI;
    let all: Vec<&EventHit> = sol.events.iter().filter(|e| e.index == 0).collect();
    let rising: Vec<&EventHit> = sol.events.iter().filter(|e| e.index == 1).collect();
    assert_eq!(all.len(), 3); // π/2, 3π/2, 5π/2 < 10
    for (k, e) in all.iter().enumerate() {
        assert!(
            (e.t - (pi / 2.0 + k as f64 * pi)).abs() < 1e-10,
            "crossing {k} at {}",
            e.t
        );
        assert_eq!(e.rising, k % 2 == 1);
    }
    assert_eq!(rising.len(), 1);
    assert!((rising[0].t - 1.5 * pi).abs() < 1e-10);
    let timer: Vec<&EventHit> = sol.events.iter().filter(|e| e.index == 2).collect();
    assert_eq!(timer.len(), 1);
    assert!((timer[0].t - 2.5).abs() < 1e-14);
    assert!((timer[0].y[0] - 2.5f64.cos()).abs() < 1e-10);
    // Events are reported in time order.
    assert!(sol.events.windows(2).all(|w| w[0].t <= w[1].t));
}

/// Projection hook: integrate the unit circle and re-normalise after each step. The hook's
/// modification must be followed by a derivative refresh (one rhs call per step).
#[test]
fn step_hook_projection_and_derivative_refresh() {
    let mk = || {
        FnSystem::new(2, |_t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -y[1];
            dy[1] = y[0];
            Ok(())
        })
    };
    let opts = Dopri5Options::with_tol(1e-4, 1e-4);
    let plain = solve_dopri5(
        &mut mk(),
        0.0,
        &[1.0, 0.0],
        20.0,
        &opts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    let r_plain = (plain.y_final[0].powi(2) + plain.y_final[1].powi(2)).sqrt();
    let mut cfg = SolveConfig {
        on_step: Some(Box::new(|_t, y: &mut [f64]| {
            let r = (y[0] * y[0] + y[1] * y[1]).sqrt();
            y[0] /= r;
            y[1] /= r;
            StepAction::Modified
        })),
        ..Default::default()
    };
    let proj = solve_dopri5(&mut mk(), 0.0, &[1.0, 0.0], 20.0, &opts, &mut cfg).unwrap();
    for k in 0..proj.len() {
        let y = proj.y_at(k);
        assert!(((y[0] * y[0] + y[1] * y[1]).sqrt() - 1.0).abs() < 1e-15);
    }
    assert!(
        (r_plain - 1.0).abs() > 1e-5,
        "unprojected drift should be visible: {r_plain}"
    );
    // 6 stages per attempt + 2 at start + 1 refresh per accepted step.
    let s = proj.stats;
    assert_eq!(
        s.rhs_evaluations,
        2 + 6 * (s.accepted_steps + s.rejected_steps) + s.accepted_steps
    );
    // Phase still right: the projection only removes the radial error.
    assert!((proj.y_final[0] - 20f64.cos()).abs() < 1e-2);

    let mut n_calls = 0;
    let mut stop = SolveConfig {
        on_step: Some(Box::new(|t, _y: &mut [f64]| {
            n_calls += 1;
            if t > 1.0 {
                StepAction::Stop
            } else {
                StepAction::Continue
            }
        })),
        ..Default::default()
    };
    let s = solve_dopri5(&mut mk(), 0.0, &[1.0, 0.0], 20.0, &opts, &mut stop).unwrap();
    assert_eq!(s.status, Status::StoppedByHook);
    assert!(s.t_final > 1.0 && s.t_final < 3.0);
    drop(stop);
    assert_eq!(n_calls, s.stats.accepted_steps);
}

#[test]
fn backward_integration_and_zero_length_interval() {
    let mut sys = FnSystem::new(1, |_t: f64, y: &[f64], dy: &mut [f64]| {
        dy[0] = -y[0];
        Ok(())
    });
    let opts = Dopri5Options::with_tol(1e-10, 1e-12);
    let te = [1.0, 0.5, 0.0];
    let mut cfg = SolveConfig {
        t_eval: Some(&te),
        dense_output: true,
        ..Default::default()
    };
    let sol = solve_dopri5(&mut sys, 1.0, &[(-1.0f64).exp()], 0.0, &opts, &mut cfg).unwrap();
    assert_eq!(sol.t, te);
    let d = sol.dense.as_ref().unwrap();
    assert_eq!(d.range(), Some((1.0, 0.0)));
    let mut y = [0.0];
    for &t in &[0.0, 0.123, 0.25, 0.9, 1.0] {
        d.eval(t, &mut y).unwrap();
        assert!((y[0] - (-t).exp()).abs() < 1e-10, "t {t}: {}", y[0]);
    }
    assert!((sol.y_at(1)[0] - (-0.5f64).exp()).abs() < 1e-10);
    assert!((sol.y_final[0] - 1.0).abs() < 1e-10);

    let sol = solve_dopri5(
        &mut sys,
        1.0,
        &[2.0],
        1.0,
        &opts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    assert_eq!(sol.t, vec![1.0]);
    assert_eq!(sol.y_final, vec![2.0]);
    assert_eq!(sol.stats.accepted_steps, 0);
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    let mk = || {
        FnSystem::new(2, |_t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[1];
            dy[1] = -y[0];
            Ok(())
        })
    };
    let ok = Dopri5Options::default();
    let run = |opts: &Dopri5Options, y0: &[f64], cfg: &mut SolveConfig| {
        solve_dopri5(&mut mk(), 0.0, y0, 1.0, opts, cfg)
    };
    let e = run(&ok, &[1.0], &mut SolveConfig::default()).unwrap_err();
    assert!(
        matches!(
            e,
            OdeError::DimensionMismatch {
                expected: 2,
                got: 1,
                ..
            }
        ),
        "{e}"
    );
    let e = run(&ok, &[1.0, f64::NAN], &mut SolveConfig::default()).unwrap_err();
    assert!(matches!(e, OdeError::NonFinite { component: 1, .. }), "{e}");
    let e = run(
        &Dopri5Options::with_tol(1e-17, 1e-6),
        &[1.0, 0.0],
        &mut SolveConfig::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("rtol"), "{e}");
    let e = run(
        &Dopri5Options::with_tol(1e-6, vec![1e-6]),
        &[1.0, 0.0],
        &mut SolveConfig::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, OdeError::DimensionMismatch { .. }) && e.to_string().contains("atol"),
        "{e}"
    );
    let e = run(
        &Dopri5Options::with_tol(1e-6, -1.0),
        &[1.0, 0.0],
        &mut SolveConfig::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("atol[0]"), "{e}");
    let te = [0.0, 0.7, 0.5];
    let e = run(
        &ok,
        &[1.0, 0.0],
        &mut SolveConfig {
            t_eval: Some(&te),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("t_eval[2]"), "{e}");
    let te = [0.0, 1.5];
    let e = run(
        &ok,
        &[1.0, 0.0],
        &mut SolveConfig {
            t_eval: Some(&te),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("t_eval[1]"), "{e}");
    let few = Dopri5Options {
        max_steps: 3,
        ..Dopri5Options::with_tol(1e-10, 1e-10)
    };
    let e = run(&few, &[1.0, 0.0], &mut SolveConfig::default()).unwrap_err();
    assert!(matches!(e, OdeError::MaxSteps { max_steps: 3, .. }), "{e}");

    // A model error carries time and stage.
    let mut failing = FnSystem::new(1, |t: f64, _y: &[f64], dy: &mut [f64]| {
        if t > 0.5 {
            return Err(RhsError::new("mass matrix singular"));
        }
        dy[0] = 1.0;
        Ok(())
    });
    let e = solve_dopri5(
        &mut failing,
        0.0,
        &[0.0],
        1.0,
        &ok,
        &mut SolveConfig::default(),
    )
    .unwrap_err();
    match &e {
        OdeError::Rhs { t, source, .. } => {
            assert!(*t > 0.5);
            assert!(source.message.contains("singular"));
        }
        other => panic!("unexpected {other}"),
    }
    // A model that returns NaN beyond t = 0.5 is reported as non-finite, not looped on.
    let mut nan = FnSystem::new(1, |t: f64, _y: &[f64], dy: &mut [f64]| {
        dy[0] = if t > 0.5 { f64::NAN } else { 1.0 };
        Ok(())
    });
    let e = solve_dopri5(&mut nan, 0.0, &[0.0], 1.0, &ok, &mut SolveConfig::default()).unwrap_err();
    assert!(matches!(e, OdeError::NonFinite { .. }), "{e}");
    // NaN from an event function.
    let mut cfg = SolveConfig {
        events: vec![Event::new(|_t, _y: &[f64]| f64::NAN)],
        ..Default::default()
    };
    let e = run(&ok, &[1.0, 0.0], &mut cfg).unwrap_err();
    assert!(e.to_string().contains("event function 0"), "{e}");
    // Stepper misuse.
    let mut st = Dopri5::new(2, ok.clone()).unwrap();
    assert_eq!(st.step(&mut mk()).unwrap_err(), OdeError::NotInitialised);
    assert!(st.init(&mut mk(), 0.0, &[1.0, 0.0], f64::INFINITY).is_err());
}

/// The PI controller (β = 0.04, Hairer's DOPRI5 default) also meets the tolerance.
#[test]
fn pi_controller_meets_tolerance() {
    let mut sys = pendulum();
    let opts = Dopri5Options {
        beta: 0.04,
        ..Dopri5Options::with_tol(1e-8, 1e-8)
    };
    let sol = solve_dopri5(
        &mut sys,
        0.0,
        &[1.2, 0.0],
        10.0,
        &opts,
        &mut SolveConfig::default(),
    )
    .unwrap();
    let e0 = pendulum_energy(&[1.2, 0.0]);
    let d = (pendulum_energy(&sol.y_final) - e0).abs() / (G * L);
    assert!(d < 50.0 * 1e-8, "{d:e}");
    let plain = solve_dopri5(
        &mut pendulum(),
        0.0,
        &[1.2, 0.0],
        10.0,
        &Dopri5Options::with_tol(1e-8, 1e-8),
        &mut SolveConfig::default(),
    )
    .unwrap();
    assert_ne!(sol.stats.accepted_steps + sol.stats.rejected_steps, 0);
    assert_ne!(sol.t, plain.t, "beta must change the step sequence");
}

#[path = "common/leg.rs"]
mod leg;

/// The passive three-segment leg of issue 5 (planar model, tests/common/leg.rs) against SciPy's
/// RK45 on the same equations: same steps and rhs count; final state within the tolerance;
/// mechanical energy conserved to the tolerance.
#[test]
fn three_segment_leg_matches_scipy_and_conserves_energy() {
    let (_h, rows) = read_golden("leg3_rk45.csv");
    let truth: Vec<f64> = rows.last().unwrap()[4..10].iter().map(|s| num(s)).collect();
    let e0 = leg::leg_energy(&[leg::PHI0[0], leg::PHI0[1], leg::PHI0[2], 0.0, 0.0, 0.0]);
    // Energy scale: potential energy of the whole leg lifted by its length (J).
    let e_scale = leg::GRAV * leg::M.iter().sum::<f64>() * leg::LEN.iter().sum::<f64>();
    for r in &rows {
        let (rtol, atol) = (num(&r[0]), num(&r[1]));
        let (steps, nfev) = (num(&r[2]) as usize, num(&r[3]) as usize);
        let yf: Vec<f64> = r[4..10].iter().map(|s| num(s)).collect();
        let y0 = [leg::PHI0[0], leg::PHI0[1], leg::PHI0[2], 0.0, 0.0, 0.0];
        let sol = solve_dopri5(
            &mut leg::Leg3,
            0.0,
            &y0,
            1.2,
            &Dopri5Options::with_tol(rtol, atol),
            &mut no_cfg(),
        )
        .unwrap();
        let dev_scipy = (0..6)
            .map(|i| (sol.y_final[i] - yf[i]).abs() / (atol + rtol * yf[i].abs()))
            .fold(0.0, f64::max);
        let err_truth = (0..6)
            .map(|i| (sol.y_final[i] - truth[i]).abs())
            .fold(0.0, f64::max);
        let de = (0..sol.len())
            .map(|k| (leg::leg_energy(sol.y_at(k)) - e0).abs())
            .fold(0.0, f64::max)
            / e_scale;
        eprintln!(
            "leg3 rtol {rtol:e}: {} steps ({} rejected), {} rhs (scipy {steps} / {nfev}); vs scipy {dev_scipy:e} tol; \
             |err| vs rtol-1e-10 run {err_truth:e}; energy {de:e}",
            sol.stats.accepted_steps, sol.stats.rejected_steps, sol.stats.rhs_evaluations
        );
        assert!(
            sol.stats.accepted_steps.abs_diff(steps) <= 2,
            "steps {} vs scipy {steps}",
            sol.stats.accepted_steps
        );
        assert!(
            sol.stats.rhs_evaluations.abs_diff(nfev) <= 12,
            "nfev {} vs scipy {nfev}",
            sol.stats.rhs_evaluations
        );
        assert!(
            dev_scipy < 1.0,
            "final state differs from scipy by {dev_scipy} tolerances"
        );
        assert!(de < 10.0 * rtol.max(atol), "energy error {de:e}");
    }
}
