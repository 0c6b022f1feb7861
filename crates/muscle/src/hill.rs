//! Four-element Hill-type muscle (seed 003): contractile element (active force–length ×
//! force–velocity), parallel elastic element, series elastic tendon and fibre damping, with
//! activation in [0, 1].
//!
//! # Curves
//! The smooth normalised curves of De Groote, Kinney, Rao & Fregly (2016), "Evaluation of direct
//! collocation optimal control problem formulations for solving the muscle redundancy problem",
//! Ann. Biomed. Eng. 44:2922–2936, Supplementary material (eqs. S1–S4):
//! * active force–length `f_L(l̃) = Σ_{i=1..3} b1i·exp(−½ (l̃ − b2i)² / (b3i + b4i l̃)²)`;
//! * force–velocity `f_V(ṽ) = d1·ln((d2 ṽ + d3) + √((d2 ṽ + d3)² + 1)) + d4`, with `ṽ` the fibre
//!   velocity in units of `v_max` (negative = shortening);
//! * passive force–length `f_PE(l̃) = (exp(kPE (l̃ − 1)/e0) − 1)/(exp(kPE) − 1)`, kPE = 4, e0 = 0.6;
//! * tendon force–strain `f_T(l̃_T) = c1·exp(kT (l̃_T − c2)) − c3`, kT = 35, c1 = 0.2,
//!   c2 = 0.995, c3 = 0.25 (≈ 4.9 % strain at `F_max`).
//!
//! The damping element is the fibre damping of Millard, Uchida, Seth & Delp (2013), J. Biomech.
//! Eng. 135:021005: `F_D = F_max·β·ṽ`, β = 0.1 by default (it makes the contraction dynamics
//! solvable for every activation, including a = 0).
//!
//! Pennation: constant fibre-projected height, `l_M sin α = l_opt sin α_opt` (Millard 2013).
//! Fibre force along the fibre `F_M = F_max (a f_L f_V + f_PE + β ṽ)`; along the tendon
//! `F_M cos α`; equilibrium with an elastic tendon: `F_M cos α = F_max f_T(l_T / l_TS)`,
//! `l_MT = l_T + l_M cos α`.
//!
//! Activation dynamics (Thelen 2003, J. Biomech. Eng. 125:70–77, eq. 1–2, as in OpenSim):
//! `ȧ = (e − a)/τ(e, a)`, `τ = τ_act (0.5 + 1.5 a)` when `e > a`, else `τ_deact/(0.5 + 1.5 a)`;
//! default `τ_act = 10 ms`, `τ_deact = 40 ms` (the values in gait10dof18musc.osim).

use crate::MuscleError;

const B1: [f64; 3] = [0.814_483_478_343_008, 0.433_004_984_392_647, 0.1];
const B2: [f64; 3] = [1.055_033_428_970_575, 0.716_775_817_891_385, 1.0];
const B3: [f64; 3] = [
    0.162_384_573_599_574,
    -0.029_947_116_045_735,
    0.353_553_390_593_274,
];
const B4: [f64; 3] = [0.063_303_448_465_465, 0.200_356_847_296_188, 0.0];
const D1: f64 = -0.318_323_436_899_127;
const D2: f64 = -8.149_156_043_475_25;
const D3: f64 = -0.374_121_508_647_863;
const D4: f64 = 0.885_644_059_915_004;
const KPE: f64 = 4.0;
const E0: f64 = 0.6;
const KT: f64 = 35.0;
const C1: f64 = 0.2;
const C2: f64 = 0.995;
const C3: f64 = 0.25;

/// Active force–length multiplier `f_L(l̃)` (dimensionless) at normalised fibre length
/// `l̃ = l_M / l_opt` (De Groote 2016, eq. S2).
pub fn active_force_length(l: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..3 {
        let w = B3[i] + B4[i] * l;
        let d = l - B2[i];
        s += B1[i] * (-0.5 * d * d / (w * w)).exp();
    }
    s
}

/// Force–velocity multiplier `f_V(ṽ)` (dimensionless); `ṽ = v_M / v_max`, negative when shortening
/// (De Groote 2016, eq. S4). Strictly increasing, ≈ 1 at ṽ = 0, ≈ 0 at ṽ = −1, ≈ 1.8 at ṽ = 1.
pub fn force_velocity(v: f64) -> f64 {
    let z = D2 * v + D3;
    D1 * (z + (z * z + 1.0).sqrt()).ln() + D4
}

/// Derivative `d f_V / d ṽ`.
pub fn force_velocity_derivative(v: f64) -> f64 {
    let z = D2 * v + D3;
    D1 * D2 / (z * z + 1.0).sqrt()
}

/// Inverse of [`force_velocity`]: the normalised velocity at which `f_V = f`.
pub fn force_velocity_inverse(f: f64) -> f64 {
    ((((f - D4) / D1).sinh()) - D3) / D2
}

/// Passive (parallel elastic) force–length multiplier `f_PE(l̃)` (De Groote 2016, eq. S3);
/// zero at `l̃ = 1`, one at `l̃ = 1.6`. Negative below `l̃ = 1` (clamped to 0 here: a slack
/// parallel element does not push).
pub fn passive_force_length(l: f64) -> f64 {
    let v = ((KPE * (l - 1.0) / E0).exp() - 1.0) / (KPE.exp() - 1.0);
    v.max(0.0)
}

/// Tendon force–strain multiplier `f_T(l̃_T)`, `l̃_T = l_T / l_TS` (De Groote 2016, eq. S1),
/// clamped at 0 for a slack tendon.
pub fn tendon_force_length(lt: f64) -> f64 {
    (C1 * (KT * (lt - C2)).exp() - C3).max(0.0)
}

/// Inverse of [`tendon_force_length`] for `f ≥ 0`: normalised tendon length at force `f`.
pub fn tendon_length_at_force(f: f64) -> f64 {
    C2 + ((f.max(0.0) + C3) / C1).ln() / KT
}

/// Parameters of one Hill-type muscle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HillParams {
    /// Maximal isometric force `F_max` (N).
    pub max_isometric_force: f64,
    /// Optimal fibre length `l_opt` (m).
    pub optimal_fibre_length: f64,
    /// Tendon slack length `l_TS` (m).
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length `α_opt` (rad).
    pub pennation_at_optimal: f64,
    /// Maximal contraction velocity `v_max` (m/s); default 10 `l_opt`/s.
    pub max_contraction_velocity: f64,
    /// Normalised fibre damping β (dimensionless, force per `F_max` per unit `ṽ`).
    pub damping: f64,
    /// Activation time constant τ_act (s).
    pub activation_time: f64,
    /// Deactivation time constant τ_deact (s).
    pub deactivation_time: f64,
}

impl HillParams {
    /// Parameters with the defaults documented in the module: `v_max = 10 l_opt/s`, β = 0.1,
    /// τ_act = 0.01 s, τ_deact = 0.04 s.
    pub fn new(f_max: f64, l_opt: f64, l_ts: f64, alpha_opt: f64) -> Self {
        Self {
            max_isometric_force: f_max,
            optimal_fibre_length: l_opt,
            tendon_slack_length: l_ts,
            pennation_at_optimal: alpha_opt,
            max_contraction_velocity: 10.0 * l_opt,
            damping: 0.1,
            activation_time: 0.01,
            deactivation_time: 0.04,
        }
    }

    /// Check the parameters are finite and physically meaningful.
    ///
    /// # Errors
    /// [`MuscleError::InvalidParameter`] naming the offending field.
    pub fn validate(&self, muscle: &str) -> Result<(), MuscleError> {
        let checks: [(&str, f64, bool); 8] = [
            (
                "max_isometric_force",
                self.max_isometric_force,
                self.max_isometric_force > 0.0,
            ),
            (
                "optimal_fibre_length",
                self.optimal_fibre_length,
                self.optimal_fibre_length > 0.0,
            ),
            (
                "tendon_slack_length",
                self.tendon_slack_length,
                self.tendon_slack_length >= 0.0,
            ),
            (
                "pennation_at_optimal",
                self.pennation_at_optimal,
                (0.0..1.4).contains(&self.pennation_at_optimal),
            ),
            (
                "max_contraction_velocity",
                self.max_contraction_velocity,
                self.max_contraction_velocity > 0.0,
            ),
            ("damping", self.damping, self.damping >= 0.0),
            (
                "activation_time",
                self.activation_time,
                self.activation_time > 0.0,
            ),
            (
                "deactivation_time",
                self.deactivation_time,
                self.deactivation_time > 0.0,
            ),
        ];
        for (field, value, ok) in checks {
            if !(ok && value.is_finite()) {
                return Err(MuscleError::InvalidParameter {
                    muscle: muscle.to_string(),
                    field,
                    value,
                });
            }
        }
        Ok(())
    }

    /// Fibre length `l_M` (m) and pennation `α` (rad) given the muscle–tendon length `l_mt` and
    /// tendon length `l_t` (m): `l_M cos α = l_mt − l_t`, `l_M sin α = l_opt sin α_opt`.
    /// Returns `None` when `l_mt − l_t ≤ 0` (the fibre would be folded back).
    pub fn fibre_from_mt(&self, l_mt: f64, l_t: f64) -> Option<(f64, f64)> {
        let x = l_mt - l_t;
        if !(x > 0.0) {
            return None;
        }
        let h = self.optimal_fibre_length * self.pennation_at_optimal.sin();
        let lm = x.hypot(h);
        Some((lm, (h / lm).asin()))
    }

    /// Rigid-tendon static form (for load sharing): with `l_T = l_TS`, fibre length and velocity
    /// follow from the path length `l_mt` (m) and lengthening velocity `v_mt` (m/s); the tendon
    /// force is `F = a·active + passive` with
    /// `active = F_max f_L(l̃) f_V(ṽ) cos α` and `passive = F_max f_PE(l̃) cos α` (N).
    /// Damping is not included in this form (it is a forward-simulation stabiliser).
    /// Returns `(active, passive)`.
    ///
    /// # Errors
    /// [`MuscleError::FibreCollapsed`] when `l_mt ≤ l_TS`.
    pub fn rigid_tendon_force(&self, l_mt: f64, v_mt: f64) -> Result<(f64, f64), MuscleError> {
        let (lm, alpha) = self.fibre_from_mt(l_mt, self.tendon_slack_length).ok_or(
            MuscleError::FibreCollapsed {
                l_mt,
                l_ts: self.tendon_slack_length,
            },
        )?;
        let c = alpha.cos();
        // d(l_M)/dt with constant height: l_M l̇_M = x ẋ, x = l_M cos α, ẋ = v_mt.
        let vm = v_mt * c;
        let lt = lm / self.optimal_fibre_length;
        let vt = vm / self.max_contraction_velocity;
        let f = self.max_isometric_force;
        Ok((
            f * active_force_length(lt) * force_velocity(vt) * c,
            f * passive_force_length(lt) * c,
        ))
    }

    /// Activation derivative `ȧ` (1/s) for excitation `e` and activation `a` (both clamped to
    /// [0, 1]); Thelen 2003 eqs. 1–2.
    pub fn activation_derivative(&self, e: f64, a: f64) -> f64 {
        let e = e.clamp(0.0, 1.0);
        let a = a.clamp(0.0, 1.0);
        let tau = if e > a {
            self.activation_time * (0.5 + 1.5 * a)
        } else {
            self.deactivation_time / (0.5 + 1.5 * a)
        };
        (e - a) / tau
    }

    /// Fibre velocity `v_M` (m/s, positive lengthening) for an elastic tendon, given activation
    /// `a`, muscle–tendon length `l_mt` (m) and fibre length `l_m` (m): solves
    /// `a f_L f_V(ṽ) + β ṽ = f_T / cos α − f_PE` for ṽ. With β > 0 the left side is strictly
    /// increasing in ṽ, so the root is unique; it is found by safeguarded Newton on a bracket.
    ///
    /// # Errors
    /// [`MuscleError::FibreCollapsed`] if `l_m` is not above the pennation height or the fibre
    /// is longer than the whole path; [`MuscleError::InvalidParameter`] if β = 0 and `a f_L = 0`
    /// (the equation has no unique solution); [`MuscleError::NoConvergence`] otherwise.
    pub fn fibre_velocity(&self, a: f64, l_mt: f64, l_m: f64) -> Result<f64, MuscleError> {
        let h = self.optimal_fibre_length * self.pennation_at_optimal.sin();
        if !(l_m > h * (1.0 + 1e-12)) || !(l_m.is_finite()) {
            return Err(MuscleError::FibreCollapsed {
                l_mt,
                l_ts: self.tendon_slack_length,
            });
        }
        let cos_a = (1.0 - (h / l_m).powi(2)).sqrt();
        let l_t = l_mt - l_m * cos_a;
        let lmn = l_m / self.optimal_fibre_length;
        let ft = tendon_force_length(l_t / self.tendon_slack_length.max(f64::MIN_POSITIVE));
        let rhs = ft / cos_a - passive_force_length(lmn);
        let k = a.clamp(0.0, 1.0) * active_force_length(lmn);
        let beta = self.damping;
        if beta <= 0.0 && k <= 0.0 {
            return Err(MuscleError::InvalidParameter {
                muscle: String::new(),
                field: "damping",
                value: beta,
            });
        }
        let g = |v: f64| k * force_velocity(v) + beta * v - rhs;
        let dg = |v: f64| k * force_velocity_derivative(v) + beta;
        // Bracket: g is increasing; expand until the sign changes.
        let (mut lo, mut hi) = (-1.0, 1.0);
        let mut n = 0;
        while g(lo) > 0.0 {
            lo *= 2.0;
            n += 1;
            if n > 200 {
                return Err(MuscleError::NoConvergence {
                    what: "fibre velocity bracket",
                });
            }
        }
        while g(hi) < 0.0 {
            hi *= 2.0;
            n += 1;
            if n > 200 {
                return Err(MuscleError::NoConvergence {
                    what: "fibre velocity bracket",
                });
            }
        }
        let mut v = 0.5 * (lo + hi);
        for _ in 0..200 {
            let gv = g(v);
            if gv.abs() <= 1e-13 * (1.0 + rhs.abs()) {
                return Ok(v * self.max_contraction_velocity);
            }
            if gv > 0.0 {
                hi = v;
            } else {
                lo = v;
            }
            let step = v - gv / dg(v);
            v = if step > lo && step < hi {
                step
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo < 1e-15 * (1.0 + v.abs()) {
                return Ok(v * self.max_contraction_velocity);
            }
        }
        Err(MuscleError::NoConvergence {
            what: "fibre velocity",
        })
    }

    /// State derivative for forward simulation with state `[a, l_M]`, excitation `e` and
    /// muscle–tendon length `l_mt` (m): returns `[ȧ (1/s), l̇_M (m/s)]`.
    ///
    /// # Errors
    /// As [`HillParams::fibre_velocity`].
    pub fn state_derivative(
        &self,
        e: f64,
        a: f64,
        l_m: f64,
        l_mt: f64,
    ) -> Result<[f64; 2], MuscleError> {
        Ok([
            self.activation_derivative(e, a),
            self.fibre_velocity(a, l_mt, l_m)?,
        ])
    }

    /// Tendon force (N) for an elastic tendon at muscle–tendon length `l_mt` and fibre length
    /// `l_m` (m).
    ///
    /// # Errors
    /// [`MuscleError::FibreCollapsed`] if `l_m` is not above the pennation height.
    pub fn tendon_force(&self, l_mt: f64, l_m: f64) -> Result<f64, MuscleError> {
        let h = self.optimal_fibre_length * self.pennation_at_optimal.sin();
        if !(l_m > h) {
            return Err(MuscleError::FibreCollapsed {
                l_mt,
                l_ts: self.tendon_slack_length,
            });
        }
        let cos_a = (1.0 - (h / l_m).powi(2)).sqrt();
        let l_t = l_mt - l_m * cos_a;
        Ok(self.max_isometric_force * tendon_force_length(l_t / self.tendon_slack_length))
    }
}

/// Optional exponential passive joint torque (seed 003's τ_pas: ligaments and joint limits), of
/// the double-exponential form used by Anderson & Pandy (1999, Comput. Methods Biomech. Biomed.
/// Eng. 2:201–231) and Riener & Edrich (1999):
/// `τ = k1 exp(−k2 (θ − θ_lo)) − k3 exp(−k4 (θ_hi − θ)) − c θ̇` (N·m), with θ the joint angle
/// (rad, CCW of the distal segment relative to the proximal one) and θ̇ (rad/s). It pushes the joint
/// back inside `[θ_lo, θ_hi]`. Off by default: the crate never adds it unless the caller does.
/// No default coefficients are claimed to be fitted to data; the caller supplies them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PassiveJointTorque {
    /// Lower angle θ_lo (rad) at which the lower limit torque is `k1`.
    pub lower: f64,
    /// Upper angle θ_hi (rad) at which the upper limit torque is `k3`.
    pub upper: f64,
    /// Lower-limit torque scale k1 (N·m).
    pub k1: f64,
    /// Lower-limit decay k2 (1/rad).
    pub k2: f64,
    /// Upper-limit torque scale k3 (N·m).
    pub k3: f64,
    /// Upper-limit decay k4 (1/rad).
    pub k4: f64,
    /// Viscous damping c (N·m·s/rad).
    pub damping: f64,
}

impl PassiveJointTorque {
    /// Passive torque (N·m) at angle `theta` (rad) and angular velocity `omega` (rad/s).
    pub fn torque(&self, theta: f64, omega: f64) -> f64 {
        self.k1 * (-self.k2 * (theta - self.lower)).exp()
            - self.k3 * (-self.k4 * (self.upper - theta)).exp()
            - self.damping * omega
    }
}
