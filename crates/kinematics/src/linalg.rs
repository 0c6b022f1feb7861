//! In-place dense symmetric solvers without allocation: cyclic Jacobi eigen-decomposition
//! pseudo-inverse (the reference), Cholesky and its inverse, and the minimum-norm solution of a
//! positive semi-definite system by pivoted Cholesky (the fast consistency step).
// Dense index arithmetic mirrors the matrix formulas; the negated comparisons reject NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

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
        // solve L y = e_c (y_i = 0 for i < c), then Lᵀ x = y for x_i, i ≥ c only (back
        // substitution from the bottom needs no x_k with k < i); the rest by symmetry
        col[c] = 1.0 / l[c * n + c];
        for i in c + 1..n {
            let row = &l[i * n + c..i * n + i];
            let s: f64 = row.iter().zip(&col[c..i]).map(|(a, b)| a * b).sum();
            col[i] = -s / l[i * n + i];
        }
        // column-oriented (axpy with the contiguous row i of L): no serial dependency chain
        for i in (c..n).rev() {
            let x = col[i] / l[i * n + i];
            col[i] = x;
            for (y, &lik) in col[c..i].iter_mut().zip(&l[i * n + c..i * n + i]) {
                *y -= lik * x;
            }
        }
        for i in c..n {
            inv[i * n + c] = col[i];
            inv[c * n + i] = col[i];
        }
    }
}

/// Minimum-norm least-squares solution `x = s⁺ b` of the symmetric positive semi-definite system
/// `s x = b`, from a Cholesky factorisation with diagonal pivoting (Higham, *Accuracy and
/// Stability of Numerical Algorithms*, 2nd ed., §10.3), `P s Pᵀ = [L₁₁; L₂₁] [L₁₁; L₂₁]ᵀ` with
/// `L₁₁` (`r × r`) lower triangular, `r` the rank. The factorisation stops when the largest
/// remaining pivot is at most `rel_tol` times the largest diagonal entry of `s` (the rank
/// decision, like the eigenvalue cut-off of [`sym_pinv_solve`]). Then, with the null-space basis
/// `Z = Pᵀ [−L₁₁⁻ᵀ L₂₁ᵀ; I]` (`n × (n − r)`) and `Π = I − Z (ZᵀZ)⁻¹ Zᵀ` the orthogonal
/// projector on range(s):
///
/// ```text
/// (s) => P, L₁₁, L₂₁, r           pivoted Cholesky, lower triangle only
/// (L, b) => b' = Π b              b projected on range(s)
/// (L, b') => x_B                  basic solution, L₁₁ L₁₁ᵀ x₁ = b'₁, x₂ = 0 (exact as b' ∈ range)
/// (x_B) => x = Π x_B              the solution in range(s) = the minimum-norm one = s⁺ b
/// ```
///
/// About `n³/6` flops (plus `(n − r) r²/2` for `Z`), against the tens of `n³` of the Jacobi
/// eigen-decomposition.
///
/// `s` (row-major `n × n`, lower triangle read) is destroyed, `b` is replaced by `x`; `perm`,
/// `tmp` (length `n`) and `z` (`n × n`) are scratch. Returns the rank, or `None` if `s` is not
/// positive semi-definite beyond round-off or not finite.
pub(crate) fn psd_pinv_solve(
    s: &mut [f64],
    b: &mut [f64],
    perm: &mut [usize],
    tmp: &mut [f64],
    z: &mut [f64],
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
    // right-looking factorisation of the symmetrically permuted matrix on the lower triangle,
    // swaps done physically (row i of the working matrix is row perm[i] of the original): the
    // columns left of the current one hold L, the trailing lower triangle the Schur complement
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
            // symmetric swap of indices j < p in lower-triangle storage
            for k in 0..j {
                s.swap(j * n + k, p * n + k);
            }
            s.swap(j * n + j, p * n + p);
            for k in j + 1..p {
                s.swap(k * n + j, p * n + k);
            }
            for k in p + 1..n {
                s.swap(k * n + j, k * n + p);
            }
            perm.swap(j, p);
            b.swap(j, p);
        }
        let d = best.sqrt();
        s[j * n + j] = d;
        let inv = 1.0 / d;
        // column j of L, also kept contiguous in tmp for the rank-1 update of the trailing block
        for i in j + 1..n {
            s[i * n + j] *= inv;
            tmp[i] = s[i * n + j];
        }
        for i in j + 1..n {
            let lij = tmp[i];
            if lij == 0.0 {
                continue;
            }
            let row = &mut s[i * n + j + 1..=i * n + i];
            for (x, &l) in row.iter_mut().zip(&tmp[j + 1..=i]) {
                *x -= lij * l;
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
    let q = n - r;
    // Z (pivoted order) stored column-wise: z[c * n + i], c < q; rows r.. are the identity,
    // rows ..r solve L₁₁ᵀ y = −(row r + c of L₂₁)ᵀ
    for c in 0..q {
        let zc = &mut z[c * n..c * n + n];
        for i in 0..r {
            zc[i] = -s[(r + c) * n + i];
        }
        for i in (0..r).rev() {
            let x = zc[i] / s[i * n + i];
            zc[i] = x;
            for (y, &lik) in zc[..i].iter_mut().zip(&s[i * n..i * n + i]) {
                *y -= lik * x;
            }
        }
        for i in r..n {
            zc[i] = if i - r == c { 1.0 } else { 0.0 };
        }
    }
    // ZᵀZ (q × q) and its Cholesky factor in the trailing block of `s` (free now: it held the
    // round-off Schur complement)
    for a in 0..q {
        for c in 0..=a {
            let mut v = 0.0;
            for i in 0..n {
                v += z[a * n + i] * z[c * n + i];
            }
            s[(r + a) * n + r + c] = v;
        }
    }
    if q > 0 && !cholesky_sub(s, n, r, q) {
        return None;
    }
    // b' = Π b, then the basic solution, then x = Π x_B
    project_out(s, z, b, tmp, n, r, q);
    for i in 0..r {
        let mut v = b[i];
        for k in 0..i {
            v -= s[i * n + k] * b[k];
        }
        b[i] = v / s[i * n + i];
    }
    for i in (0..r).rev() {
        let x = b[i] / s[i * n + i];
        b[i] = x;
        for (y, &lik) in b[..i].iter_mut().zip(&s[i * n..i * n + i]) {
            *y -= lik * x;
        }
    }
    for v in b.iter_mut().take(n).skip(r) {
        *v = 0.0;
    }
    project_out(s, z, b, tmp, n, r, q);
    tmp[..n].copy_from_slice(&b[..n]);
    for i in 0..n {
        b[perm[i]] = tmp[i];
    }
    Some(rank)
}

/// Cholesky in place of the `q × q` block of `s` (row stride `n`) starting at `(r, r)`.
fn cholesky_sub(s: &mut [f64], n: usize, r: usize, q: usize) -> bool {
    let at = |i: usize, j: usize| (r + i) * n + r + j;
    for j in 0..q {
        let mut d = s[at(j, j)];
        for k in 0..j {
            d -= s[at(j, k)] * s[at(j, k)];
        }
        if !(d > 0.0) || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        s[at(j, j)] = d;
        for i in j + 1..q {
            let mut v = s[at(i, j)];
            for k in 0..j {
                v -= s[at(i, k)] * s[at(j, k)];
            }
            s[at(i, j)] = v / d;
        }
    }
    true
}

/// `v ← v − Z (ZᵀZ)⁻¹ Zᵀ v` with `Z` in `z` (column-wise, `q` columns of length `n`) and the
/// Cholesky factor of `ZᵀZ` in the `(r, r)` block of `s`; `tmp[..q]` is scratch.
fn project_out(s: &[f64], z: &[f64], v: &mut [f64], tmp: &mut [f64], n: usize, r: usize, q: usize) {
    if q == 0 {
        return;
    }
    let at = |i: usize, j: usize| (r + i) * n + r + j;
    for c in 0..q {
        let mut w = 0.0;
        for i in 0..n {
            w += z[c * n + i] * v[i];
        }
        tmp[c] = w;
    }
    for i in 0..q {
        let mut w = tmp[i];
        for k in 0..i {
            w -= s[at(i, k)] * tmp[k];
        }
        tmp[i] = w / s[at(i, i)];
    }
    for i in (0..q).rev() {
        let mut w = tmp[i];
        for k in i + 1..q {
            w -= s[at(k, i)] * tmp[k];
        }
        tmp[i] = w / s[at(i, i)];
    }
    for c in 0..q {
        let t = tmp[c];
        for i in 0..n {
            v[i] -= t * z[c * n + i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [−1, 1).
    fn rnd(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn psd_pinv_equals_eigen_pinv_on_rank_deficient_matrices() {
        let mut st = 0x9e3779b97f4a7c15u64;
        for (n, rank) in [(1, 1), (5, 5), (6, 4), (12, 9), (33, 30), (20, 1), (8, 0)] {
            // s = A Aᵀ with A n × rank, and an inconsistent right-hand side
            let a: Vec<f64> = (0..n * rank).map(|_| rnd(&mut st)).collect();
            let mut s = vec![0.0; n * n];
            for i in 0..n {
                for j in 0..n {
                    s[i * n + j] = (0..rank).map(|k| a[i * rank + k] * a[j * rank + k]).sum();
                }
            }
            let b: Vec<f64> = (0..n).map(|_| rnd(&mut st)).collect();
            let (mut s1, mut x1) = (s.clone(), b.clone());
            let (mut v, mut t) = (vec![0.0; n * n], vec![0.0; n]);
            sym_pinv_solve(&mut s1, &mut x1, &mut v, &mut t, n, 1e-12);
            let (mut s2, mut x2) = (s.clone(), b.clone());
            let (mut perm, mut z) = (vec![0; n], vec![0.0; n * n]);
            let r = psd_pinv_solve(&mut s2, &mut x2, &mut perm, &mut t, &mut z, n, 1e-12);
            assert_eq!(r, Some(rank), "n {n}");
            let scale = x1.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let err = x1.iter().zip(&x2).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(err <= 1e-9 * scale, "n {n} rank {rank}: {err:e} (scale {scale:e})");
        }
        // not positive semi-definite
        let mut s = vec![1.0, 0.0, 0.0, -1.0];
        let mut b = vec![1.0, 1.0];
        let (mut perm, mut t, mut z) = (vec![0; 2], vec![0.0; 2], vec![0.0; 4]);
        assert_eq!(psd_pinv_solve(&mut s, &mut b, &mut perm, &mut t, &mut z, 2, 1e-12), None);
    }

    #[test]
    fn cholesky_inverse_is_the_inverse() {
        let mut st = 12345u64;
        let n = 18;
        let a: Vec<f64> = (0..n * n).map(|_| rnd(&mut st)).collect();
        let mut h = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                h[i * n + j] = (0..n).map(|k| a[i * n + k] * a[j * n + k]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        let mut l = h.clone();
        assert!(cholesky(&mut l, n));
        let (mut inv, mut col) = (vec![0.0; n * n], vec![0.0; n]);
        cholesky_inverse(&l, &mut inv, &mut col, n);
        for i in 0..n {
            for j in 0..n {
                let p: f64 = (0..n).map(|k| h[i * n + k] * inv[k * n + j]).sum();
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-10, "({i}, {j}): {p}");
            }
        }
        let mut not_pd = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut not_pd, 2));
    }
}
