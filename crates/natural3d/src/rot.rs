//! Cardan (Tait–Bryan) rotation sequences and the regular driver constraints built on them.
//!
//! A joint's relative orientation is `R = R_{a1}(θ1) · R_{a2}(θ2) · R_{a3}(θ3)`, with `a1, a2, a3`
//! a permutation of the joint-frame axes (0 = x, 1 = y, 2 = z): θ1 about the proximal axis, θ2
//! about the floating axis, θ3 about the distal axis (Grood & Suntay 1983; the ISB
//! recommendations of Wu et al. 2002 use z–x–y for hip, knee and ankle). `R` maps distal-frame
//! components to proximal-frame components, and every entry of it is a scalar product of a
//! proximal unit vector with a distal one, `R_kl = e_kᴾ · e_lᴰ` — the quantities seed 002's
//! eq. (3.2) is made of.
//!
//! ## Driver constraints that stay regular (the choice this crate makes)
//! Seed 002 drives a joint with `Φ = vᵀu − L_v L_u cos φ(t)`, whose gradient vanishes at φ = 0
//! and φ = π (a straight knee) and which cannot tell +φ from −φ. Here each angle is driven by a
//! time-weighted combination of a *pair of perpendicular scalar products* (with
//! `(i, j, k) = (a1, a2, a3)` and ε = ±1 the parity of that permutation):
//!
//! | angle | constraint | value |
//! |---|---|---|
//! | θ1 | `Φ1 = −ε cos φ1 · R_jk − sin φ1 · R_kk` | `cos θ2 · sin(θ1 − φ1)` |
//! | θ2 | `Φ2 = ε R_ik − sin φ2` | `sin θ2 − sin φ2` |
//! | θ3 | `Φ3 = −ε cos φ3 · R_ij − sin φ3 · R_ii` | `cos θ2 · sin(θ3 − φ3)` |
//!
//! At the solution (θ = φ) each gradient equals `ρ · ∂θ_k/∂q` with `ρ = cos φ2 > 0`, for every
//! value of θ1 and θ3 (full turns included) and with the sign of the angle kept, so the Lagrange
//! multiplier λ_k of the driver gives the generalised force of the joint angle directly:
//! `τ_k = −ρ λ_k` (the sign because seed 002 writes the constraint term on the left,
//! `M q̈ + Φ_qᵀ λ = g`). The only singularity left is the Cardan one, θ2 = ±90°, which the
//! sequences are chosen to keep away from (θ2 is ab/adduction or a similar small angle).

use nalgebra::{Matrix3, Vector3};

/// A Cardan sequence: three distinct joint-frame axes (0 = x, 1 = y, 2 = z).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sequence {
    /// `[a1, a2, a3]`: axes of θ1 (proximal), θ2 (floating), θ3 (distal).
    pub axes: [usize; 3],
}

impl Sequence {
    /// x–y–z.
    pub const XYZ: Sequence = Sequence { axes: [0, 1, 2] };
    /// z–x–y (the ISB sequence for hip, knee and ankle with y along the segment).
    pub const ZXY: Sequence = Sequence { axes: [2, 0, 1] };
    /// z–y–x.
    pub const ZYX: Sequence = Sequence { axes: [2, 1, 0] };

    /// A sequence from three axes; `None` unless they are a permutation of 0, 1, 2.
    pub fn new(axes: [usize; 3]) -> Option<Sequence> {
        let mut seen = [false; 3];
        for &a in &axes {
            if a > 2 || seen[a] {
                return None;
            }
            seen[a] = true;
        }
        Some(Sequence { axes })
    }

    /// Parity ε of the permutation (+1 for even: xyz, yzx, zxy; −1 for odd).
    pub fn parity(&self) -> f64 {
        let [i, j, _] = self.axes;
        if (i + 1) % 3 == j {
            1.0
        } else {
            -1.0
        }
    }

    /// `R = R_{a1}(θ1) R_{a2}(θ2) R_{a3}(θ3)` (angles in rad).
    pub fn matrix(&self, theta: [f64; 3]) -> Matrix3<f64> {
        axis_rotation(self.axes[0], theta[0])
            * axis_rotation(self.axes[1], theta[1])
            * axis_rotation(self.axes[2], theta[2])
    }

    /// The angles of `R` (inverse of [`Sequence::matrix`]): θ1, θ3 in (−π, π], θ2 in [−π/2, π/2].
    pub fn angles(&self, r: &Matrix3<f64>) -> [f64; 3] {
        let [i, j, k] = self.axes;
        let e = self.parity();
        let t2 = (e * r[(i, k)]).clamp(-1.0, 1.0).asin();
        let t1 = (-e * r[(j, k)]).atan2(r[(k, k)]);
        let t3 = (-e * r[(i, j)]).atan2(r[(i, i)]);
        [t1, t2, t3]
    }

    /// Driver constraint `k` (0, 1, 2) for prescribed angles `phi` as
    /// `Φ = Σ w · R[row, col] + c`: returns up to two `(row, col, w)` terms and `c`.
    /// See the module docs for the formulas; the gradient is `ρ ∂θ_k/∂q` with
    /// `ρ = cos φ2` ([`Sequence::driver_gain`]).
    pub fn driver(&self, k: usize, phi: [f64; 3]) -> ([(usize, usize, f64); 2], f64) {
        let [i, j, kk] = self.axes;
        let e = self.parity();
        match k {
            0 => ([(j, kk, -e * phi[0].cos()), (kk, kk, -phi[0].sin())], 0.0),
            1 => ([(i, kk, e), (i, kk, 0.0)], -phi[1].sin()),
            _ => ([(i, j, -e * phi[2].cos()), (i, i, -phi[2].sin())], 0.0),
        }
    }

    /// The gain ρ = cos φ2 relating a driver's gradient to the angle's: `∇Φ_k = ρ ∇θ_k`.
    pub fn driver_gain(phi: [f64; 3]) -> f64 {
        phi[1].cos()
    }

    /// Rotation axes of θ1, θ2, θ3 in proximal joint-frame components, at angles `theta`
    /// (columns: e1 = proximal axis, e2 = floating axis, e3 = distal axis).
    pub fn axes_in_proximal(&self, theta: [f64; 3]) -> [Vector3<f64>; 3] {
        let [a1, a2, a3] = self.axes;
        let r1 = axis_rotation(a1, theta[0]);
        let r12 = r1 * axis_rotation(a2, theta[1]);
        [unit(a1), r1 * unit(a2), r12 * unit(a3)]
    }
}

/// Unit vector along axis `a` (0 = x, 1 = y, 2 = z).
pub fn unit(a: usize) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    v[a] = 1.0;
    v
}

/// Rotation by `t` rad about axis `a` (0 = x, 1 = y, 2 = z), right-handed.
pub fn axis_rotation(a: usize, t: f64) -> Matrix3<f64> {
    let (s, c) = t.sin_cos();
    match a {
        0 => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
        1 => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
        _ => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

/// Skew matrix `[v]×` with `[v]× w = v × w`.
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_round_trip_all_sequences() {
        let perms = [
            [0, 1, 2],
            [1, 2, 0],
            [2, 0, 1],
            [0, 2, 1],
            [2, 1, 0],
            [1, 0, 2],
        ];
        for p in perms {
            let s = Sequence::new(p).unwrap();
            for th in [[0.3, -0.4, 2.9], [-3.0, 1.2, -0.1], [0.0, 0.0, 0.0]] {
                let r = s.matrix(th);
                let back = s.angles(&r);
                for k in 0..3 {
                    assert!((back[k] - th[k]).abs() < 1e-12, "{p:?} {th:?} {back:?}");
                }
                // driver value formulas of the module table
                let phi = [th[0] - 0.2, th[1] + 0.1, th[2] + 0.3];
                let vals = [
                    th[1].cos() * (th[0] - phi[0]).sin(),
                    th[1].sin() - phi[1].sin(),
                    th[1].cos() * (th[2] - phi[2]).sin(),
                ];
                for k in 0..3 {
                    let (terms, c) = s.driver(k, phi);
                    let v: f64 = terms.iter().map(|&(a, b, w)| w * r[(a, b)]).sum::<f64>() + c;
                    assert!(
                        (v - vals[k]).abs() < 1e-12,
                        "{p:?} driver {k}: {v} vs {}",
                        vals[k]
                    );
                }
            }
        }
        assert!(Sequence::new([0, 0, 1]).is_none());
    }
}
