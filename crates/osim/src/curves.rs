//! Millard (2013) muscle curves as OpenSim 4.6 builds them from a muscle's parameters.
//!
//! Each curve is a chain of quintic Bézier segments (OpenSim's `SmoothSegmentedFunction`),
//! each segment a "corner" between two points with given slopes: the control points are the
//! two points, and twice each of the points `p + c·(C − p)` on the way to the intersection `C`
//! of their tangent lines, with `c = 0.1 + 0.8·curviness`. A value at `x` is the Bézier `y(u)` at
//! the `u` where `x(u) = x` (solved here by safeguarded Newton to machine precision; OpenSim's
//! tolerance is 2.2e-14 in x); outside the curve's domain it is extended linearly with the end
//! slope.
//!
//! * [`MillardCurves::active_force_length`]: OpenSim `ActiveForceLengthCurve` (five segments;
//!   `min_norm_active_fiber_length` 0.4441, `transition_norm_fiber_length` 0.73,
//!   `max_norm_active_fiber_length` 1.8123, `shallow_ascending_slope` 0.8616, `minimum_value` 0.1).
//! * [`MillardCurves::force_velocity`]: `ForceVelocityCurve` (four segments; argument in units of
//!   `v_max`, negative shortening).
//! * [`MillardCurves::fiber_force_length`]: `FiberForceLengthCurve` (passive; optional stiffnesses
//!   and curviness from the strains when all three are absent, as OpenSim).
//! * [`MillardCurves::tendon_force_length`]: `TendonForceLengthCurve` (argument: normalised tendon
//!   length `l_T / l_TS`).
//!
//! [`MillardMuscle`] is the rigid-tendon capacity OpenSim's Static Optimization uses
//! (`Millard2012EquilibriumMuscle::calcInextensibleTendonActiveFiberForce`).

use crate::error::{OsimError, Result};
use crate::model::Muscle;

/// A chain of quintic Bézier segments with linear extensions (OpenSim `SmoothSegmentedFunction`).
#[derive(Debug, Clone, PartialEq)]
pub struct BezierCurve {
    xs: Vec<[f64; 6]>,
    ys: Vec<[f64; 6]>,
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    dydx0: f64,
    dydx1: f64,
}

const BINOM5: [f64; 6] = [1.0, 5.0, 10.0, 10.0, 5.0, 1.0];

fn bezier(u: f64, p: &[f64; 6]) -> f64 {
    let v = 1.0 - u;
    let mut s = 0.0;
    for (i, pi) in p.iter().enumerate() {
        s += BINOM5[i] * u.powi(i as i32) * v.powi(5 - i as i32) * pi;
    }
    s
}

fn bezier_du(u: f64, p: &[f64; 6]) -> f64 {
    let v = 1.0 - u;
    const B4: [f64; 5] = [1.0, 4.0, 6.0, 4.0, 1.0];
    let mut s = 0.0;
    for i in 0..5 {
        s += B4[i] * u.powi(i as i32) * v.powi(4 - i as i32) * (p[i + 1] - p[i]);
    }
    5.0 * s
}

/// Control points of the corner from `(x0, y0)` with slope `dydx0` to `(x1, y1)` with slope
/// `dydx1`, `c` the scaled curviness (OpenSim's `calcQuinticBezierCornerControlPoints`).
fn corner(x0: f64, y0: f64, dydx0: f64, x1: f64, y1: f64, dydx1: f64, c: f64) -> Result<([f64; 6], [f64; 6])> {
    let xc = if (dydx0 - dydx1).abs() > f64::EPSILON.sqrt() {
        (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
    } else {
        0.5 * (x1 + x0)
    };
    let yc = (xc - x1) * dydx1 + y1;
    let a = (xc - x0).powi(2) + (yc - y0).powi(2);
    let b = (xc - x1).powi(2) + (yc - y1).powi(2);
    let d = (x1 - x0).powi(2) + (y1 - y0).powi(2);
    if !(d > a && d > b) {
        return Err(OsimError::Data {
            source_name: "muscle curve".into(),
            message: format!(
                "corner ({x0}, {y0}) slope {dydx0} to ({x1}, {y1}) slope {dydx1}: the tangent lines \
                 do not meet between the points (inconsistent curve parameters)"
            ),
        });
    }
    let (x0m, y0m) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
    let (x1m, y1m) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
    Ok(([x0, x0m, x0m, x1m, x1m, x1], [y0, y0m, y0m, y1m, y1m, y1]))
}

fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

impl BezierCurve {
    fn new(segs: Vec<([f64; 6], [f64; 6])>, x0: f64, x1: f64, y0: f64, y1: f64, dydx0: f64, dydx1: f64) -> Self {
        let (xs, ys) = segs.into_iter().unzip();
        BezierCurve { xs, ys, x0, x1, y0, y1, dydx0, dydx1 }
    }

    /// `(y, dy/dx)` at `x`.
    pub fn eval(&self, x: f64) -> (f64, f64) {
        if x < self.x0 {
            return (self.y0 + self.dydx0 * (x - self.x0), self.dydx0);
        }
        if x > self.x1 {
            return (self.y1 + self.dydx1 * (x - self.x1), self.dydx1);
        }
        if x.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let n = self.xs.len();
        let i = (0..n).find(|&i| x >= self.xs[i][0] && x < self.xs[i][5]).unwrap_or(n - 1);
        let (px, py) = (&self.xs[i], &self.ys[i]);
        // x(u) is non-decreasing on [0, 1]: bracket and Newton.
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut u = ((x - px[0]) / (px[5] - px[0])).clamp(0.0, 1.0);
        for _ in 0..200 {
            let f = bezier(u, px) - x;
            if f == 0.0 {
                break;
            }
            if f < 0.0 {
                lo = u;
            } else {
                hi = u;
            }
            let df = bezier_du(u, px);
            let mut next = if df > 0.0 { u - f / df } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - u).abs() <= 1e-17 || hi - lo <= 1e-16 {
                u = next;
                break;
            }
            u = next;
        }
        let dxdu = bezier_du(u, px);
        (bezier(u, py), bezier_du(u, py) / dxdu)
    }

    /// `y` at `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).0
    }
}

fn get(m: &Muscle, key: &str, default: f64) -> f64 {
    m.params.get(key).copied().unwrap_or(default)
}

fn bad(m: &Muscle, msg: String) -> OsimError {
    OsimError::Invalid {
        file: String::new(),
        line: m.line,
        element: "Millard2012EquilibriumMuscle".into(),
        name: m.name.clone(),
        message: msg,
    }
}

/// The four curves of a `Millard2012EquilibriumMuscle`, built from its parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct MillardCurves {
    /// Active force–length multiplier of normalised fibre length.
    pub active_force_length: BezierCurve,
    /// Force–velocity multiplier of normalised fibre velocity (units of `v_max`).
    pub force_velocity: BezierCurve,
    /// Passive fibre force–length multiplier of normalised fibre length.
    pub fiber_force_length: BezierCurve,
    /// Tendon force–length multiplier of normalised tendon length.
    pub tendon_force_length: BezierCurve,
}

impl MillardCurves {
    /// OpenSim's `ActiveForceLengthCurve` (`createFiberActiveForceLengthCurve` with the plateau
    /// at 1 and curviness 1).
    pub fn active_force_length(x0: f64, x1: f64, x3: f64, dydx: f64, ylow: f64) -> Result<BezierCurve> {
        let x2 = 1.0;
        let root = f64::EPSILON.sqrt();
        let ok = x0 >= 0.0 && x1 > x0 + root && x2 > x1 + root && x3 > x2 + root;
        if !ok || ylow < 0.0 || !(dydx >= 0.0 && dydx < (1.0 - ylow) / (x2 - x1)) {
            return Err(OsimError::Data {
                source_name: "ActiveForceLengthCurve".into(),
                message: format!(
                    "needs 0 <= min {x0} < transition {x1} < 1 < max {x3}, minimum_value {ylow} >= 0, \
                     0 <= shallow_ascending_slope {dydx} < {}",
                    (1.0 - ylow) / (x2 - x1)
                ),
            });
        }
        let c = scale_curviness(1.0);
        let xd = 0.05 * x2;
        let xs = x2 - xd;
        let (y0, dydx0) = (0.0, 0.0);
        let y1 = 1.0 - dydx * (xs - x1);
        let dydx01 = 1.25 * (y1 - y0) / (x1 - x0);
        let (x01, y01) = (x0 + 0.5 * (x1 - x0), y0 + 0.5 * (y1 - y0));
        let (x1s, y1s) = (x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1));
        let (y2, dydx2, y3, dydx3) = (1.0, 0.0, 0.0, 0.0);
        let x23 = (x2 + xd) + 0.5 * (x3 - (x2 + xd));
        let y23 = y2 + 0.5 * (y3 - y2);
        let dydx23 = (y3 - y2) / ((x3 - xd) - (x2 + xd));
        let segs = vec![
            corner(x0, ylow, dydx0, x01, y01, dydx01, c)?,
            corner(x01, y01, dydx01, x1s, y1s, dydx, c)?,
            corner(x1s, y1s, dydx, x2, y2, dydx2, c)?,
            corner(x2, y2, dydx2, x23, y23, dydx23, c)?,
            corner(x23, y23, dydx23, x3, ylow, dydx3, c)?,
        ];
        Ok(BezierCurve::new(segs, x0, x3, ylow, ylow, 0.0, 0.0))
    }

    /// OpenSim's `ForceVelocityCurve` (`createFiberForceVelocityCurve`).
    #[allow(clippy::too_many_arguments)]
    pub fn force_velocity(
        fmax_e: f64,
        dydx_c: f64,
        dydx_near_c: f64,
        dydx_iso: f64,
        dydx_e: f64,
        dydx_near_e: f64,
        conc_curviness: f64,
        ecc_curviness: f64,
    ) -> Result<BezierCurve> {
        if !(fmax_e > 1.0 && (0.0..=1.0).contains(&conc_curviness) && (0.0..=1.0).contains(&ecc_curviness)) {
            return Err(OsimError::Data {
                source_name: "ForceVelocityCurve".into(),
                message: format!(
                    "needs max_eccentric_velocity_force_multiplier {fmax_e} > 1 and curvinesses \
                     {conc_curviness}, {ecc_curviness} in [0, 1]"
                ),
            });
        }
        let (cc, ce) = (scale_curviness(conc_curviness), scale_curviness(ecc_curviness));
        let (xc, yc) = (-1.0, 0.0);
        let xnc = -0.9;
        let ync = yc + 0.5 * dydx_near_c * (xnc - xc) + 0.5 * dydx_c * (xnc - xc);
        let (xi, yi) = (0.0, 1.0);
        let (xe, ye) = (1.0, fmax_e);
        let xne = 0.9;
        let yne = ye + 0.5 * dydx_near_e * (xne - xe) + 0.5 * dydx_e * (xne - xe);
        let segs = vec![
            corner(xc, yc, dydx_c, xnc, ync, dydx_near_c, cc)?,
            corner(xnc, ync, dydx_near_c, xi, yi, dydx_iso, cc)?,
            corner(xi, yi, dydx_iso, xne, yne, dydx_near_e, ce)?,
            corner(xne, yne, dydx_near_e, xe, ye, dydx_e, ce)?,
        ];
        Ok(BezierCurve::new(segs, xc, xe, yc, ye, dydx_c, dydx_e))
    }

    /// OpenSim's `FiberForceLengthCurve` (`createFiberForceLengthCurve`).
    pub fn fiber_force_length(e_zero: f64, e_iso: f64, k_low: f64, k_iso: f64, curviness: f64) -> Result<BezierCurve> {
        if !(e_iso > e_zero && k_iso > 0.0 && k_low > 0.0 && (0.0..=1.0).contains(&curviness)) {
            return Err(OsimError::Data {
                source_name: "FiberForceLengthCurve".into(),
                message: format!(
                    "needs strain_at_one_norm_force {e_iso} > strain_at_zero_force {e_zero}, \
                     stiffnesses {k_low}, {k_iso} > 0, curviness {curviness} in [0, 1]"
                ),
            });
        }
        let c = scale_curviness(curviness);
        let (xz, yz) = (1.0 + e_zero, 0.0);
        let (xi, yi) = (1.0 + e_iso, 1.0);
        let dx = (0.1 * (1.0 / k_iso)).min(0.1 * (xi - xz));
        let xl = xz + dx;
        let xf = xz + 0.5 * (xl - xz);
        let yl = k_low * (xl - xf);
        let segs = vec![corner(xz, yz, 0.0, xl, yl, k_low, c)?, corner(xl, yl, k_low, xi, yi, k_iso, c)?];
        Ok(BezierCurve::new(segs, xz, xi, yz, yi, 0.0, k_iso))
    }

    /// OpenSim's `TendonForceLengthCurve` (`createTendonForceLengthCurve`).
    pub fn tendon_force_length(e_iso: f64, k_iso: f64, f_toe: f64, curviness: f64) -> Result<BezierCurve> {
        if !(e_iso > 0.0 && f_toe > 0.0 && f_toe < 1.0 && k_iso > 0.0 && (0.0..=1.0).contains(&curviness)) {
            return Err(OsimError::Data {
                source_name: "TendonForceLengthCurve".into(),
                message: format!(
                    "needs strain_at_one_norm_force {e_iso} > 0, 0 < norm_force_at_toe_end {f_toe} < 1, \
                     stiffness_at_one_norm_force {k_iso} > 0, curviness {curviness} in [0, 1]"
                ),
            });
        }
        let c = scale_curviness(curviness);
        let xi = 1.0 + e_iso;
        let x_toe = (f_toe - 1.0) / k_iso + xi;
        let x_foot = 1.0 + (x_toe - 1.0) / 10.0;
        let y_toe_mid = 0.5 * f_toe;
        let x_toe_mid = (y_toe_mid - 1.0) / k_iso + xi;
        let dydx_toe_mid = y_toe_mid / (x_toe_mid - x_foot);
        let x_ctrl = x_foot + 0.5 * (x_toe_mid - x_foot);
        let y_ctrl = dydx_toe_mid * (x_ctrl - x_foot);
        let segs = vec![
            corner(1.0, 0.0, 0.0, x_ctrl, y_ctrl, dydx_toe_mid, c)?,
            corner(x_ctrl, y_ctrl, dydx_toe_mid, x_toe, f_toe, k_iso, c)?,
        ];
        Ok(BezierCurve::new(segs, 1.0, x_toe, 0.0, f_toe, 0.0, k_iso))
    }

    /// The curves of `muscle` from its `…Curve.*` parameters (OpenSim's defaults for absent
    /// ones). Errors name the muscle when a parameter set is out of OpenSim's ranges.
    pub fn of(muscle: &Muscle) -> Result<Self> {
        let g = |k: &str, d: f64| get(muscle, k, d);
        let wrap = |r: Result<BezierCurve>| r.map_err(|e| bad(muscle, e.to_string()));
        let afl = wrap(Self::active_force_length(
            g("ActiveForceLengthCurve.min_norm_active_fiber_length", 0.47 - 0.0259),
            g("ActiveForceLengthCurve.transition_norm_fiber_length", 0.73),
            g("ActiveForceLengthCurve.max_norm_active_fiber_length", 1.8123),
            g("ActiveForceLengthCurve.shallow_ascending_slope", 0.8616),
            g("ActiveForceLengthCurve.minimum_value", 0.1),
        ))?;
        let fv = wrap(Self::force_velocity(
            g("ForceVelocityCurve.max_eccentric_velocity_force_multiplier", 1.4),
            g("ForceVelocityCurve.concentric_slope_at_vmax", 0.0),
            g("ForceVelocityCurve.concentric_slope_near_vmax", 0.25),
            g("ForceVelocityCurve.isometric_slope", 5.0),
            g("ForceVelocityCurve.eccentric_slope_at_vmax", 0.0),
            g("ForceVelocityCurve.eccentric_slope_near_vmax", 0.15),
            g("ForceVelocityCurve.concentric_curviness", 0.6),
            g("ForceVelocityCurve.eccentric_curviness", 0.9),
        ))?;
        // Optional properties: all three given, or none (then OpenSim's own choice).
        let opt = |curve: &str, names: [&str; 3]| -> Result<Option<[f64; 3]>> {
            let v: Vec<Option<f64>> = names.iter().map(|n| muscle.params.get(&format!("{curve}.{n}")).copied()).collect();
            match (v[0], v[1], v[2]) {
                (Some(a), Some(b), Some(c)) => Ok(Some([a, b, c])),
                (None, None, None) => Ok(None),
                _ => Err(bad(muscle, format!("{curve}: {names:?} must be all given or all absent (as OpenSim requires)"))),
            }
        };
        let e0 = g("FiberForceLengthCurve.strain_at_zero_force", 0.0);
        let e1 = g("FiberForceLengthCurve.strain_at_one_norm_force", 0.7);
        let [klow, kiso, curv] = opt("FiberForceLengthCurve", ["stiffness_at_low_force", "stiffness_at_one_norm_force", "curviness"])?
            .unwrap_or([0.2, 2.0 / (e1 - e0), 0.75]);
        let fpe = wrap(Self::fiber_force_length(e0, e1, klow, kiso, curv))?;
        let et = g("TendonForceLengthCurve.strain_at_one_norm_force", 0.049);
        let [kt, ftoe, ct] = opt("TendonForceLengthCurve", ["stiffness_at_one_norm_force", "norm_force_at_toe_end", "curviness"])?
            .unwrap_or([1.375 / et, 2.0 / 3.0, 0.5]);
        let tfl = wrap(Self::tendon_force_length(et, kt, ftoe, ct))?;
        Ok(MillardCurves { active_force_length: afl, force_velocity: fv, fiber_force_length: fpe, tendon_force_length: tfl })
    }
}

/// A `Millard2012EquilibriumMuscle` with its curves and pennation model, for the rigid-tendon
/// capacity of OpenSim's Static Optimization.
#[derive(Debug, Clone, PartialEq)]
pub struct MillardMuscle {
    /// Curves.
    pub curves: MillardCurves,
    f_max: f64,
    l_opt: f64,
    l_ts: f64,
    v_max: f64,
    alpha_opt: f64,
    alpha_max: f64,
    height: f64,
    l_min: f64,
    l_min_along: f64,
}

impl MillardMuscle {
    /// Builds the curves and pennation model of `muscle` (any kind; its `…Curve.*` and
    /// `maximum_pennation_angle` parameters are read).
    pub fn new(muscle: &Muscle) -> Result<Self> {
        let curves = MillardCurves::of(muscle)?;
        let l_opt = muscle.optimal_fiber_length;
        let alpha_opt = muscle.pennation_angle_at_optimal;
        let alpha_max = get(muscle, "maximum_pennation_angle", 0.1f64.acos());
        if !(0.0..=std::f64::consts::FRAC_PI_2).contains(&alpha_max) || !(0.0..std::f64::consts::FRAC_PI_2).contains(&alpha_opt) {
            return Err(bad(muscle, format!("pennation angles: at optimal {alpha_opt}, maximum {alpha_max} must be in [0, π/2]")));
        }
        let height = l_opt * alpha_opt.sin();
        // OpenSim: pennated when the maximum angle exceeds SimTK's SignificantReal (ε^⅞).
        let l_min = if alpha_max > f64::EPSILON.powf(0.875) { height / alpha_max.sin() } else { 0.01 * l_opt };
        Ok(MillardMuscle {
            curves,
            f_max: muscle.max_isometric_force,
            l_opt,
            l_ts: muscle.tendon_slack_length,
            v_max: muscle.max_contraction_velocity,
            alpha_opt,
            alpha_max,
            height,
            l_min,
            l_min_along: l_min * alpha_max.cos(),
        })
    }

    /// OpenSim's `MuscleFixedWidthPennationModel::calcPennationAngle` of a fibre length.
    fn pennation(&self, l: f64) -> f64 {
        if self.alpha_opt > f64::EPSILON {
            if l > self.l_min {
                let s = self.height / l;
                if s < self.alpha_max.sin() {
                    s.asin()
                } else {
                    self.alpha_max
                }
            } else {
                self.alpha_max
            }
        } else {
            0.0
        }
    }

    /// (muscle–tendon length m, lengthening speed m/s) => `(F₀ N, l̃_M, ṽ_M, cos α)`: the active
    /// fibre force along the tendon at full activation with a rigid tendon, as OpenSim's
    /// `Millard2012EquilibriumMuscle::calcInextensibleTendonActiveFiberForce` computes it, and the
    /// normalised fibre length and velocity and the pennation cosine used for the velocity.
    ///
    /// OpenSim's `calcActiveFiberForceAlongTendon` projects the force with the pennation angle of
    /// the *normalised* fibre length (`calcPennationAngle(lceN)`, the parallelogram height in m
    /// over a dimensionless length), which makes its projection nearly 1 for every muscle; this
    /// is reproduced, since it is what OpenSim's Static Optimization divides by.
    pub fn rigid_tendon_capacity(&self, l_mt: f64, v_mt: f64) -> (f64, f64, f64, f64) {
        let along = l_mt - self.l_ts;
        let lce = if along >= self.l_min_along { (self.height * self.height + along * along).sqrt() } else { self.l_min };
        let cos_a = self.pennation(lce).cos();
        let vce = v_mt * cos_a;
        let ln = lce / self.l_opt;
        let vn = vce / (self.l_opt * self.v_max);
        if lce <= self.l_min || vce.is_nan() {
            return (0.0, ln, vn, cos_a);
        }
        let fal = self.curves.active_force_length.value(ln);
        let fv = self.curves.force_velocity.value(vn);
        let cos_quirk = self.pennation(ln).cos();
        (self.f_max * (fal * fv) * cos_quirk, ln, vn, cos_a)
    }
}
