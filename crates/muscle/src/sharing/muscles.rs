//! Muscle-level load sharing: builds the per-frame [`Problem`] from a [`MuscleSet`], moment
//! arms, path kinematics and joint torques, solves it with the chosen criterion, and maps the
//! solution back to muscle forces, activations and reserve torques.

use super::{Outcome, Problem, SharingOptions, Workspace};
use crate::set::MuscleSet;
use crate::MuscleError;

/// Load-sharing criterion (selectable per study).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Criterion {
    /// Seed 000 eq. 12: `F = H⁺τ`, negatives removed and repeated; `F ≥ 0`, no upper bound.
    PseudoInverse,
    /// Crowninshield & Brand (1981), seed 001 eqs. 11–12: minimise `Σ σ_j³`, `σ = F/PCSA`,
    /// `σ_min ≤ σ ≤ σ_max`. With `hill = true` (seed 003 eq. 3) the unknowns are activations
    /// `a ∈ [0, 1]`, `F = a F_active + F_passive` from the rigid-tendon Hill model, and the cost
    /// is the cube of the active stress `Σ (a F_active/PCSA)³` (the passive part is fixed by the
    /// kinematics and enters the equations as a known torque).
    CubicStress {
        /// Use the Hill force–length–velocity relation.
        hill: bool,
    },
    /// OpenSim Static Optimization: minimise `Σ a_j^p`, `a ∈ [0, 1]`, Hill force–length–velocity
    /// with rigid tendon (`F = a F_active + F_passive`). `exponent` p > 1 (default 2).
    Activation {
        /// Exponent p.
        exponent: f64,
    },
    /// AnyBody-style min/max: minimise the largest relative load `max_j F_j/F_max_j`
    /// (`0 ≤ F ≤ F_max`), ties broken by the smallest `Σ (F/F_max)²`.
    MinMax,
}

/// Optional reserve actuators, one per joint (an ideal torque generator in each direction).
/// Reserve torque `τ_r = R_opt·x_r` with `x_r` an unbounded "activation"; its cost is
/// `weight·x_r^p` in the power criteria (as OpenSim's CoordinateActuators with
/// `optimal_force = R_opt`: the defaults R_opt = 1 N·m, weight 1 match
/// gait10dof_Reserve_Actuators.xml and make reserves far more expensive than muscles), and
/// `weight·x_r` (linear) in min-max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reserves {
    /// Optimal torque R_opt (N·m).
    pub optimal_torque: f64,
    /// Cost weight (dimensionless).
    pub weight: f64,
}

impl Default for Reserves {
    fn default() -> Self {
        Self {
            optimal_torque: 1.0,
            weight: 1.0,
        }
    }
}

/// Result of one frame (reused between frames; vectors keep their capacity).
#[derive(Debug, Clone, PartialEq)]
pub struct FrameResult {
    /// Muscle tendon forces (N), one per muscle.
    pub forces: Vec<f64>,
    /// Activations in [0, 1] for the Hill criteria; for the others the relative load `F/F_max`.
    pub activations: Vec<f64>,
    /// Reserve torque per joint (N·m, CCW on the distal side), zero without reserves.
    pub reserve_torques: Vec<f64>,
    /// Frame outcome.
    pub outcome: Outcome,
    /// Objective value in the solver's normalised units (cubic stress: `Σ (σ/σ_ref)³` with
    /// `σ_ref` the largest `σ_max`; activation: `Σ aᵖ` (+ reserves); min-max: the maximum).
    pub cost: f64,
}

impl Default for FrameResult {
    fn default() -> Self {
        Self {
            forces: vec![],
            activations: vec![],
            reserve_torques: vec![],
            outcome: Outcome::MaxIterations,
            cost: f64::NAN,
        }
    }
}

/// Per-study load-sharing engine: criterion, options, scratch buffers and warm start.
#[derive(Debug, Clone)]
pub struct LoadSharing {
    /// Criterion.
    pub criterion: Criterion,
    /// Solver options.
    pub options: SharingOptions,
    /// Reserve actuators (None = off).
    pub reserves: Option<Reserves>,
    ws: Workspace,
    a: Vec<f64>,
    b: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    w: Vec<f64>,
    x: Vec<f64>,
    scale: Vec<f64>,
    fp: Vec<f64>,
}

impl LoadSharing {
    /// New engine.
    ///
    /// # Errors
    /// [`MuscleError::InvalidParameter`] for an exponent ≤ 1 or invalid reserve parameters.
    pub fn new(
        criterion: Criterion,
        options: SharingOptions,
        reserves: Option<Reserves>,
    ) -> Result<Self, MuscleError> {
        if let Criterion::Activation { exponent } = criterion {
            if !(exponent > 1.0 && exponent.is_finite()) {
                return Err(MuscleError::InvalidParameter {
                    muscle: "criterion activation".into(),
                    field: "exponent",
                    value: exponent,
                });
            }
        }
        if let Some(r) = reserves {
            for (field, v) in [("optimal_torque", r.optimal_torque), ("weight", r.weight)] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err(MuscleError::InvalidParameter {
                        muscle: "reserves".into(),
                        field,
                        value: v,
                    });
                }
            }
        }
        Ok(Self {
            criterion,
            options,
            reserves,
            ws: Workspace::new(),
            a: vec![],
            b: vec![],
            lb: vec![],
            ub: vec![],
            w: vec![],
            x: vec![],
            scale: vec![],
            fp: vec![],
        })
    }

    /// The solver workspace (multipliers of the last solve, statistics).
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }

    /// The problem of the last [`LoadSharing::solve_frame`] call (for independent checks).
    pub fn last_problem(&self, k: usize) -> Problem<'_> {
        Problem {
            k,
            n: self.lb.len(),
            ng: 0,
            a: &self.a,
            g: &[],
            b: &self.b,
            lb: &self.lb,
            ub: &self.ub,
            w: &self.w,
            n_main: self.scale.len(),
        }
    }

    /// The solver's variables of the last frame (muscles first, then reserves `+`/`−` per joint).
    pub fn last_x(&self) -> &[f64] {
        &self.x
    }

    /// Solve one frame.
    ///
    /// * `arms`: moment arms (m), joint-major `k × m` as from [`MuscleSet::moment_arms`];
    /// * `l_mt`, `v_mt`: path lengths (m) and lengthening velocities (m/s) per muscle (used by
    ///   the Hill criteria; a path not longer than its tendon slack length gives a slack muscle,
    ///   F_active = F_passive = 0);
    /// * `torques`: net joint torques (N·m, CCW on the distal side) to be produced, length k.
    ///
    /// # Errors
    /// [`MuscleError::Problem`] for inconsistent lengths or non-finite data.
    pub fn solve_frame(
        &mut self,
        set: &MuscleSet,
        arms: &[f64],
        l_mt: &[f64],
        v_mt: &[f64],
        torques: &[f64],
        out: &mut FrameResult,
    ) -> Result<(), MuscleError> {
        let m = set.len();
        let k = set.joints.len();
        if arms.len() != k * m || l_mt.len() != m || v_mt.len() != m || torques.len() != k {
            return Err(MuscleError::Problem(format!(
                "frame data lengths: arms {} (expected {}), l_mt {} / v_mt {} (expected {m}), torques {} (expected {k})",
                arms.len(),
                k * m,
                l_mt.len(),
                v_mt.len(),
                torques.len()
            )));
        }
        let nr = if self.reserves.is_some() { 2 * k } else { 0 };
        let n = m + nr;
        for v in [&mut self.lb, &mut self.ub, &mut self.w, &mut self.x] {
            v.resize(n, 0.0);
        }
        self.a.resize(k * n, 0.0);
        self.b.resize(k, 0.0);
        self.scale.resize(m, 0.0);
        self.fp.resize(m, 0.0);
        let hill = matches!(
            self.criterion,
            Criterion::Activation { .. } | Criterion::CubicStress { hill: true }
        );
        let sigma_ref = set
            .muscles
            .iter()
            .fold(0.0f64, |s, mu| s.max(mu.sigma_max))
            .max(f64::MIN_POSITIVE);
        for (j, mu) in set.muscles.iter().enumerate() {
            let fmax = mu.hill.max_isometric_force;
            let (fa, fp) = if hill {
                if !(l_mt[j].is_finite() && v_mt[j].is_finite()) {
                    return Err(MuscleError::Problem(format!(
                        "muscle '{}': path length {} m / velocity {} m/s not finite",
                        mu.name, l_mt[j], v_mt[j]
                    )));
                }
                mu.hill
                    .rigid_tendon_force(l_mt[j], v_mt[j])
                    .unwrap_or((0.0, 0.0))
            } else {
                (0.0, 0.0)
            };
            let fa = fa.max(0.0);
            self.fp[j] = fp;
            let (scale, lb, ub, w) = match self.criterion {
                Criterion::PseudoInverse => (1.0, 0.0, f64::INFINITY, 1.0),
                Criterion::CubicStress { hill: false } => (
                    fmax,
                    mu.sigma_min / mu.sigma_max,
                    1.0,
                    (mu.sigma_max / sigma_ref).powi(3),
                ),
                Criterion::CubicStress { hill: true } => (
                    fa,
                    0.0,
                    1.0,
                    (fa / (mu.pcsa * sigma_ref)).powi(3).max(1e-12),
                ),
                Criterion::Activation { .. } => (fa, 0.0, 1.0, 1.0),
                Criterion::MinMax => (fmax, 0.0, 1.0, 1.0),
            };
            self.scale[j] = scale;
            self.lb[j] = lb;
            self.ub[j] = ub;
            self.w[j] = w;
        }
        for i in 0..k {
            let mut bi = torques[i];
            for j in 0..m {
                let r = arms[i * m + j];
                self.a[i * n + j] = r * self.scale[j];
                bi -= r * self.fp[j];
            }
            self.b[i] = bi;
            if let Some(res) = self.reserves {
                for c in 0..nr {
                    let sign = if c == 2 * i {
                        1.0
                    } else if c == 2 * i + 1 {
                        -1.0
                    } else {
                        0.0
                    };
                    self.a[i * n + m + c] = sign * res.optimal_torque;
                }
            }
        }
        if let Some(res) = self.reserves {
            for c in 0..nr {
                self.lb[m + c] = 0.0;
                self.ub[m + c] = f64::INFINITY;
                self.w[m + c] = res.weight;
            }
        }
        let prob = Problem {
            k,
            n,
            ng: 0,
            a: &self.a,
            g: &[],
            b: &self.b,
            lb: &self.lb,
            ub: &self.ub,
            w: &self.w,
            n_main: m,
        };
        let mut y: [f64; 0] = [];
        let outcome = match self.criterion {
            Criterion::PseudoInverse => {
                self.ws
                    .solve_pseudo_inverse(&prob, &self.options, &mut self.x, &mut y)?
            }
            Criterion::CubicStress { .. } => {
                self.ws
                    .solve_power(&prob, 3.0, &self.options, &mut self.x, &mut y)?
            }
            Criterion::Activation { exponent } => {
                self.ws
                    .solve_power(&prob, exponent, &self.options, &mut self.x, &mut y)?
            }
            Criterion::MinMax => self
                .ws
                .solve_minmax(&prob, &self.options, &mut self.x, &mut y)?,
        };
        out.forces.resize(m, 0.0);
        out.activations.resize(m, 0.0);
        out.reserve_torques.resize(k, 0.0);
        for (j, mu) in set.muscles.iter().enumerate() {
            let x = self.x[j];
            let fmax = mu.hill.max_isometric_force;
            let (f, a) = match self.criterion {
                Criterion::PseudoInverse => (x, x / fmax),
                Criterion::CubicStress { hill: false } | Criterion::MinMax => (x * fmax, x),
                Criterion::CubicStress { hill: true } | Criterion::Activation { .. } => {
                    (x * self.scale[j] + self.fp[j], x)
                }
            };
            out.forces[j] = f;
            out.activations[j] = a;
        }
        if let Some(res) = self.reserves {
            for i in 0..k {
                out.reserve_torques[i] =
                    res.optimal_torque * (self.x[m + 2 * i] - self.x[m + 2 * i + 1]);
            }
        } else {
            out.reserve_torques.fill(0.0);
        }
        out.cost = self.ws.last().cost;
        out.outcome = outcome;
        Ok(())
    }
}
