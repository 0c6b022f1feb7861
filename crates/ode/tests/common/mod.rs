//! Helpers shared by the integration tests.
#![allow(dead_code)]

use myodyn_ode::{FnSystem, OdeSystem, RhsError};

/// Reads a golden file: returns (header lines, data rows as strings split on ',').
pub fn read_golden(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    let mut header = Vec::new();
    let mut rows = Vec::new();
    for line in text.lines() {
        if let Some(h) = line.strip_prefix('#') {
            header.push(h.trim().to_string());
        } else if !line.trim().is_empty() {
            rows.push(line.split(',').map(|s| s.trim().to_string()).collect());
        }
    }
    assert!(
        header.iter().any(|h| h.starts_with("tool: scipy")),
        "{name}: no provenance header"
    );
    (header, rows)
}

pub fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

/// Value of `key=` in the header lines.
pub fn header_value(header: &[String], key: &str) -> f64 {
    for h in header {
        for tok in h.split_whitespace() {
            if let Some(v) = tok.strip_prefix(&format!("{key}=")) {
                return num(v);
            }
        }
    }
    panic!("header key {key} missing");
}

pub const G: f64 = 9.81;
pub const L: f64 = 0.5;

/// Pendulum θ'' = −g/L sin θ as [θ, ω].
pub fn pendulum() -> impl OdeSystem {
    FnSystem::new(
        2,
        |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = y[1];
            dy[1] = -G / L * y[0].sin();
            Ok(())
        },
    )
}

/// Energy per unit mass of the pendulum (J/kg), zero at the pivot height.
pub fn pendulum_energy(y: &[f64]) -> f64 {
    0.5 * L * L * y[1] * y[1] - G * L * y[0].cos()
}

/// Harmonic oscillator y'' = −ω² y.
pub fn oscillator(w: f64) -> impl OdeSystem {
    FnSystem::new(
        2,
        move |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), RhsError> {
            dy[0] = y[1];
            dy[1] = -w * w * y[0];
            Ok(())
        },
    )
}

/// Robertson's stiff chemical kinetics problem with analytic Jacobian.
pub struct Robertson {
    pub analytic: bool,
}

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
    fn jacobian(
        &mut self,
        _t: f64,
        y: &[f64],
        j: &mut [f64],
        dt: &mut [f64],
    ) -> Result<bool, RhsError> {
        if !self.analytic {
            return Ok(false);
        }
        j.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
        dt.iter_mut().for_each(|v| *v = 0.0);
        Ok(true)
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// Van der Pol oscillator y1' = y2, y2' = μ(1 − y1²) y2 − y1.
pub struct VanDerPol {
    pub mu: f64,
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        dy[0] = y[1];
        dy[1] = self.mu * (1.0 - y[0] * y[0]) * y[1] - y[0];
        Ok(())
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}
