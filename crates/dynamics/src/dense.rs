//! Small dense linear algebra on caller-owned row-major buffers, in place, without allocation.
//!
//! Why not nalgebra's `LU`/`QR` here: they take ownership of (or clone) the matrix, so a per-frame
//! solve would allocate; the systems of the planar formulations are 8×8 to ~30×30, where a plain
//! partial-pivoting elimination on a reused buffer is both allocation-free and fast.

/// The matrix was singular to working precision at elimination step `step`.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("singular linear system (pivot {pivot:e} at step {step})")]
pub struct Singular {
    /// Elimination step (column) where the pivot vanished.
    pub step: usize,
    /// Magnitude of the best pivot found.
    pub pivot: f64,
}

/// Solve `A x = b` for square `A` (`n×n`, row-major in `a`) by Gaussian elimination with partial
/// pivoting. `a` is destroyed; `b` is overwritten by `x`.
pub fn lu_solve_in_place(a: &mut [f64], n: usize, b: &mut [f64]) -> Result<(), Singular> {
    debug_assert!(a.len() >= n * n && b.len() >= n);
    let scale = a[..n * n].iter().fold(0.0f64, |m, v| m.max(v.abs())).max(f64::MIN_POSITIVE);
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 1e-13 * scale) {
            return Err(Singular { step: k, pivot: best });
        }
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
            b.swap(k, p);
        }
        let inv = 1.0 / a[k * n + k];
        for i in k + 1..n {
            let f = a[i * n + k] * inv;
            if f != 0.0 {
                a[i * n + k] = 0.0;
                for j in k + 1..n {
                    a[i * n + j] -= f * a[k * n + j];
                }
                b[i] -= f * b[k];
            }
        }
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k * n + j] * b[j];
        }
        b[k] = s / a[k * n + k];
    }
    Ok(())
}

/// Least-squares solution of the overdetermined `A x ≈ b` (`m×n`, `m ≥ n`, row-major) by
/// Householder QR. `a` is destroyed; on return `b[..n]` holds `x` and `b[n..m]` the components of
/// the residual in the orthogonal complement (their norm is the residual norm).
pub fn lstsq_in_place(a: &mut [f64], m: usize, n: usize, b: &mut [f64]) -> Result<(), Singular> {
    debug_assert!(m >= n && a.len() >= m * n && b.len() >= m);
    let scale = a[..m * n].iter().fold(0.0f64, |mx, v| mx.max(v.abs())).max(f64::MIN_POSITIVE);
    for k in 0..n {
        let mut norm = 0.0;
        for i in k..m {
            norm += a[i * n + k] * a[i * n + k];
        }
        let norm = norm.sqrt();
        if !(norm > 1e-13 * scale) {
            return Err(Singular { step: k, pivot: norm });
        }
        let alpha = if a[k * n + k] > 0.0 { -norm } else { norm };
        // v = x - alpha e1 stored in column k (rows k..m)
        a[k * n + k] -= alpha;
        let mut vnorm2 = 0.0;
        for i in k..m {
            vnorm2 += a[i * n + k] * a[i * n + k];
        }
        // apply H = I - 2 v vᵀ / (vᵀv) to remaining columns and b
        for j in k + 1..n {
            let mut s = 0.0;
            for i in k..m {
                s += a[i * n + k] * a[i * n + j];
            }
            let f = 2.0 * s / vnorm2;
            for i in k..m {
                a[i * n + j] -= f * a[i * n + k];
            }
        }
        let mut s = 0.0;
        for i in k..m {
            s += a[i * n + k] * b[i];
        }
        let f = 2.0 * s / vnorm2;
        for i in k..m {
            b[i] -= f * a[i * n + k];
        }
        a[k * n + k] = alpha; // R diagonal
    }
    for k in (0..n).rev() {
        let mut s = b[k];
        for j in k + 1..n {
            s -= a[k * n + j] * b[j];
        }
        b[k] = s / a[k * n + k];
    }
    Ok(())
}

/// Cholesky factorisation `A = L Lᵀ` of a symmetric positive definite `n×n` matrix (row-major,
/// lower triangle read), in place: on return the lower triangle of `a` holds `L`.
pub fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), Singular> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) {
            return Err(Singular { step: j, pivot: d });
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    Ok(())
}

/// Overwrite the `n×m` row-major block `x` (stride `m`) with `L⁻¹ x`, `L` from
/// [`cholesky_in_place`] (stride `n`).
pub fn forward_substitute(l: &[f64], n: usize, x: &mut [f64], m: usize) {
    for i in 0..n {
        for j in 0..m {
            let mut s = x[i * m + j];
            for k in 0..i {
                s -= l[i * n + k] * x[k * m + j];
            }
            x[i * m + j] = s / l[i * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn cholesky_whitens() {
        use super::*;
        let a0 = vec![4.0, 2.0, 0.4, 2.0, 3.0, 0.5, 0.4, 0.5, 2.0];
        let mut l = a0.clone();
        cholesky_in_place(&mut l, 3).unwrap();
        // L⁻¹ A L⁻ᵀ = I: check L⁻¹ A then compare with Lᵀ
        let mut x = a0.clone();
        forward_substitute(&l, 3, &mut x, 3);
        for i in 0..3 {
            for j in 0..3 {
                let lt = if j >= i { l[j * 3 + i] } else { 0.0 };
                assert!((x[i * 3 + j] - lt).abs() < 1e-13);
            }
        }
    }
    use super::*;
    #[test]
    fn lu_solves_a_pivoting_case() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let x = [1.0, -2.0, 0.5];
        let a0 = a.clone();
        let mut b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| a0[i * 3 + j] * x[j]).sum()).collect();
        lu_solve_in_place(&mut a, 3, &mut b).unwrap();
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
        let mut s = vec![1.0, 2.0, 2.0, 4.0];
        assert!(lu_solve_in_place(&mut s, 2, &mut [1.0, 1.0]).is_err());
    }
    #[test]
    fn lstsq_matches_normal_equations() {
        // fit y = c0 + c1 t to 4 points
        let t = [0.0, 1.0, 2.0, 3.0];
        let y = [1.0, 2.9, 5.2, 6.8];
        let mut a: Vec<f64> = t.iter().flat_map(|&ti| [1.0, ti]).collect();
        let mut b = y.to_vec();
        lstsq_in_place(&mut a, 4, 2, &mut b).unwrap();
        // normal equations: [4 6; 6 14] c = [sum y, sum t y]
        let sy: f64 = y.iter().sum();
        let sty: f64 = t.iter().zip(&y).map(|(a, b)| a * b).sum();
        let det = 4.0 * 14.0 - 36.0;
        let c0 = (14.0 * sy - 6.0 * sty) / det;
        let c1 = (4.0 * sty - 6.0 * sy) / det;
        assert!((b[0] - c0).abs() < 1e-13 && (b[1] - c1).abs() < 1e-13);
    }
}
