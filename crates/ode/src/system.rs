//! The ODE system interface.

use crate::error::RhsError;

/// A first-order system y' = f(t, y) of fixed dimension.
///
/// `t` is the independent variable (seconds for forward dynamics) and `y` the state vector, for
/// mechanical systems usually `[q; q̇]` (rad, m; rad/s, m/s). The integrators never allocate per
/// step and call `rhs` with slices of length [`dim`](OdeSystem::dim).
pub trait OdeSystem {
    /// Number of state components n. Must stay constant during an integration.
    fn dim(&self) -> usize;

    /// Writes f(t, y) into `dy` (length n). `dy` holds garbage on entry; every component must be
    /// written. Return an error (not a NaN) if the model cannot be evaluated.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError>;

    /// Optional analytic Jacobian for the stiff solver ([`crate::solve_rodas4`]).
    ///
    /// Writes ∂f/∂y into `dfdy` (row-major n × n: `dfdy[i * n + j] = ∂f_i/∂y_j`) and ∂f/∂t into
    /// `dfdt` (length n), and returns `Ok(true)`. The default returns `Ok(false)`, in which case
    /// the solver uses forward differences (n + 1 extra evaluations of `rhs`, or n if
    /// [`is_autonomous`](OdeSystem::is_autonomous)).
    fn jacobian(
        &mut self,
        t: f64,
        y: &[f64],
        dfdy: &mut [f64],
        dfdt: &mut [f64],
    ) -> Result<bool, RhsError> {
        let _ = (t, y, dfdy, dfdt);
        Ok(false)
    }

    /// Whether f does not depend on t explicitly (then ∂f/∂t = 0 is not differenced). Default
    /// `false`.
    fn is_autonomous(&self) -> bool {
        false
    }
}

/// Adapter turning a closure `FnMut(t, y, dy)` into an [`OdeSystem`].
///
/// ```
/// use myodyn_ode::{FnSystem, OdeSystem};
/// // y' = -y
/// let mut sys = FnSystem::new(1, |_t: f64, y: &[f64], dy: &mut [f64]| { dy[0] = -y[0]; Ok(()) });
/// let mut dy = [0.0];
/// sys.rhs(0.0, &[2.0], &mut dy).unwrap();
/// assert_eq!(dy[0], -2.0);
/// ```
pub struct FnSystem<F> {
    dim: usize,
    f: F,
}

impl<F> FnSystem<F>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    /// Wraps closure `f` for a system of dimension `dim`.
    pub fn new(dim: usize, f: F) -> Self {
        FnSystem { dim, f }
    }
}

impl<F> OdeSystem for FnSystem<F>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), RhsError>,
{
    fn dim(&self) -> usize {
        self.dim
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        (self.f)(t, y, dy)
    }
}
