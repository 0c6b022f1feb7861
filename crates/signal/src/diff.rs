//! Finite-difference derivatives of uniformly sampled signals.
//!
//! Formulas (h = sampling interval, exactness stated as the polynomial degree differentiated
//! exactly; see Fornberg, "Generation of finite difference formulas on arbitrarily spaced grids",
//! Math. Comp. 51 (1988) 699–706, for the coefficients):
//!
//! | scheme | first derivative, interior | ends |
//! |---|---|---|
//! | `Central3` | `(x[i+1] − x[i−1]) / 2h` (O(h²)) | `(−3x0 + 4x1 − x2)/2h`, mirrored (O(h²)) |
//! | `Central5` | `(x[i−2] − 8x[i−1] + 8x[i+1] − x[i+2]) / 12h` (O(h⁴)) | i=0: `(−25x0+48x1−36x2+16x3−3x4)/12h`; i=1: `(−3x0−10x1+18x2−6x3+x4)/12h`, mirrored with opposite sign (O(h⁴)) |
//!
//! | scheme | second derivative, interior | ends |
//! |---|---|---|
//! | `Central3` | `(x[i+1] − 2x[i] + x[i−1]) / h²` (O(h²)) | `(2x0 − 5x1 + 4x2 − x3)/h²`, mirrored (O(h²)) |
//! | `Central5` | `(−x[i−2] + 16x[i−1] − 30x[i] + 16x[i+1] − x[i+2]) / 12h²` (O(h⁴)) | i=0: `(45x0−154x1+214x2−156x3+61x4−10x5)/12h²`; i=1: `(10x0−15x1−4x2+14x3−6x4+x5)/12h²`, mirrored (O(h⁴)) |
//!
//! Short signals fall back: `Central5` needs ≥ 5 samples (first derivative) / ≥ 6 (second),
//! otherwise `Central3` is used; first derivative with 2 samples: `(x1 − x0)/h` at both;
//! second derivative with 3 samples: the single central value at all three. Fewer samples than
//! that (1 for the first, < 3 for the second derivative) give NaN, because no derivative can be
//! estimated; a non-finite or non-positive `dt` gives NaN everywhere as well.

/// Finite-difference stencil family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum DiffScheme {
    /// 3-point central differences, second order accurate (O(h²)); the usual biomechanics choice
    /// (Winter 2009, eq. 3.16).
    #[default]
    Central3,
    /// 5-point central differences, fourth order accurate (O(h⁴)).
    Central5,
}

/// First derivative of `x` sampled every `dt` seconds (unit of x per second), same length as `x`.
/// Interior: `(x[i+1] − x[i−1]) / 2h` (`Central3`) or the 5-point stencil (`Central5`); ends by
/// one-sided formulas of the same order (see the module table). NaN-in gives NaN-out locally.
pub fn derivative(x: &[f64], dt: f64, scheme: DiffScheme) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    if !(dt.is_finite() && dt > 0.0) || n == 1 {
        return vec![f64::NAN; n];
    }
    let mut d = vec![0.0; n];
    if n == 2 {
        let v = (x[1] - x[0]) / dt;
        return vec![v, v];
    }
    match scheme {
        DiffScheme::Central5 if n >= 5 => {
            let h12 = 12.0 * dt;
            for i in 2..n - 2 {
                d[i] = (x[i - 2] - 8.0 * x[i - 1] + 8.0 * x[i + 1] - x[i + 2]) / h12;
            }
            d[0] = (-25.0 * x[0] + 48.0 * x[1] - 36.0 * x[2] + 16.0 * x[3] - 3.0 * x[4]) / h12;
            d[1] = (-3.0 * x[0] - 10.0 * x[1] + 18.0 * x[2] - 6.0 * x[3] + x[4]) / h12;
            let (a, b, c, e, f) = (x[n - 1], x[n - 2], x[n - 3], x[n - 4], x[n - 5]);
            d[n - 1] = (25.0 * a - 48.0 * b + 36.0 * c - 16.0 * e + 3.0 * f) / h12;
            d[n - 2] = (3.0 * a + 10.0 * b - 18.0 * c + 6.0 * e - f) / h12;
        }
        _ => {
            let h2 = 2.0 * dt;
            for i in 1..n - 1 {
                d[i] = (x[i + 1] - x[i - 1]) / h2;
            }
            d[0] = (-3.0 * x[0] + 4.0 * x[1] - x[2]) / h2;
            d[n - 1] = (3.0 * x[n - 1] - 4.0 * x[n - 2] + x[n - 3]) / h2;
        }
    }
    d
}

/// Second derivative of `x` sampled every `dt` seconds (unit of x per second²), same length.
/// Interior: `(x[i+1] − 2x[i] + x[i−1]) / h²` (`Central3`) or the 5-point stencil (`Central5`);
/// ends by one-sided formulas of the same order (see the module table).
pub fn second_derivative(x: &[f64], dt: f64, scheme: DiffScheme) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    if !(dt.is_finite() && dt > 0.0) || n < 3 {
        return vec![f64::NAN; n];
    }
    let hh = dt * dt;
    if n == 3 {
        let v = (x[2] - 2.0 * x[1] + x[0]) / hh;
        return vec![v; 3];
    }
    let mut d = vec![0.0; n];
    match scheme {
        DiffScheme::Central5 if n >= 6 => {
            let h12 = 12.0 * hh;
            for i in 2..n - 2 {
                d[i] =
                    (-x[i - 2] + 16.0 * x[i - 1] - 30.0 * x[i] + 16.0 * x[i + 1] - x[i + 2]) / h12;
            }
            let one_sided0 = |y: [f64; 6]| {
                (45.0 * y[0] - 154.0 * y[1] + 214.0 * y[2] - 156.0 * y[3] + 61.0 * y[4]
                    - 10.0 * y[5])
                    / h12
            };
            let one_sided1 = |y: [f64; 6]| {
                (10.0 * y[0] - 15.0 * y[1] - 4.0 * y[2] + 14.0 * y[3] - 6.0 * y[4] + y[5]) / h12
            };
            let head = [x[0], x[1], x[2], x[3], x[4], x[5]];
            let tail = [x[n - 1], x[n - 2], x[n - 3], x[n - 4], x[n - 5], x[n - 6]];
            d[0] = one_sided0(head);
            d[1] = one_sided1(head);
            d[n - 1] = one_sided0(tail);
            d[n - 2] = one_sided1(tail);
        }
        _ => {
            for i in 1..n - 1 {
                d[i] = (x[i + 1] - 2.0 * x[i] + x[i - 1]) / hh;
            }
            d[0] = (2.0 * x[0] - 5.0 * x[1] + 4.0 * x[2] - x[3]) / hh;
            d[n - 1] = (2.0 * x[n - 1] - 5.0 * x[n - 2] + 4.0 * x[n - 3] - x[n - 4]) / hh;
        }
    }
    d
}
