//! Planar three-segment pendulum ("leg" hanging from a fixed hip) with uniform slender
//! segments, used for energy tests and benchmarks. Shared with tools/golden/ode_scipy.py.
//!
//! Generalised coordinates: absolute segment angles φ_i from the downward vertical (rad,
//! counter-clockwise positive), state y = [φ1, φ2, φ3, φ̇1, φ̇2, φ̇3]. Segment i has mass m_i
//! (kg), length l_i (m), centre of mass at l_i/2 and inertia m_i l_i²/12 about it. Equations
//! of motion (Lagrange): M(φ) φ̈ + S(φ) φ̇² + G(φ) = 0 with
//! M_ii = I_i + m_i c_i² + l_i² Σ_{k>i} m_k, M_ij = b_ij cos(φ_i − φ_j),
//! b_ij = l_i (m_j c_j + l_j Σ_{k>j} m_k) for i < j, S_ij = b_ij sin(φ_i − φ_j),
//! G_i = g sin φ_i (m_i c_i + l_i Σ_{k>i} m_k).

use myodyn_ode::{OdeSystem, RhsError};

/// Thigh, shank, foot masses (kg) and lengths (m) from issue 5.
pub const M: [f64; 3] = [7.5, 3.5, 1.1];
/// Segment lengths (m).
pub const LEN: [f64; 3] = [0.42, 0.43, 0.2];
/// Gravity (m/s²).
pub const GRAV: f64 = 9.81;
/// Initial absolute angles: hip flexion 0.6 rad, knee flexion 0.9 rad, ankle 0.1 rad
/// (foot at a right angle to the shank plus 0.1 rad).
pub const PHI0: [f64; 3] = [
    0.6,
    0.6 - 0.9,
    0.6 - 0.9 + std::f64::consts::FRAC_PI_2 + 0.1,
];

pub struct Leg3;

fn coeffs() -> ([f64; 3], [[f64; 3]; 3], [f64; 3]) {
    let c = [LEN[0] / 2.0, LEN[1] / 2.0, LEN[2] / 2.0];
    let below = |i: usize| -> f64 { M[i + 1..].iter().sum() };
    let mut diag = [0.0; 3];
    let mut b = [[0.0; 3]; 3];
    let mut grav = [0.0; 3];
    for i in 0..3 {
        diag[i] = M[i] * LEN[i] * LEN[i] / 12.0 + M[i] * c[i] * c[i] + LEN[i] * LEN[i] * below(i);
        grav[i] = GRAV * (M[i] * c[i] + LEN[i] * below(i));
        for j in i + 1..3 {
            b[i][j] = LEN[i] * (M[j] * c[j] + LEN[j] * below(j));
            b[j][i] = b[i][j];
        }
    }
    (diag, b, grav)
}

impl OdeSystem for Leg3 {
    fn dim(&self) -> usize {
        6
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), RhsError> {
        let (diag, b, grav) = coeffs();
        let mut m = [[0.0; 3]; 3];
        let mut r = [0.0; 3];
        for i in 0..3 {
            m[i][i] = diag[i];
            r[i] = -grav[i] * y[i].sin();
            for j in 0..3 {
                if i != j {
                    let d = y[i] - y[j];
                    m[i][j] = b[i][j] * d.cos();
                    r[i] -= b[i][j] * d.sin() * y[3 + j] * y[3 + j];
                }
            }
        }
        // Solve the symmetric positive definite 3×3 system by Cholesky.
        let l00 = m[0][0].sqrt();
        let l10 = m[1][0] / l00;
        let l20 = m[2][0] / l00;
        let l11 = (m[1][1] - l10 * l10).sqrt();
        let l21 = (m[2][1] - l20 * l10) / l11;
        let l22 = (m[2][2] - l20 * l20 - l21 * l21).sqrt();
        let z0 = r[0] / l00;
        let z1 = (r[1] - l10 * z0) / l11;
        let z2 = (r[2] - l20 * z0 - l21 * z1) / l22;
        let a2 = z2 / l22;
        let a1 = (z1 - l21 * a2) / l11;
        let a0 = (z0 - l10 * a1 - l20 * a2) / l00;
        dy[..3].copy_from_slice(&y[3..]);
        dy[3] = a0;
        dy[4] = a1;
        dy[5] = a2;
        Ok(())
    }
}

/// Total mechanical energy (J), potential zero at the hip height.
pub fn leg_energy(y: &[f64]) -> f64 {
    let (diag, b, grav) = coeffs();
    let mut t = 0.0;
    let mut v = 0.0;
    for i in 0..3 {
        v -= grav[i] * y[i].cos();
        for j in 0..3 {
            let mij = if i == j {
                diag[i]
            } else {
                b[i][j] * (y[i] - y[j]).cos()
            };
            t += 0.5 * mij * y[3 + i] * y[3 + j];
        }
    }
    t + v
}
