//! # myodyn-ode — ODE integrators for forward dynamics
//!
//! Two adaptive one-step methods with a common interface:
//!
//! * [`Dopri5`] / [`solve_dopri5`]: the explicit Dormand–Prince 5(4) pair with FSAL, the
//!   4th-order continuous extension and SciPy-identical step control (`solve_ivp(method="RK45")`),
//!   for the non-stiff rigid-body equations of motion.
//! * [`Rodas4`] / [`solve_rodas4`]: the L-stable, stiffly accurate Rosenbrock method RODAS4
//!   (Hairer & Wanner) with a numerical or analytic Jacobian and 3rd-order dense output, for
//!   stiff muscle activation / contraction dynamics.
//!
//! Both expose a step-by-step [`Stepper`] interface (no allocation per step) and a
//! `solve_*` driver that adds output at requested times (`t_eval`, from the dense output),
//! event location (root finding of g(t, y) on the dense output, with direction and terminal
//! flags, e.g. for contact changes), a per-step hook that may modify the state (projection onto
//! a constraint manifold; the integrator then recomputes its derivative data), and a stored
//! piecewise-polynomial [`DenseOutput`].
//!
//! Conventions: t is the independent variable (s in myodyn), y the state (SI units, radians).
//! The error of a step is measured in the weighted RMS norm
//! ‖e‖ = √((1/n) Σ (e_i / (atol_i + rtol · max(|y_i|, |y_new_i|)))²) and a step is accepted if
//! ‖e‖ < 1 (DOPRI5) or ≤ 1 (RODAS4).
//!
//! ```
//! use myodyn_ode::{solve_dopri5, Dopri5Options, FnSystem, SolveConfig};
//! // Harmonic oscillator y'' = -y as [y, y'].
//! let mut sys = FnSystem::new(2, |_t: f64, y: &[f64], dy: &mut [f64]| {
//!     dy[0] = y[1];
//!     dy[1] = -y[0];
//!     Ok(())
//! });
//! let opts = Dopri5Options::with_tol(1e-9, 1e-12);
//! let sol = solve_dopri5(&mut sys, 0.0, &[1.0, 0.0], 1.0, &opts, &mut SolveConfig::default()).unwrap();
//! assert!((sol.y_final[0] - 1f64.cos()).abs() < 1e-8);
//! println!("{} steps, {} rhs calls", sol.stats.accepted_steps, sol.stats.rhs_evaluations);
//! ```
#![warn(missing_docs)]

mod common;
mod dopri5;
mod driver;
mod error;
mod linalg;
mod rodas4;
mod stepcore;
mod system;

pub use common::{Stats, Tolerance};
pub use dopri5::{solve_dopri5, Dopri5, Dopri5Options};
pub use driver::{
    DenseOutput, Direction, Event, EventFn, EventHit, Solution, SolveConfig, Status, StepAction,
    StepHook, Stepper,
};
pub use error::{OdeError, RhsError};
pub use rodas4::{solve_rodas4, Rodas4, Rodas4Options};
pub use system::{FnSystem, OdeSystem};

/// Choice of integrator with its options, for callers that select the method at run time
/// (e.g. from a study file: `integrator = "dopri5"` or `"rodas4"`).
#[derive(Debug, Clone, PartialEq)]
pub enum Method {
    /// Explicit Dormand–Prince 5(4) ([`solve_dopri5`]).
    Dopri5(Dopri5Options),
    /// Linearly implicit RODAS4 for stiff systems ([`solve_rodas4`]).
    Rodas4(Rodas4Options),
}

impl Method {
    /// Short lower-case name ("dopri5" / "rodas4").
    pub fn name(&self) -> &'static str {
        match self {
            Method::Dopri5(_) => "dopri5",
            Method::Rodas4(_) => "rodas4",
        }
    }

    /// The method called `name` ("dopri5", alias "rk45"; "rodas4", alias "stiff") with the
    /// given tolerances and default other options.
    pub fn from_name(name: &str, rtol: f64, atol: impl Into<Tolerance>) -> Result<Self, OdeError> {
        match name.to_ascii_lowercase().as_str() {
            "dopri5" | "rk45" => Ok(Method::Dopri5(Dopri5Options::with_tol(rtol, atol))),
            "rodas4" | "stiff" => Ok(Method::Rodas4(Rodas4Options::with_tol(rtol, atol))),
            _ => Err(OdeError::InvalidOption {
                name: "integrator".into(),
                value: name.into(),
                expected: "\"dopri5\" (alias \"rk45\") or \"rodas4\" (alias \"stiff\")".into(),
            }),
        }
    }
}

/// Integrates with the chosen [`Method`]; see [`solve_dopri5`] and [`solve_rodas4`].
pub fn solve<S: OdeSystem>(
    method: &Method,
    sys: &mut S,
    t0: f64,
    y0: &[f64],
    t_end: f64,
    cfg: &mut SolveConfig<'_>,
) -> Result<Solution, OdeError> {
    match method {
        Method::Dopri5(o) => solve_dopri5(sys, t0, y0, t_end, o, cfg),
        Method::Rodas4(o) => solve_rodas4(sys, t0, y0, t_end, o, cfg),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_by_name_and_both_agree() {
        let mut sys = FnSystem::new(1, |t: f64, y: &[f64], dy: &mut [f64]| {
            dy[0] = -y[0] + t;
            Ok(())
        });
        let mut ys = Vec::new();
        for name in ["RK45", "rodas4"] {
            let m = Method::from_name(name, 1e-9, 1e-12).unwrap();
            let sol = solve(&m, &mut sys, 0.0, &[1.0], 2.0, &mut SolveConfig::default()).unwrap();
            ys.push(sol.y_final[0]);
        }
        // y = t − 1 + 2 e^{−t}
        let exact = 1.0 + 2.0 * (-2.0f64).exp();
        assert!(
            (ys[0] - exact).abs() < 1e-8 && (ys[1] - exact).abs() < 1e-8,
            "{ys:?}"
        );
        let e = Method::from_name("euler", 1e-6, 1e-6).unwrap_err();
        assert!(e.to_string().contains("euler"), "{e}");
    }
}
