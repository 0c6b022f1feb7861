//! Sampled input signals of forward dynamics (torques, forces) as continuous functions of time.
//!
//! A [`Series`] holds `c` channels sampled at strictly increasing knot times and evaluates them
//! at any `t` without allocation, either piecewise linearly or by a C² cubic spline. The cubic
//! spline is *clamped*: its end slopes are the derivatives of the cubic through the first (last)
//! four knots, which keeps the interpolation error O(h⁴) up to the ends (a natural spline would
//! force zero curvature there and lose two orders at the ends). For smooth drives sampled at
//! motion-capture rates this is what makes an inverse → forward round trip reach the integrator's
//! tolerance: linear interpolation of 100 Hz torques leaves errors of order 10⁻⁴ of the torque.
//!
//! Outside the knot range the end values are held (constant extrapolation).

use super::ForwardError;

/// How a [`Series`] is interpolated between knots.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interpolation {
    /// Piecewise linear (C⁰); use for signals with jumps, e.g. a ground reaction that switches
    /// off at lift-off.
    Linear,
    /// Clamped cubic spline (C²), end slopes from the 4-knot Lagrange cubic.
    Cubic,
}

/// Multi-channel sampled signal. Units are those of the samples (N·m, N, m).
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    t: Vec<f64>,
    channels: usize,
    /// Values, knot-major: `y[k * channels + c]`.
    y: Vec<f64>,
    /// Spline second derivatives at the knots (cubic only), same layout as `y`.
    m: Vec<f64>,
    kind: Interpolation,
}

/// Derivative at node `k` of the Lagrange polynomial through `(x[j], y[j])`, j = 0..4.
fn lagrange_slope(x: [f64; 4], y: [f64; 4], k: usize) -> f64 {
    let mut s = 0.0;
    for j in 0..4 {
        let lj = if j == k {
            (0..4).filter(|&m| m != k).map(|m| 1.0 / (x[k] - x[m])).sum::<f64>()
        } else {
            let num: f64 = (0..4).filter(|&m| m != j && m != k).map(|m| x[k] - x[m]).product();
            let den: f64 = (0..4).filter(|&m| m != j).map(|m| x[j] - x[m]).product();
            num / den
        };
        s += lj * y[j];
    }
    s
}

impl Series {
    /// Build a series from knot times `t` (s, strictly increasing, finite) and `channels`
    /// sample vectors, each of `t.len()` values. A single knot gives a constant; with fewer
    /// than four knots a cubic series falls back to linear interpolation.
    pub fn new(t: &[f64], channels: &[Vec<f64>], kind: Interpolation, what: &str) -> Result<Self, ForwardError> {
        let n = t.len();
        if n == 0 {
            return Err(ForwardError::Input(format!("{what}: no samples")));
        }
        if channels.is_empty() {
            return Err(ForwardError::Input(format!("{what}: no channels")));
        }
        for (i, w) in t.windows(2).enumerate() {
            if !(w[1] > w[0]) || !w[0].is_finite() || !w[1].is_finite() {
                return Err(ForwardError::Input(format!(
                    "{what}: sample times must be finite and strictly increasing, but sample {} is at {} s after {} s",
                    i + 1,
                    w[1],
                    w[0]
                )));
            }
        }
        let c = channels.len();
        let mut y = vec![0.0; n * c];
        for (ch, v) in channels.iter().enumerate() {
            if v.len() != n {
                return Err(ForwardError::Input(format!("{what}: channel {ch} has {} samples for {n} sample times", v.len())));
            }
            for (k, &val) in v.iter().enumerate() {
                if !val.is_finite() {
                    return Err(ForwardError::Input(format!("{what}: channel {ch} is not finite at sample {k} (t = {} s): {val}", t[k])));
                }
                y[k * c + ch] = val;
            }
        }
        let kind = if n < 4 { Interpolation::Linear } else { kind };
        let mut m = Vec::new();
        if kind == Interpolation::Cubic {
            m = vec![0.0; n * c];
            // Tridiagonal system for the second derivatives (clamped ends), Thomas algorithm.
            let mut sub = vec![0.0; n];
            let mut diag = vec![0.0; n];
            let mut sup = vec![0.0; n];
            let mut rhs = vec![0.0; n];
            for ch in 0..c {
                let yy = |k: usize| y[k * c + ch];
                let x4 = [t[0], t[1], t[2], t[3]];
                let s0 = lagrange_slope(x4, [yy(0), yy(1), yy(2), yy(3)], 0);
                let xe = [t[n - 4], t[n - 3], t[n - 2], t[n - 1]];
                let s1 = lagrange_slope(xe, [yy(n - 4), yy(n - 3), yy(n - 2), yy(n - 1)], 3);
                let h0 = t[1] - t[0];
                diag[0] = 2.0 * h0;
                sup[0] = h0;
                rhs[0] = 6.0 * ((yy(1) - yy(0)) / h0 - s0);
                for i in 1..n - 1 {
                    let (ha, hb) = (t[i] - t[i - 1], t[i + 1] - t[i]);
                    sub[i] = ha;
                    diag[i] = 2.0 * (ha + hb);
                    sup[i] = hb;
                    rhs[i] = 6.0 * ((yy(i + 1) - yy(i)) / hb - (yy(i) - yy(i - 1)) / ha);
                }
                let hl = t[n - 1] - t[n - 2];
                sub[n - 1] = hl;
                diag[n - 1] = 2.0 * hl;
                rhs[n - 1] = 6.0 * (s1 - (yy(n - 1) - yy(n - 2)) / hl);
                // forward sweep (diagonally dominant: no pivoting needed)
                for i in 1..n {
                    let f = sub[i] / diag[i - 1];
                    diag[i] -= f * sup[i - 1];
                    rhs[i] -= f * rhs[i - 1];
                }
                m[(n - 1) * c + ch] = rhs[n - 1] / diag[n - 1];
                for i in (0..n - 1).rev() {
                    m[i * c + ch] = (rhs[i] - sup[i] * m[(i + 1) * c + ch]) / diag[i];
                }
            }
        }
        Ok(Self { t: t.to_vec(), channels: c, y, m, kind })
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Knot time range `(first, last)`, s.
    pub fn range(&self) -> (f64, f64) {
        (self.t[0], self.t[self.t.len() - 1])
    }

    /// Interpolation in use (a cubic request with fewer than 4 knots is linear).
    pub fn interpolation(&self) -> Interpolation {
        self.kind
    }

    /// Evaluate every channel at `t` into `out` (length ≥ [`channels`](Self::channels)).
    /// Outside the knot range the end values are returned.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let c = self.channels;
        let n = self.t.len();
        if n == 1 || t <= self.t[0] {
            out[..c].copy_from_slice(&self.y[..c]);
            return;
        }
        if t >= self.t[n - 1] {
            out[..c].copy_from_slice(&self.y[(n - 1) * c..n * c]);
            return;
        }
        let i = self.t.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
        let h = self.t[i + 1] - self.t[i];
        let b = (t - self.t[i]) / h;
        let a = 1.0 - b;
        match self.kind {
            Interpolation::Linear => {
                for (ch, o) in out[..c].iter_mut().enumerate() {
                    *o = a * self.y[i * c + ch] + b * self.y[(i + 1) * c + ch];
                }
            }
            Interpolation::Cubic => {
                let (ca, cb) = ((a * a * a - a) * h * h / 6.0, (b * b * b - b) * h * h / 6.0);
                for (ch, o) in out[..c].iter_mut().enumerate() {
                    *o = a * self.y[i * c + ch] + b * self.y[(i + 1) * c + ch] + ca * self.m[i * c + ch] + cb * self.m[(i + 1) * c + ch];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_reproduces_cubics_exactly_and_sines_to_h4() {
        let t: Vec<f64> = (0..21).map(|i| 0.05 * i as f64 + 0.01 * (i as f64).sin()).collect();
        let p = |x: f64| 1.0 - 2.0 * x + 0.5 * x * x - 3.0 * x * x * x;
        let s = Series::new(&t, &[t.iter().map(|&x| p(x)).collect()], Interpolation::Cubic, "cubic").unwrap();
        let mut o = [0.0];
        for k in 0..200 {
            let x = t[0] + (t[20] - t[0]) * k as f64 / 199.0;
            s.eval(x, &mut o);
            assert!((o[0] - p(x)).abs() < 1e-12, "x {x}: {} vs {}", o[0], p(x));
        }
        let ts: Vec<f64> = (0..=120).map(|i| i as f64 / 100.0).collect();
        let w = 2.0 * std::f64::consts::PI / 1.2;
        let s = Series::new(&ts, &[ts.iter().map(|&x| (w * x).sin()).collect()], Interpolation::Cubic, "sine").unwrap();
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            let x = 1.2 * k as f64 / 1999.0;
            s.eval(x, &mut o);
            worst = worst.max((o[0] - (w * x).sin()).abs());
        }
        // spline error bound (5/384) h⁴ max|f⁗| = (5/384) h⁴ w⁴ ≈ 9.8e-8 for h = 10 ms
        assert!(worst < 1e-7, "{worst}");
    }

    #[test]
    fn linear_and_bad_input() {
        let s = Series::new(&[0.0, 1.0], &[vec![0.0, 2.0], vec![1.0, 1.0]], Interpolation::Cubic, "lin").unwrap();
        assert_eq!(s.interpolation(), Interpolation::Linear);
        let mut o = [0.0; 2];
        s.eval(0.25, &mut o);
        assert_eq!(o, [0.5, 1.0]);
        s.eval(7.0, &mut o);
        assert_eq!(o, [2.0, 1.0]);
        let e = Series::new(&[0.0, 0.0], &[vec![0.0, 1.0]], Interpolation::Linear, "hip force").unwrap_err();
        assert!(e.to_string().contains("hip force") && e.to_string().contains("increasing"), "{e}");
        let e = Series::new(&[0.0, 1.0], &[vec![0.0, f64::NAN]], Interpolation::Linear, "knee").unwrap_err();
        assert!(e.to_string().contains("sample 1"), "{e}");
    }
}
