//! OpenSim `Function`s of one coordinate, with exact first and second derivatives.
//!
//! These define the `TransformAxis` displacements of a `CustomJoint` and the locations of
//! `MovingPathPoint`s. Every variant is evaluated the way OpenSim 4 evaluates it:
//!
//! * `Constant` – value `c`, derivatives zero.
//! * `LinearFunction` – coefficients `[slope, intercept]`, `f(x) = slope·x + intercept`.
//! * `PolynomialFunction` – coefficients of decreasing power (SimTK::Function::Polynomial),
//!   `f(x) = c₀xⁿ + c₁xⁿ⁻¹ + … + cₙ`.
//! * `SimmSpline` – Peter Loan's SIMM cubic spline (OpenSim `SimmSpline.cpp`): a cubic spline
//!   whose end conditions match the third derivative to divided differences of the first and
//!   last four points (not a natural spline), evaluated with linear extrapolation outside the
//!   knots and the same end-point tolerance (2·10⁻¹³) and interval search as OpenSim.
//! * `NaturalCubicSpline` – the natural cubic spline (zero second derivative at both ends),
//!   OpenSim `NaturalCubicSpline`, extrapolated linearly with the end slope.
//! * `MultiplierFunction` – `scale · g(x)`.

/// OpenSim's `TINY_NUMBER` (SimmMacros.h): lower bound on knot spacings.
const TINY_NUMBER: f64 = 1.0e-7;
/// OpenSim's `ROUNDOFF_ERROR` (SimmMacros.h): end-point equality tolerance.
const ROUNDOFF_ERROR: f64 = 2.0e-13;

/// A scalar function of one variable with value, first and second derivative.
#[derive(Debug, Clone, PartialEq)]
pub enum Function {
    /// `f(x) = value`.
    Constant(f64),
    /// `f(x) = slope·x + intercept`.
    Linear {
        /// Slope (output unit per input unit).
        slope: f64,
        /// Intercept.
        intercept: f64,
    },
    /// Polynomial with coefficients of decreasing power.
    Polynomial(Vec<f64>),
    /// SIMM cubic spline (OpenSim `SimmSpline`).
    SimmSpline(CubicSpline),
    /// Natural cubic spline (OpenSim `NaturalCubicSpline`).
    NaturalCubicSpline(CubicSpline),
    /// `scale · function(x)`.
    Multiplier {
        /// Multiplicative factor.
        scale: f64,
        /// The scaled function.
        function: Box<Function>,
    },
}

impl Function {
    /// Value, first and second derivative at `x`: `(f, f', f'')`.
    pub fn eval(&self, x: f64) -> (f64, f64, f64) {
        match self {
            Function::Constant(c) => (*c, 0.0, 0.0),
            Function::Linear { slope, intercept } => (slope * x + intercept, *slope, 0.0),
            Function::Polynomial(c) => {
                // Horner for the value and both derivatives.
                let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
                for &ci in c {
                    ddp = ddp * x + 2.0 * dp;
                    dp = dp * x + p;
                    p = p * x + ci;
                }
                (p, dp, ddp)
            }
            Function::SimmSpline(s) | Function::NaturalCubicSpline(s) => s.eval(x),
            Function::Multiplier { scale, function } => {
                let (f, d, dd) = function.eval(x);
                (scale * f, scale * d, scale * dd)
            }
        }
    }

    /// Value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.eval(x).0
    }

    /// True if the function does not depend on its argument.
    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant(_) => true,
            Function::Linear { slope, .. } => *slope == 0.0,
            Function::Polynomial(c) => c.len() <= 1,
            Function::SimmSpline(_) | Function::NaturalCubicSpline(_) => false,
            Function::Multiplier { scale, function } => *scale == 0.0 || function.is_constant(),
        }
    }
}

/// Piecewise cubic `y_k + b_k dx + c_k dx² + d_k dx³` on `[x_k, x_{k+1}]`, `dx = x − x_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// Knots, strictly increasing.
    pub x: Vec<f64>,
    /// Values at the knots.
    pub y: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl CubicSpline {
    /// SIMM spline through `(x, y)` with OpenSim's `SimmSpline::calcCoefficients` end
    /// conditions (third derivative at each end from divided differences when n > 3).
    ///
    /// Requires `x.len() == y.len() >= 2`; the caller checks this (the parser reports it).
    pub fn simm(x: Vec<f64>, y: Vec<f64>) -> Self {
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 2 {
            let t = (x[1] - x[0]).max(TINY_NUMBER);
            b[0] = (y[1] - y[0]) / t;
            b[1] = b[0];
            return CubicSpline { x, y, b, c, d };
        }
        let nm1 = n - 1;
        let nm2 = n - 2;
        // Tridiagonal system: b = diagonal, d = off-diagonal, c = right-hand side.
        d[0] = (x[1] - x[0]).max(TINY_NUMBER);
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = (x[i + 1] - x[i]).max(TINY_NUMBER);
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        // End conditions: third derivatives at the ends from divided differences.
        b[0] = -d[0];
        b[nm1] = -d[nm2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d31 = (x[3] - x[1]).max(TINY_NUMBER);
            let d20 = (x[2] - x[0]).max(TINY_NUMBER);
            let d1 = (x[nm1] - x[n - 3]).max(TINY_NUMBER);
            let d2 = (x[nm2] - x[n - 4]).max(TINY_NUMBER);
            let d30 = (x[3] - x[0]).max(TINY_NUMBER);
            let d3 = (x[nm1] - x[n - 4]).max(TINY_NUMBER);
            c[0] = c[2] / d31 - c[1] / d20;
            c[nm1] = c[nm2] / d1 - c[n - 3] / d2;
            c[0] = c[0] * d[0] * d[0] / d30;
            c[nm1] = -c[nm1] * d[nm2] * d[nm2] / d3;
        }
        Self::solve_and_finish(x, y, b, c, d)
    }

    /// Natural cubic spline (second derivative zero at both ends) through `(x, y)`.
    pub fn natural(x: Vec<f64>, y: Vec<f64>) -> Self {
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 2 {
            let t = (x[1] - x[0]).max(TINY_NUMBER);
            b[0] = (y[1] - y[0]) / t;
            b[1] = b[0];
            return CubicSpline { x, y, b, c, d };
        }
        // Unknowns sigma_i = s''(x_i)/2 with sigma_0 = sigma_{n-1} = 0.
        let nm1 = n - 1;
        let h: Vec<f64> = (0..nm1)
            .map(|i| (x[i + 1] - x[i]).max(TINY_NUMBER))
            .collect();
        // Thomas algorithm on interior unknowns 1..n-2.
        let mut diag = vec![0.0; n];
        let mut rhs = vec![0.0; n];
        for i in 1..nm1 {
            diag[i] = 2.0 * (h[i - 1] + h[i]);
            rhs[i] = (y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1];
        }
        for i in 2..nm1 {
            let t = h[i - 1] / diag[i - 1];
            diag[i] -= t * h[i - 1];
            rhs[i] -= t * rhs[i - 1];
        }
        let mut sig = vec![0.0; n];
        for i in (1..nm1).rev() {
            let upper = if i + 1 < nm1 { h[i] * sig[i + 1] } else { 0.0 };
            sig[i] = (rhs[i] - upper) / diag[i];
        }
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / h[i] - h[i] * (sig[i + 1] + 2.0 * sig[i]);
            d[i] = (sig[i + 1] - sig[i]) / h[i];
            c[i] = 3.0 * sig[i];
        }
        b[nm1] = (y[nm1] - y[nm1 - 1]) / h[nm1 - 1] + h[nm1 - 1] * (sig[nm1 - 1] + 2.0 * sig[nm1]);
        c[nm1] = 0.0;
        d[nm1] = d[nm1 - 1];
        CubicSpline { x, y, b, c, d }
    }

    fn solve_and_finish(
        x: Vec<f64>,
        y: Vec<f64>,
        mut b: Vec<f64>,
        mut c: Vec<f64>,
        mut d: Vec<f64>,
    ) -> Self {
        let n = x.len();
        let nm1 = n - 1;
        let nm2 = n - 2;
        // Forward elimination.
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        // Back substitution.
        c[nm1] /= b[nm1];
        for j in 0..nm1 {
            let i = nm2 - j;
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        // Polynomial coefficients.
        b[nm1] = (y[nm1] - y[nm2]) / d[nm2] + d[nm2] * (c[nm2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[nm2];
        CubicSpline { x, y, b, c, d }
    }

    /// `(f, f', f'')` at `xv`, with OpenSim's extrapolation and end-point rules.
    pub fn eval(&self, xv: f64) -> (f64, f64, f64) {
        let n = self.x.len();
        let (x, y, b, c, d) = (&self.x, &self.y, &self.b, &self.c, &self.d);
        if xv < x[0] {
            return (y[0] + (xv - x[0]) * b[0], b[0], 0.0);
        }
        if xv > x[n - 1] {
            return (y[n - 1] + (xv - x[n - 1]) * b[n - 1], b[n - 1], 0.0);
        }
        if (xv - x[0]).abs() <= ROUNDOFF_ERROR {
            return (y[0], b[0], 2.0 * c[0]);
        }
        if (xv - x[n - 1]).abs() <= ROUNDOFF_ERROR {
            return (y[n - 1], b[n - 1], 2.0 * c[n - 1]);
        }
        let k = if n < 3 {
            0
        } else {
            // Same bisection as OpenSim (terminates because x[0] < xv < x[n-1]).
            let (mut i, mut j) = (0usize, n);
            loop {
                let k = (i + j) / 2;
                if xv < x[k] {
                    j = k;
                } else if xv > x[k + 1] {
                    i = k;
                } else {
                    break k;
                }
            }
        };
        let dx = xv - x[k];
        (
            y[k] + dx * (b[k] + dx * (c[k] + dx * d[k])),
            b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k]),
            2.0 * c[k] + 6.0 * dx * d[k],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd_check(f: &Function, xs: &[f64]) {
        for &x in xs {
            let h = 1e-6;
            let (_, d, dd) = f.eval(x);
            let dn = (f.value(x + h) - f.value(x - h)) / (2.0 * h);
            let ddn = (f.eval(x + h).1 - f.eval(x - h).1) / (2.0 * h);
            assert!(
                (d - dn).abs() < 1e-6 * (1.0 + d.abs()),
                "x={x} d={d} fd={dn}"
            );
            assert!(
                (dd - ddn).abs() < 1e-5 * (1.0 + dd.abs()),
                "x={x} dd={dd} fd={ddn}"
            );
        }
    }

    #[test]
    #[allow(clippy::approx_constant, reason = "the knots of gait2392's knee spline as written in the .osim file, not π/3, π/6")]
    fn simm_spline_interpolates_and_derivatives_match_fd() {
        let x = vec![
            -2.0944, -1.22173, -0.523599, -0.349066, -0.174533, 0.159149, 2.0944,
        ];
        let y = vec![
            -0.4226, -0.4082, -0.399, -0.3976, -0.3966, -0.395264, -0.396,
        ];
        let s = CubicSpline::simm(x.clone(), y.clone());
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.eval(*xi).0 - yi).abs() < 1e-12);
        }
        let f = Function::SimmSpline(s);
        fd_check(&f, &[-2.0, -1.0, -0.4, -0.2, 0.0, 1.0, 2.0]);
        // Linear extrapolation beyond the knots, with the end slope.
        let (v, d, dd) = f.eval(2.5);
        let (v1, d1, _) = f.eval(2.0944);
        assert!((v - (v1 + (2.5 - 2.0944) * d1)).abs() < 1e-12 && d == d1 && dd == 0.0);
    }

    #[test]
    fn simm_spline_reproduces_a_cubic_exactly() {
        // The divided-difference end conditions make the SIMM spline exact for cubics.
        let x: Vec<f64> = vec![0.0, 0.3, 0.7, 1.2, 1.5, 2.3];
        let p = |t: f64| 0.5 - t + 0.25 * t * t + 0.125 * t * t * t;
        let y: Vec<f64> = x.iter().map(|&t| p(t)).collect();
        let s = CubicSpline::simm(x, y);
        for t in [0.1, 0.5, 1.0, 1.4, 2.0] {
            let (v, d, dd) = s.eval(t);
            assert!((v - p(t)).abs() < 1e-12, "{t}");
            assert!((d - (-1.0 + 0.5 * t + 0.375 * t * t)).abs() < 1e-11);
            assert!((dd - (0.5 + 0.75 * t)).abs() < 1e-10);
        }
    }

    #[test]
    fn natural_spline_has_zero_end_curvature() {
        let x = vec![0.0, 1.0, 2.5, 3.0, 4.0];
        let y = vec![0.0, 1.0, -1.0, 0.5, 2.0];
        let s = CubicSpline::natural(x.clone(), y.clone());
        for (xi, yi) in x.iter().zip(&y) {
            assert!((s.eval(*xi).0 - yi).abs() < 1e-12);
        }
        assert!(s.eval(0.0).2.abs() < 1e-12);
        assert!(s.eval(4.0 - 1e-12).2.abs() < 1e-9);
        fd_check(&Function::NaturalCubicSpline(s), &[0.5, 1.7, 2.9, 3.5]);
    }

    #[test]
    fn polynomial_and_multiplier() {
        let f = Function::Multiplier {
            scale: 2.0,
            function: Box::new(Function::Polynomial(vec![1.0, -2.0, 3.0])),
        };
        let (v, d, dd) = f.eval(1.5);
        assert!((v - 2.0 * (2.25 - 3.0 + 3.0)).abs() < 1e-14);
        assert!((d - 2.0 * (3.0 - 2.0)).abs() < 1e-14);
        assert!((dd - 4.0).abs() < 1e-14);
    }
}
