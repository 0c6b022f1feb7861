//! OpenSim-compatible signal processing for coordinates and ground reactions.
//!
//! * [`NaturalSpline`] — the interpolating natural spline of odd degree `2m−1` through
//!   `(x_i, y_i)`: the minimiser of `∫(s⁽ᵐ⁾)²` among interpolants (Schoenberg; Woltring 1986,
//!   *Adv. Eng. Software* 8:104). It is what OpenSim's `GCVSpline` computes with its default
//!   error variance 0 (`gcvspl` with `VAR = 0` sets the smoothing parameter `p = 0`, i.e.
//!   interpolation): quintic (m = 3) for coordinates in the ID tool, cubic (m = 2) for
//!   `ExternalForce` data. Natural end conditions: derivatives of order `m … 2m−2` vanish at
//!   both ends; outside the knots the spline continues as its end polynomial of degree `m−1`.
//!   Built as piecewise quintic/cubic Hermite segments whose unknown end derivatives
//!   (orders `1 … m−1` at every knot) solve a block-tridiagonal system.
//! * [`pad_reflect`] — OpenSim `Signal::Pad`: prepend/append `pad` points by point reflection
//!   (`2·x₀ − x_k`), applied to the time column as well.
//! * [`lowpass_iir_opensim`] — OpenSim `Signal::LowpassIIR`: third-order Butterworth
//!   (bilinear transform with prewarping), run forward then backward, with its start-up rule
//!   (the first outputs copy the input).

use nalgebra::DMatrix;

/// A ≤ 3×3 block of the spline's block-tridiagonal system (row-major).
type Block = [[f64; 3]; 3];

/// Interpolating natural spline of degree `2m − 1` (m = 1…4).
#[derive(Debug, Clone, PartialEq)]
pub struct NaturalSpline {
    m: usize,
    x: Vec<f64>,
    /// Polynomial coefficients per interval in `t = (x − x_k)/h_k`, `2m` per interval.
    coef: Vec<f64>,
    /// Derivatives `s⁽ʲ⁾`, `j = 0…m−1`, at the first and last knot (for extrapolation).
    ends: [[f64; 4]; 2],
}

fn factorial_ratio(k: usize, r: usize) -> f64 {
    // k! / (k − r)!
    ((k - r + 1)..=k).map(|v| v as f64).product()
}

/// Inverse of the 2m×2m Hermite matrix mapping polynomial coefficients in t to
/// `[p(0), p'(0), …, p⁽ᵐ⁻¹⁾(0), p(1), …, p⁽ᵐ⁻¹⁾(1)]`.
fn hermite_inverse(m: usize) -> DMatrix<f64> {
    let n = 2 * m;
    let mut h = DMatrix::zeros(n, n);
    for j in 0..m {
        h[(j, j)] = factorial_ratio(j, j);
        for k in j..n {
            h[(m + j, k)] = factorial_ratio(k, j);
        }
    }
    h.try_inverse().expect("Hermite matrix is invertible")
}

/// Row vector giving `p⁽ʳ⁾(t)` as a linear form of the Hermite data.
fn deriv_row(hinv: &DMatrix<f64>, m: usize, r: usize, t: f64) -> Vec<f64> {
    let n = 2 * m;
    (0..n)
        .map(|l| {
            (r..n)
                .map(|k| hinv[(k, l)] * factorial_ratio(k, r) * t.powi((k - r) as i32))
                .sum()
        })
        .collect()
}

impl NaturalSpline {
    /// Interpolating natural spline of half-order `m` (degree `2m−1`) through `(x, y)`.
    ///
    /// Errors (as a message) if `x` is not strictly increasing, lengths differ, `m` is not
    /// in 1…4, there are fewer than `2m` points, or a value is not finite.
    pub fn new(m: usize, x: &[f64], y: &[f64]) -> Result<Self, String> {
        let n = x.len();
        if !(1..=4).contains(&m) {
            return Err(format!("half-order {m} not in 1..=4"));
        }
        if y.len() != n {
            return Err(format!("{} x values but {} y values", n, y.len()));
        }
        if n < 2 * m {
            return Err(format!(
                "{n} points, a degree-{} spline needs at least {}",
                2 * m - 1,
                2 * m
            ));
        }
        if let Some(i) = (0..n).find(|&i| !x[i].is_finite() || !y[i].is_finite()) {
            return Err(format!("non-finite value at index {i}"));
        }
        if let Some(i) = (1..n).find(|&i| x[i] <= x[i - 1]) {
            return Err(format!(
                "x not strictly increasing at index {i} ({} after {})",
                x[i],
                x[i - 1]
            ));
        }
        if m == 2 {
            return Ok(Self::cubic(x, y));
        }
        Self::general(m, x, y)
    }

    /// Natural cubic (m = 2) by the classic tridiagonal system in the knot slopes `d_i`
    /// (continuity of `s''`, `s'' = 0` at both ends), solved by the Thomas algorithm; the same
    /// spline as [`NaturalSpline::general`] with `m = 2`, an order of magnitude faster (the
    /// ground-reaction columns of an ExternalLoads file have thousands of knots).
    fn cubic(x: &[f64], y: &[f64]) -> Self {
        let n = x.len();
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        // Tridiagonal rows: sub[i] d_{i-1} + dia[i] d_i + sup[i] d_{i+1} = r[i].
        let mut cp = vec![0.0; n];
        let mut d = vec![0.0; n];
        for i in 0..n {
            let (sub, dia, sup, r) = if i == 0 {
                (
                    0.0,
                    2.0 / h[0],
                    1.0 / h[0],
                    3.0 * (y[1] - y[0]) / (h[0] * h[0]),
                )
            } else if i == n - 1 {
                let hl = h[n - 2];
                (
                    1.0 / hl,
                    2.0 / hl,
                    0.0,
                    3.0 * (y[n - 1] - y[n - 2]) / (hl * hl),
                )
            } else {
                let (hl, hr) = (h[i - 1], h[i]);
                (
                    1.0 / hl,
                    2.0 * (1.0 / hl + 1.0 / hr),
                    1.0 / hr,
                    3.0 * ((y[i] - y[i - 1]) / (hl * hl) + (y[i + 1] - y[i]) / (hr * hr)),
                )
            };
            let (den, rr) = if i == 0 {
                (dia, r)
            } else {
                (dia - sub * cp[i - 1], r - sub * d[i - 1])
            };
            cp[i] = sup / den;
            d[i] = rr / den;
        }
        for i in (0..n - 1).rev() {
            d[i] -= cp[i] * d[i + 1];
        }
        let mut coef = vec![0.0; (n - 1) * 4];
        for k in 0..n - 1 {
            let (y0, y1, hk) = (y[k], y[k + 1], h[k]);
            let (m0, m1) = (d[k] * hk, d[k + 1] * hk);
            coef[4 * k] = y0;
            coef[4 * k + 1] = m0;
            coef[4 * k + 2] = 3.0 * (y1 - y0) - 2.0 * m0 - m1;
            coef[4 * k + 3] = 2.0 * (y0 - y1) + m0 + m1;
        }
        NaturalSpline {
            m: 2,
            x: x.to_vec(),
            coef,
            ends: [[y[0], d[0], 0.0, 0.0], [y[n - 1], d[n - 1], 0.0, 0.0]],
        }
    }

    /// Any half-order `m` (inputs already checked): Hermite segments with a block-tridiagonal
    /// system in the knot derivatives of orders `1 … m−1`.
    fn general(m: usize, x: &[f64], y: &[f64]) -> Result<Self, String> {
        let n = x.len();
        let hinv = hermite_inverse(m);
        let nu = m - 1; // unknown derivatives per knot
        let h: Vec<f64> = (0..n - 1).map(|i| x[i + 1] - x[i]).collect();
        let hs = (x[n - 1] - x[0]) / (n - 1) as f64;
        // Unknowns z_{i,j} = s^(j)(x_i) · hs^j, j = 1..m-1.
        let mut z = vec![0.0; n * nu.max(1)];
        if nu > 0 {
            // Rows of the end-derivative forms.
            let rows0: Vec<Vec<f64>> = (m..=2 * m - 2)
                .map(|r| deriv_row(&hinv, m, r, 0.0))
                .collect();
            let rows1: Vec<Vec<f64>> = (m..=2 * m - 2)
                .map(|r| deriv_row(&hinv, m, r, 1.0))
                .collect();
            // Block-tridiagonal system A_i z_{i-1} + B_i z_i + C_i z_{i+1} = rhs_i.
            // Blocks are at most 3×3 (m ≤ 4): fixed-size storage, no per-knot allocation.
            let mut a_blk = vec![[[0.0f64; 3]; 3]; n];
            let mut b_blk = vec![[[0.0f64; 3]; 3]; n];
            let mut c_blk = vec![[[0.0f64; 3]; 3]; n];
            let mut rhs = vec![[0.0f64; 3]; n];
            // Contribution of segment k evaluated at its start (side 0) or end (side 1),
            // scaled by `scale`, into equation row `eq` of knot `i`.
            let add_seg = |k: usize,
                           side: usize,
                           ridx: usize,
                           scale: f64,
                           i: usize,
                           eq: usize,
                           a_blk: &mut Vec<Block>,
                           b_blk: &mut Vec<Block>,
                           c_blk: &mut Vec<Block>,
                           rhs: &mut Vec<[f64; 3]>| {
                let row = if side == 0 {
                    &rows0[ridx]
                } else {
                    &rows1[ridx]
                };
                let hk = h[k];
                for (end, knot) in [(0usize, k), (1usize, k + 1)] {
                    // value term
                    let yv = if end == 0 { y[k] } else { y[k + 1] };
                    rhs[i][eq] -= scale * row[end * m] * yv;
                    for j in 1..m {
                        let coeff = scale * row[end * m + j] * (hk / hs).powi(j as i32);
                        let blk = if knot + 1 == i {
                            &mut a_blk[i]
                        } else if knot == i {
                            &mut b_blk[i]
                        } else {
                            &mut c_blk[i]
                        };
                        blk[eq][j - 1] += coeff;
                    }
                }
            };
            for i in 0..n {
                for (ridx, r) in (m..=2 * m - 2).enumerate() {
                    if i == 0 {
                        add_seg(
                            0, 0, ridx, 1.0, i, ridx, &mut a_blk, &mut b_blk, &mut c_blk, &mut rhs,
                        );
                    } else if i == n - 1 {
                        add_seg(
                            n - 2,
                            1,
                            ridx,
                            1.0,
                            i,
                            ridx,
                            &mut a_blk,
                            &mut b_blk,
                            &mut c_blk,
                            &mut rhs,
                        );
                    } else {
                        // s^(r) from the left segment minus from the right, times h_R^r.
                        let sl = (h[i] / h[i - 1]).powi(r as i32);
                        add_seg(
                            i - 1,
                            1,
                            ridx,
                            sl,
                            i,
                            ridx,
                            &mut a_blk,
                            &mut b_blk,
                            &mut c_blk,
                            &mut rhs,
                        );
                        add_seg(
                            i, 0, ridx, -1.0, i, ridx, &mut a_blk, &mut b_blk, &mut c_blk, &mut rhs,
                        );
                    }
                }
            }
            // Block Thomas algorithm: cp_i = M_i⁻¹ C_i, dp_i = M_i⁻¹ (r_i − A_i dp_{i−1}),
            // M_i = B_i − A_i cp_{i−1}.
            let mut cp = vec![[[0.0f64; 3]; 3]; n];
            let mut dp = vec![[0.0f64; 3]; n];
            for i in 0..n {
                let mut bm = b_blk[i];
                let mut dv = rhs[i];
                if i > 0 {
                    for r in 0..nu {
                        for c in 0..nu {
                            for k in 0..nu {
                                bm[r][c] -= a_blk[i][r][k] * cp[i - 1][k][c];
                            }
                        }
                        for k in 0..nu {
                            dv[r] -= a_blk[i][r][k] * dp[i - 1][k];
                        }
                    }
                }
                // Gaussian elimination with partial pivoting on [bm | c_blk | dv].
                let mut cc = if i + 1 < n { c_blk[i] } else { [[0.0; 3]; 3] };
                for col in 0..nu {
                    let piv = (col..nu)
                        .max_by(|&a, &b| bm[a][col].abs().total_cmp(&bm[b][col].abs()))
                        .unwrap_or(col);
                    if !(bm[piv][col].abs() > 0.0) {
                        return Err("singular spline system".into());
                    }
                    bm.swap(col, piv);
                    cc.swap(col, piv);
                    dv.swap(col, piv);
                    for r in col + 1..nu {
                        let f = bm[r][col] / bm[col][col];
                        for c in col..nu {
                            bm[r][c] -= f * bm[col][c];
                        }
                        for c in 0..nu {
                            cc[r][c] -= f * cc[col][c];
                        }
                        dv[r] -= f * dv[col];
                    }
                }
                for r in (0..nu).rev() {
                    for c in 0..nu {
                        let mut v = cc[r][c];
                        for k in r + 1..nu {
                            v -= bm[r][k] * cc[k][c];
                        }
                        cc[r][c] = v / bm[r][r];
                    }
                    let mut v = dv[r];
                    for k in r + 1..nu {
                        v -= bm[r][k] * dv[k];
                    }
                    dv[r] = v / bm[r][r];
                }
                cp[i] = cc;
                dp[i] = dv;
            }
            let mut zi = dp[n - 1];
            z[(n - 1) * nu..n * nu].copy_from_slice(&zi[..nu]);
            for i in (0..n - 1).rev() {
                let mut next = dp[i];
                for r in 0..nu {
                    for k in 0..nu {
                        next[r] -= cp[i][r][k] * zi[k];
                    }
                }
                zi = next;
                z[i * nu..(i + 1) * nu].copy_from_slice(&zi[..nu]);
            }
        }
        // Polynomial coefficients per segment.
        let np = 2 * m;
        let mut coef = vec![0.0; (n - 1) * np];
        let mut data = [0.0f64; 8];
        for k in 0..n - 1 {
            for (end, knot) in [(0usize, k), (1usize, k + 1)] {
                data[end * m] = y[knot];
                for j in 1..m {
                    data[end * m + j] = z[knot * nu + j - 1] * (h[k] / hs).powi(j as i32);
                }
            }
            for r in 0..np {
                let mut v = 0.0;
                for c in 0..np {
                    v += hinv[(r, c)] * data[c];
                }
                coef[k * np + r] = v;
            }
        }
        let mut s = NaturalSpline {
            m,
            x: x.to_vec(),
            coef,
            ends: [[0.0; 4]; 2],
        };
        for j in 0..m {
            s.ends[0][j] = s.eval_inside(x[0], j, 0);
            s.ends[1][j] = s.eval_inside(x[n - 1], j, n - 2);
        }
        Ok(s)
    }

    fn eval_inside(&self, xv: f64, r: usize, k: usize) -> f64 {
        let np = 2 * self.m;
        let h = self.x[k + 1] - self.x[k];
        let t = (xv - self.x[k]) / h;
        let a = &self.coef[k * np..(k + 1) * np];
        let mut acc = 0.0;
        for kk in (r..np).rev() {
            acc = acc * t + a[kk] * factorial_ratio(kk, r);
        }
        acc / h.powi(r as i32)
    }

    /// Derivative of order `r` (0 = value) at `xv`.
    pub fn eval(&self, xv: f64, r: usize) -> f64 {
        let n = self.x.len();
        if xv < self.x[0] || xv > self.x[n - 1] {
            let (e, x0) = if xv < self.x[0] {
                (&self.ends[0], self.x[0])
            } else {
                (&self.ends[1], self.x[n - 1])
            };
            // Taylor polynomial of degree m-1 of the end.
            let dx = xv - x0;
            let mut acc = 0.0;
            for j in r..self.m {
                acc += e[j] * dx.powi((j - r) as i32) / factorial_ratio(j - r, j - r);
            }
            return acc;
        }
        let k = self.x.partition_point(|&v| v <= xv).clamp(1, n - 1) - 1;
        self.eval_inside(xv, r, k)
    }

    /// Knots.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
}

/// OpenSim `Signal::Pad`: reflect-and-negate padding by `pad` points at each end
/// (repeatedly when `pad` ≥ length, as OpenSim does).
pub fn pad_reflect(x: &[f64], pad: usize) -> Vec<f64> {
    let mut s = x.to_vec();
    if pad == 0 || s.is_empty() {
        return s;
    }
    let target = s.len() + 2 * pad;
    let mut p = pad.min(s.len() - 1);
    while s.len() < target && p > 0 {
        let n = s.len();
        let mut out = Vec::with_capacity(n + 2 * p);
        for i in 0..p {
            out.push(2.0 * s[0] - s[p - i]);
        }
        out.extend_from_slice(&s);
        for i in 0..p {
            out.push(2.0 * s[n - 1] - s[n - 2 - i]);
        }
        s = out;
        p = ((target - s.len()) / 2).min(s.len() - 1);
    }
    s
}

/// OpenSim `Signal::LowpassIIR(T, fc, …)`: 3rd-order Butterworth, forward and backward.
///
/// `dt` is the sample interval (s), `fc` the cut-off (Hz, reduced to 0.49·fs if ≥ fs/2 as
/// OpenSim does). Needs at least 4 samples (fewer are returned unchanged).
pub fn lowpass_iir_opensim(dt: f64, fc: f64, sig: &[f64]) -> Vec<f64> {
    let n = sig.len();
    if n < 4 || dt <= 0.0 {
        return sig.to_vec();
    }
    let fs = 1.0 / dt;
    let fc = if fc >= 0.5 * fs { 0.49 * fs } else { fc };
    let wc = 2.0 * std::f64::consts::PI * fc;
    let wa = (wc * dt / 2.0).tan();
    let wa2 = wa * wa;
    let wa3 = wa2 * wa;
    let denom = (wa + 1.0) * (wa * wa + wa + 1.0);
    let a = [
        wa3 / denom,
        3.0 * wa3 / denom,
        3.0 * wa3 / denom,
        wa3 / denom,
    ];
    let b = [
        1.0,
        (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / denom,
        (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / denom,
        (wa - 1.0) * (wa2 - wa + 1.0) / denom,
    ];
    let pass = |x: &[f64]| -> Vec<f64> {
        let mut y = vec![0.0; n];
        y[..4].copy_from_slice(&x[..4]);
        for i in 3..n {
            y[i] = a[0] * x[i] + a[1] * x[i - 1] + a[2] * x[i - 2] + a[3] * x[i - 3]
                - b[1] * y[i - 1]
                - b[2] * y[i - 2]
                - b[3] * y[i - 3];
        }
        y
    };
    let mut f = pass(sig);
    f.reverse();
    let mut g = pass(&f);
    g.reverse();
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quintic_reproduces_quadratics_and_interpolates() {
        // A natural quintic reproduces polynomials of degree <= m-1 = 2 exactly.
        let x: Vec<f64> = (0..20)
            .map(|i| i as f64 * 0.1 + 0.01 * (i % 3) as f64)
            .collect();
        let y: Vec<f64> = x.iter().map(|t| 1.0 + 2.0 * t - 3.0 * t * t).collect();
        let s = NaturalSpline::new(3, &x, &y).unwrap();
        for t in [0.05, 0.5, 1.234, 1.9] {
            assert!((s.eval(t, 0) - (1.0 + 2.0 * t - 3.0 * t * t)).abs() < 1e-10);
            assert!((s.eval(t, 1) - (2.0 - 6.0 * t)).abs() < 1e-8);
            assert!((s.eval(t, 2) + 6.0).abs() < 1e-6);
        }
    }

    #[test]
    fn quintic_is_c4_with_natural_ends() {
        let x: Vec<f64> = (0..15).map(|i| i as f64 * 0.2).collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (1.3 * t).sin() + 0.1 * t * t * t)
            .collect();
        let s = NaturalSpline::new(3, &x, &y).unwrap();
        for (i, xi) in x.iter().enumerate() {
            assert!((s.eval(*xi, 0) - y[i]).abs() < 1e-12);
        }
        let e = 1e-9;
        for &xi in &x[1..x.len() - 1] {
            for r in 1..=4 {
                let l = s.eval(xi - e, r);
                let rr = s.eval(xi + e, r);
                assert!(
                    (l - rr).abs() < 1e-5 * (1.0 + l.abs()),
                    "r={r} at {xi}: {l} vs {rr}"
                );
            }
        }
        assert!(s.eval(x[0] + 1e-12, 3).abs() < 1e-6 && s.eval(x[0] + 1e-12, 4).abs() < 1e-5);
        let xe = x[x.len() - 1] - 1e-12;
        assert!(s.eval(xe, 3).abs() < 1e-6 && s.eval(xe, 4).abs() < 1e-5);
    }

    #[test]
    fn cubic_matches_classic_natural_spline() {
        let x = vec![0.0, 1.0, 2.5, 3.0, 4.0];
        let y = vec![0.0, 1.0, -1.0, 0.5, 2.0];
        let s = NaturalSpline::new(2, &x, &y).unwrap();
        let c = crate::function::CubicSpline::natural(x.clone(), y.clone());
        for t in [0.3, 1.2, 2.7, 3.9] {
            let (v, d, dd) = c.eval(t);
            assert!((s.eval(t, 0) - v).abs() < 1e-12);
            assert!((s.eval(t, 1) - d).abs() < 1e-11);
            assert!((s.eval(t, 2) - dd).abs() < 1e-10);
        }
    }

    #[test]
    fn cubic_fast_path_equals_general_construction() {
        let x: Vec<f64> = (0..200)
            .map(|i| i as f64 * 0.01 + 0.003 * ((i * 7) as f64).sin())
            .collect();
        let y: Vec<f64> = x
            .iter()
            .map(|t| (5.0 * t).sin() + 0.1 * (37.0 * t).cos())
            .collect();
        let fast = NaturalSpline::new(2, &x, &y).unwrap();
        let gen = NaturalSpline::general(2, &x, &y).unwrap();
        for k in 0..400 {
            let t = -0.05 + k as f64 * 0.0051;
            for r in 0..3 {
                let (a, b) = (fast.eval(t, r), gen.eval(t, r));
                assert!(
                    (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                    "t {t} r {r}: {a} vs {b}"
                );
            }
        }
    }

    #[test]
    fn pad_reflects_like_opensim() {
        let p = pad_reflect(&[1.0, 2.0, 4.0, 7.0], 2);
        assert_eq!(p, vec![-2.0, 0.0, 1.0, 2.0, 4.0, 7.0, 10.0, 12.0]);
    }

    #[test]
    fn iir_passes_dc_and_attenuates_high_frequency() {
        let dc = vec![3.0; 200];
        let f = lowpass_iir_opensim(0.01, 6.0, &dc);
        assert!(f.iter().all(|v| (v - 3.0).abs() < 1e-9));
        let hf: Vec<f64> = (0..400)
            .map(|i| (2.0 * std::f64::consts::PI * 40.0 * i as f64 * 0.01).sin())
            .collect();
        let f = lowpass_iir_opensim(0.01, 6.0, &hf);
        let rms = (f[100..300].iter().map(|v| v * v).sum::<f64>() / 200.0).sqrt();
        assert!(rms < 0.01, "rms {rms}");
    }

    #[test]
    fn bad_input_is_an_error() {
        assert!(NaturalSpline::new(3, &[0.0, 1.0, 1.0, 2.0, 3.0, 4.0], &[0.0; 6]).is_err());
        assert!(NaturalSpline::new(3, &[0.0, 1.0], &[0.0, 1.0]).is_err());
        assert!(NaturalSpline::new(3, &[0.0, 1.0, 2.0, 3.0, 4.0, f64::NAN], &[0.0; 6]).is_err());
    }
}
