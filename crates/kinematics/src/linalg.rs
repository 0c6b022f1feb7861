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
