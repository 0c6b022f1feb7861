//! In-place dense symmetric eigen-decomposition (cyclic Jacobi) used for rank-robust solves
//! without allocation.

/// Cyclic Jacobi eigen-decomposition of the symmetric row-major `n × n` matrix `a` (destroyed:
/// its diagonal ends up holding the eigenvalues); `v` receives the eigenvectors as columns.
pub(crate) fn jacobi_eigen(a: &mut [f64], v: &mut [f64], n: usize) {
    v.iter_mut().for_each(|x| *x = 0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..60 {
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += a[i * n + i] * a[i * n + i];
            for j in i + 1..n {
                off += a[i * n + j] * a[i * n + j];
            }
        }
        if off <= 1e-32 * diag || off == 0.0 {
            return;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let app = a[p * n + p];
                let aqq = a[q * n + q];
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
}

/// Minimum-norm solution of the symmetric system `a x = b` (pseudo-inverse, eigenvalues below
/// `rel_tol · max|λ|` treated as zero). `a` is destroyed; `v`, `tmp` are scratch (n² and n).
pub(crate) fn sym_pinv_solve(
    a: &mut [f64],
    b: &mut [f64],
    v: &mut [f64],
    tmp: &mut [f64],
    n: usize,
    rel_tol: f64,
) {
    jacobi_eigen(a, v, n);
    let lmax = (0..n).map(|i| a[i * n + i].abs()).fold(0.0, f64::max);
    for (j, t) in tmp.iter_mut().enumerate().take(n) {
        let lam = a[j * n + j];
        let mut proj = 0.0;
        for k in 0..n {
            proj += v[k * n + j] * b[k];
        }
        *t = if lam.abs() > rel_tol * lmax {
            proj / lam
        } else {
            0.0
        };
    }
    for (k, bk) in b.iter_mut().enumerate().take(n) {
        let mut s = 0.0;
        for j in 0..n {
            s += v[k * n + j] * tmp[j];
        }
        *bk = s;
    }
}

/// Cholesky factorisation in place of the symmetric positive-definite row-major `n × n` matrix
/// `a` (lower triangle read; `L` written to it, `a = L Lᵀ`). Returns `false` when a pivot is not
/// positive (the matrix is not positive definite) or not finite.
pub(crate) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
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
    true
}

/// Inverse of `L Lᵀ` from the Cholesky factor `l` (as left by [`cholesky`]) into `inv` (full
/// symmetric, row-major `n × n`); `col` is scratch of length `n`.
pub(crate) fn cholesky_inverse(l: &[f64], inv: &mut [f64], col: &mut [f64], n: usize) {
    for c in 0..n {
        // solve L y = e_c (y_i = 0 for i < c), then Lᵀ x = y
        col[..n].iter_mut().for_each(|v| *v = 0.0);
        col[c] = 1.0 / l[c * n + c];
        for i in c + 1..n {
            let mut s = 0.0;
            for k in c..i {
                s -= l[i * n + k] * col[k];
            }
            col[i] = s / l[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = col[i];
            for k in i + 1..n {
                s -= l[k * n + i] * col[k];
            }
            col[i] = s / l[i * n + i];
        }
        for i in 0..n {
            inv[i * n + c] = col[i];
        }
    }
}

/// Minimum-norm least-squares solution `x = s⁺ b` of the symmetric positive semi-definite system
/// `s x = b`, from a Cholesky factorisation with diagonal pivoting (Higham, *Accuracy and
/// Stability of Numerical Algorithms*, 2nd ed., §10.3), `P s Pᵀ = L Lᵀ` with `L` (`n × r`) of
/// full column rank `r`: then `s⁺ = Pᵀ L (Lᵀ L)⁻² Lᵀ P`. The factorisation stops when the largest
/// remaining pivot is at most `rel_tol` times the largest diagonal entry of `s` (the rank
/// decision, like the eigenvalue cut-off of [`sym_pinv_solve`]). For `n × n` this costs about
/// `n³/3` flops against the tens of `n³` of the Jacobi eigen-decomposition.
///
/// `s` (row-major `n × n`, both triangles) is destroyed, `b` is replaced by `x`; `perm`, `tmp`
/// (length `n`) and `gram` (`n × n`) are scratch. Returns the rank, or `None` if `s` is not
/// positive semi-definite beyond round-off or not finite.
pub(crate) fn psd_pinv_solve(
    s: &mut [f64],
    b: &mut [f64],
    perm: &mut [usize],
    tmp: &mut [f64],
    gram: &mut [f64],
    n: usize,
    rel_tol: f64,
) -> Option<usize> {
    for (i, p) in perm.iter_mut().enumerate().take(n) {
        *p = i;
    }
    let dmax = (0..n).map(|i| s[i * n + i]).fold(0.0f64, f64::max);
    if !dmax.is_finite() {
        return None;
    }
    let tol = rel_tol * dmax;
    // outer-product (right-looking) factorisation of the symmetrically permuted matrix, swaps
    // done physically: row i of the working matrix is row perm[i] of the original; the columns
    // left of the current one hold L, the trailing block the (full, symmetric) Schur complement
    let mut rank = n;
    for j in 0..n {
        let (mut p, mut best) = (j, f64::NEG_INFINITY);
        for i in j..n {
            let d = s[i * n + i];
            if d > best {
                best = d;
                p = i;
            }
        }
        if !best.is_finite() {
            return None;
        }
        if best <= tol {
            rank = j;
            break;
        }
        if p != j {
            for k in 0..n {
                s.swap(j * n + k, p * n + k);
            }
            for k in 0..n {
                s.swap(k * n + j, k * n + p);
            }
            perm.swap(j, p);
            b.swap(j, p);
        }
        let d = best.sqrt();
        s[j * n + j] = d;
        for i in j + 1..n {
            s[i * n + j] /= d;
        }
        for i in j + 1..n {
            let lij = s[i * n + j];
            if lij == 0.0 {
                continue;
            }
            for k in j + 1..n {
                s[i * n + k] -= lij * s[k * n + j];
            }
        }
    }
    // a clearly negative remaining pivot means the matrix was not positive semi-definite
    for i in rank..n {
        if s[i * n + i] < -1e3 * tol.max(f64::MIN_POSITIVE) {
            return None;
        }
    }
    let r = rank;
    // L is s[i * n + j] for j < r, i >= j (rows in pivoted order)
    // y = Lᵀ b
    for j in 0..r {
        let mut v = 0.0;
        for i in j..n {
            v += s[i * n + j] * b[i];
        }
        tmp[j] = v;
    }
    // M = Lᵀ L (r × r, lower triangle, row-major with stride r), then its Cholesky factor
    for j in 0..r {
        for k in 0..=j {
            let mut v = 0.0;
            for i in j..n {
                v += s[i * n + j] * s[i * n + k];
            }
            gram[j * r + k] = v;
        }
    }
    if !cholesky(gram, r) {
        return None;
    }
    // w = M⁻¹ M⁻¹ y: two solves with R Rᵀ
    for _ in 0..2 {
        for i in 0..r {
            let mut v = tmp[i];
            for k in 0..i {
                v -= gram[i * r + k] * tmp[k];
            }
            tmp[i] = v / gram[i * r + i];
        }
        for i in (0..r).rev() {
            let mut v = tmp[i];
            for k in i + 1..r {
                v -= gram[k * r + i] * tmp[k];
            }
            tmp[i] = v / gram[i * r + i];
        }
    }
    // x' = L w (in pivoted order, into b), then x[perm[i]] = x'[i]
    for i in 0..n {
        let mut v = 0.0;
        for j in 0..r.min(i + 1) {
            v += s[i * n + j] * tmp[j];
        }
        b[i] = v;
    }
    tmp[..n].copy_from_slice(&b[..n]);
    for i in 0..n {
        b[perm[i]] = tmp[i];
    }
    Some(rank)
}
