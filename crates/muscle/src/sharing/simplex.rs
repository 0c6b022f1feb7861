//! Dense two-phase simplex (Bland's rule) for the min-max LP
//! `min t  s.t.  A x = b,  0 ≤ x_j ≤ t` — the fast path of [`super::Workspace::solve_minmax`]
//! when there are no free variables, no reserves and all lower bounds are zero. Anything it
//! cannot settle (pivot limit, Phase I residual, bound violations) is handed back to the
//! Clarabel path, so it never decides infeasibility itself.

/// Scratch space for the tableau.
#[derive(Debug, Clone, Default)]
pub(crate) struct Simplex {
    tab: Vec<f64>,
    basis: Vec<usize>,
    red: Vec<f64>,
}

impl Simplex {
    /// Solve; on success writes `x` (length n) and returns `(t, pivots)`.
    pub(crate) fn minmax(
        &mut self,
        k: usize,
        n: usize,
        a: &[f64],
        b: &[f64],
        x: &mut [f64],
    ) -> Option<(f64, usize)> {
        // Columns: x (n), s (n), t, art (k), rhs.
        let nv = 2 * n + 1 + k;
        let w = nv + 1;
        let m = k + n;
        let tcol = 2 * n;
        self.tab.clear();
        self.tab.resize(m * w, 0.0);
        self.basis.clear();
        self.red.clear();
        self.red.resize(w, 0.0);
        let tab = &mut self.tab;
        for i in 0..k {
            let scale = a[i * n..(i + 1) * n]
                .iter()
                .fold(0.0f64, |s, v| s.max(v.abs()));
            if !(scale > 0.0) {
                return None;
            }
            let sign = if b[i] < 0.0 { -1.0 } else { 1.0 } / scale;
            for j in 0..n {
                tab[i * w + j] = sign * a[i * n + j];
            }
            tab[i * w + 2 * n + 1 + i] = 1.0;
            tab[i * w + nv] = sign * b[i];
            self.basis.push(2 * n + 1 + i);
        }
        for j in 0..n {
            let r = k + j;
            tab[r * w + j] = 1.0;
            tab[r * w + n + j] = 1.0;
            tab[r * w + tcol] = -1.0;
            self.basis.push(n + j);
        }
        let eps = 1e-11;
        let mut pivots = 0;
        for phase in 0..2 {
            // Reduced costs for the current basis.
            let cost = |j: usize| -> f64 {
                if phase == 0 {
                    if j > tcol && j < nv {
                        1.0
                    } else {
                        0.0
                    }
                } else if j == tcol {
                    1.0
                } else {
                    0.0
                }
            };
            for j in 0..w {
                let mut d = if j < nv { cost(j) } else { 0.0 };
                for r in 0..m {
                    d -= cost(self.basis[r]) * tab[r * w + j];
                }
                self.red[j] = d;
            }
            loop {
                let limit = if phase == 0 { nv } else { tcol + 1 };
                let Some(e) = (0..limit).find(|&j| self.red[j] < -eps) else {
                    break;
                };
                // Ratio test with Bland tie-breaking.
                let mut best: Option<(f64, usize, usize)> = None;
                for r in 0..m {
                    let p = tab[r * w + e];
                    if p > eps {
                        let q = tab[r * w + nv] / p;
                        let better = match best {
                            None => true,
                            Some((bq, _, bv)) => {
                                q < bq - 1e-14 || (q <= bq + 1e-14 && self.basis[r] < bv)
                            }
                        };
                        if better {
                            best = Some((q, r, self.basis[r]));
                        }
                    }
                }
                let (_, r, _) = best?; // unbounded: cannot happen for this LP
                pivot(tab, &mut self.red, m, w, r, e);
                self.basis[r] = e;
                pivots += 1;
                if pivots > 50 * (m + nv) {
                    return None;
                }
            }
            if phase == 0 {
                if -self.red[nv] > 1e-9 {
                    return None; // Phase I residual: let the Clarabel path decide.
                }
                // Drive artificials out of the basis where possible.
                for r in 0..m {
                    if self.basis[r] > tcol {
                        if let Some(e) = (0..=tcol).find(|&j| tab[r * w + j].abs() > 1e-9) {
                            pivot(tab, &mut self.red, m, w, r, e);
                            self.basis[r] = e;
                        }
                    }
                }
            }
        }
        x.fill(0.0);
        let mut t = 0.0;
        for r in 0..m {
            let v = tab[r * w + nv];
            let bv = self.basis[r];
            if bv < n {
                x[bv] = v.max(0.0);
            } else if bv == tcol {
                t = v;
            } else if bv > tcol && v.abs() > 1e-9 {
                return None;
            }
        }
        Some((t, pivots))
    }
}

fn pivot(tab: &mut [f64], red: &mut [f64], m: usize, w: usize, r: usize, e: usize) {
    let p = tab[r * w + e];
    for c in 0..w {
        tab[r * w + c] /= p;
    }
    for i in 0..m {
        if i != r {
            let f = tab[i * w + e];
            if f != 0.0 {
                for c in 0..w {
                    tab[i * w + c] -= f * tab[r * w + c];
                }
            }
        }
    }
    let f = red[e];
    if f != 0.0 {
        for c in 0..w {
            red[c] -= f * tab[r * w + c];
        }
    }
}
