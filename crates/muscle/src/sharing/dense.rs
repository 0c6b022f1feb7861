//! Small dense linear algebra on row-major slices (no allocation).

/// In-place Cholesky factorisation of the `k×k` symmetric positive-definite matrix `h`
/// (row-major, lower triangle used and overwritten by L). Returns false if a pivot is not
/// positive.
pub(crate) fn cholesky(h: &mut [f64], k: usize) -> bool {
    for j in 0..k {
        let mut d = h[j * k + j];
        for p in 0..j {
            d -= h[j * k + p] * h[j * k + p];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        h[j * k + j] = d;
        for i in j + 1..k {
            let mut s = h[i * k + j];
            for p in 0..j {
                s -= h[i * k + p] * h[j * k + p];
            }
            h[i * k + j] = s / d;
        }
    }
    true
}

/// Solve `L Lᵀ x = rhs` in place with the factor from [`cholesky`].
pub(crate) fn cholesky_solve(l: &[f64], k: usize, x: &mut [f64]) {
    for i in 0..k {
        let mut s = x[i];
        for p in 0..i {
            s -= l[i * k + p] * x[p];
        }
        x[i] = s / l[i * k + i];
    }
    for i in (0..k).rev() {
        let mut s = x[i];
        for p in i + 1..k {
            s -= l[p * k + i] * x[p];
        }
        x[i] = s / l[i * k + i];
    }
}

/// Householder QR of the `k×r` matrix `g` (row-major, overwritten: R in the upper triangle,
/// the essential parts of the Householder vectors below it, `beta` their scalars). Returns the
/// smallest |R_ii| relative to the largest column norm (0 for a rank-deficient G).
pub(crate) fn householder_qr(g: &mut [f64], k: usize, r: usize, beta: &mut [f64]) -> f64 {
    let mut colmax: f64 = 0.0;
    for j in 0..r {
        let mut s = 0.0;
        for i in 0..k {
            s += g[i * r + j] * g[i * r + j];
        }
        colmax = colmax.max(s.sqrt());
    }
    let mut rmin = f64::INFINITY;
    for j in 0..r {
        let mut s = 0.0;
        for i in j..k {
            s += g[i * r + j] * g[i * r + j];
        }
        let norm = s.sqrt();
        let x0 = g[j * r + j];
        let alpha = if x0 >= 0.0 { -norm } else { norm };
        if norm == 0.0 {
            beta[j] = 0.0;
            rmin = 0.0;
            continue;
        }
        // v = x − alpha e1, stored with v0 = 1 implicit scaling.
        let v0 = x0 - alpha;
        for i in j + 1..k {
            g[i * r + j] /= v0;
        }
        let mut vnorm2 = 1.0;
        for i in j + 1..k {
            vnorm2 += g[i * r + j] * g[i * r + j];
        }
        beta[j] = 2.0 / vnorm2;
        g[j * r + j] = alpha;
        // Apply to remaining columns.
        for c in j + 1..r {
            let mut d = g[j * r + c];
            for i in j + 1..k {
                d += g[i * r + j] * g[i * r + c];
            }
            d *= beta[j];
            g[j * r + c] -= d;
            for i in j + 1..k {
                g[i * r + c] -= d * g[i * r + j];
            }
        }
        rmin = rmin.min(alpha.abs());
    }
    if r == 0 || colmax == 0.0 {
        return if r == 0 { 1.0 } else { 0.0 };
    }
    rmin / colmax
}

/// Apply `Qᵀ` (from [`householder_qr`] of a `k×r` matrix) to the `k×c` row-major matrix `m`.
pub(crate) fn apply_qt(qr: &[f64], k: usize, r: usize, beta: &[f64], m: &mut [f64], c: usize) {
    for j in 0..r {
        if beta[j] == 0.0 {
            continue;
        }
        for col in 0..c {
            let mut d = m[j * c + col];
            for i in j + 1..k {
                d += qr[i * r + j] * m[i * c + col];
            }
            d *= beta[j];
            m[j * c + col] -= d;
            for i in j + 1..k {
                m[i * c + col] -= d * qr[i * r + j];
            }
        }
    }
}

/// Apply `Q` (from [`householder_qr`]) to the vector `v` (length k).
pub(crate) fn apply_q(qr: &[f64], k: usize, r: usize, beta: &[f64], v: &mut [f64]) {
    for j in (0..r).rev() {
        if beta[j] == 0.0 {
            continue;
        }
        let mut d = v[j];
        for i in j + 1..k {
            d += qr[i * r + j] * v[i];
        }
        d *= beta[j];
        v[j] -= d;
        for i in j + 1..k {
            v[i] -= d * qr[i * r + j];
        }
    }
}

/// Solve the upper-triangular `R y = rhs` (R in the upper triangle of the `k×r` QR storage).
pub(crate) fn solve_r(qr: &[f64], r: usize, y: &mut [f64]) {
    for i in (0..r).rev() {
        let mut s = y[i];
        for p in i + 1..r {
            s -= qr[i * r + p] * y[p];
        }
        y[i] = s / qr[i * r + i];
    }
}
