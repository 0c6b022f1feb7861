//! OpenSim `CoordinateCouplerConstraint`: `q_d = s · f(q_i)` (dependent coordinate `q_d`,
//! independent coordinate `q_i`, scale factor `s`; OpenSim's `CompoundFunction`
//! `s·f(q_i) − q_d = 0`).
//!
//! How OpenSim uses it, and so this crate:
//! * Inverse dynamics (`InverseDynamicsSolver` → `calcResidualForceIgnoringConstraints`)
//!   ignores constraints: every coordinate, the dependent one included, gets its own
//!   generalized force from the coordinates file's values. [`crate::run_id`] does the same.
//! * Static optimization (`StaticOptimization`) only requires the accelerations of
//!   *unconstrained* coordinates (`!Coordinate::isConstrained`: not locked, not prescribed,
//!   not the dependent coordinate of an enforced coupler). Eliminating the dependent
//!   coordinate by the constraint (virtual work `δq_d = s f'(q_i) δq_i`), the equation of
//!   the independent coordinate becomes `τ_i + s f'(q_i) τ_d = ID_i + s f'(q_i) ID_d` for
//!   muscle and actuator generalized forces `τ` and inverse-dynamics forces `ID`, where ID
//!   is evaluated with the dependent coordinate's speed and acceleration implied by the
//!   constraint, `u_d = s f' u_i`, `u̇_d = s (f' u̇_i + f'' u_i²)`.

use crate::function::Function;

/// One enforced coordinate coupler with a single independent coordinate.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateCoupler {
    /// Constraint name.
    pub name: String,
    /// 1-based XML line.
    pub line: u32,
    /// Dependent coordinate (model index).
    pub dependent: usize,
    /// Independent coordinate (model index).
    pub independent: usize,
    /// `coupled_coordinates_function` f.
    pub function: Function,
    /// `scale_factor` s.
    pub scale: f64,
}

impl CoordinateCoupler {
    /// `(q_d, ∂q_d/∂q_i, ∂²q_d/∂q_i²)` at the independent value `qi`.
    pub fn eval(&self, qi: f64) -> (f64, f64, f64) {
        let (f, d1, d2) = self.function.eval(qi);
        (self.scale * f, self.scale * d1, self.scale * d2)
    }

    /// Speed and acceleration of the dependent coordinate implied by the constraint, from
    /// the independent coordinate's `(q, u, u̇)`.
    pub fn dependent_rates(&self, qi: f64, ui: f64, udi: f64) -> (f64, f64) {
        let (_, d1, d2) = self.eval(qi);
        (d1 * ui, d1 * udi + d2 * ui * ui)
    }
}
