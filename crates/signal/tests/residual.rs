//! Residual analysis on synthetic signals of known bandwidth plus known white noise.
//!
//! Criterion (not tautological — the method sees only the noisy signal): with x = s + e, s of
//! bandwidth ≤ 4 Hz and e white noise of rms σ,
//! 1. the line intercept estimates σ (Winter's interpretation of `a`) to within 25 %;
//! 2. the chosen cut-off lies above the highest signal component (it does not remove signal) and
//!    far below the Nyquist frequency;
//! 3. filtering at the chosen cut-off reconstructs s nearly as well as the best cut-off on the grid
//!    (an oracle that knows s): rms(ŝ − s) within a factor 1.6 of the oracle's, and below 0.8 σ.

use myodyn_signal::*;

/// Deterministic Gaussian noise (xorshift + Box–Muller), so the test needs no RNG crate.
fn noise(n: usize, sigma: f64, mut seed: u64) -> Vec<f64> {
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let u1 = next().max(1e-300);
            let u2 = next();
            sigma * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
        })
        .collect()
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn picks_a_sensible_cutoff_on_known_signal_plus_noise() {
    let pi2 = 2.0 * std::f64::consts::PI;
    for (fs, sigma, seed) in [(100.0, 0.01, 7u64), (200.0, 0.02, 11), (100.0, 0.005, 3)] {
        let n = (10.0 * fs) as usize;
        let s: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 / fs;
                0.5 * (pi2 * 0.7 * t).sin()
                    + 0.2 * (pi2 * 2.1 * t + 0.4).sin()
                    + 0.05 * (pi2 * 4.0 * t + 1.0).sin()
            })
            .collect();
        let e = noise(n, sigma, seed);
        let x: Vec<f64> = s.iter().zip(&e).map(|(a, b)| a + b).collect();
        let sigma_real = (e.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let ra = residual_analysis(&x, fs, &ResidualOptions::default()).unwrap();
        assert_eq!(ra.cutoffs_hz.len(), ra.residuals.len());
        // 1.
        assert!(
            (ra.intercept / sigma_real - 1.0).abs() < 0.25,
            "fs {fs}: intercept {} vs noise rms {sigma_real}",
            ra.intercept
        );
        // 2.
        assert!(
            ra.cutoff_hz > 4.0 && ra.cutoff_hz < 0.25 * fs,
            "fs {fs}: chosen {} Hz",
            ra.cutoff_hz
        );
        // 3.
        let err_at = |fc: f64| rms_diff(&lowpass_zero_lag(&x, fs, fc, 2).unwrap(), &s);
        let chosen = err_at(ra.cutoff_hz);
        let oracle = ra
            .cutoffs_hz
            .iter()
            .map(|&fc| err_at(fc))
            .fold(f64::INFINITY, f64::min);
        eprintln!(
            "fs {fs} sigma {sigma}: intercept {:.5} (noise rms {:.5}), chosen {:.2} Hz, err {:.5} vs oracle {:.5}",
            ra.intercept, sigma_real, ra.cutoff_hz, chosen, oracle
        );
        assert!(
            chosen <= 1.6 * oracle,
            "fs {fs}: error {chosen} at chosen fc {} vs oracle {oracle}",
            ra.cutoff_hz
        );
        assert!(
            chosen < 0.8 * sigma_real,
            "fs {fs}: error {chosen} vs noise {sigma_real}"
        );
    }
}

#[test]
fn residual_options_are_validated() {
    let x = vec![0.0; 500];
    let bad = ResidualOptions {
        n_grid: 3,
        ..Default::default()
    };
    assert!(matches!(
        residual_analysis(&x, 100.0, &bad),
        Err(SignalError::InvalidParameter { name: "n_grid", .. })
    ));
    let bad = ResidualOptions {
        fit_from: 1.5,
        ..Default::default()
    };
    assert!(residual_analysis(&x, 100.0, &bad).is_err());
    let bad = ResidualOptions {
        f_max_hz: Some(60.0),
        ..Default::default()
    };
    assert!(matches!(
        residual_analysis(&x, 100.0, &bad),
        Err(SignalError::CutoffNotBelowNyquist { .. })
    ));
}
