//! `WrapEllipsoid` as OpenSim 4.6 computes it (`WrapEllipsoid::wrapLine`), re-derived here from
//! its definition so that the same tangent points and surface length come out:
//!
//! 1. Everything is scaled by `3 / (a + b + c)` (the semi-axes' sum), as OpenSim does.
//! 2. An end point inside the ellipsoid (`(x/a)² + … − 1 < −1e-4`): inside, no wrap; end points in
//!    line with the centre, or a straight line that does not cross the ellipsoid between them:
//!    no wrap. Otherwise the wrap is mandatory.
//! 3. A point `c1` on the surface fixes the wrapping plane (through the two path points and
//!    `c1`): by the `method` — *axial* ("Frans"): the segment's crossing of the coordinate plane
//!    normal to the axis most parallel to it, projected onto the ellipse in that plane;
//!    *midpoint*: the middle of the chord, projected; *hybrid*: axial when the segment is within
//!    25.8° of an axis (|cos| > 0.9, faded near the chord's ends), the "fan" (the mean of the
//!    directions from 298 chord points to their nearest surface points) when it is beyond 45°
//!    (|cos| ≤ 0.7073), blended linearly between. A constrained ellipsoid (`quadrant`) flips
//!    `c1` to the active side.
//! 4. Each tangent point starts at `c1` and is moved by OpenSim's damped Gauss–Newton iteration
//!    on four residuals (in the plane, on the surface, tangent to the line from the path point)
//!    until their squared sum is below 1e-8 (at most 50 steps; the step, its damping and
//!    line-search are OpenSim's).
//! 5. The surface length is that of a polyline of `⌊d / 1 mm⌋` segments (at most 499; `d` the
//!    chord between the tangent points, the chord itself when shorter than 1 mm) whose vertices
//!    are the ellipsoid's intersections with rays, in the wrapping plane, from the point where
//!    the plane meets the coordinate axis most normal to it. A constrained ellipsoid whose first
//!    or last surface segment turns back towards its path point is wrapped the long way round.
//!
//! Nearest points on the ellipsoid (and ellipse) are Eberly's Newton iteration on the Lagrange
//! parameter, with OpenSim's special cases near the coordinate planes and axes; a Newton run
//! that does not converge in 64 steps leaves its output as it was, as OpenSim's does.
//!
//! Deliberate difference: OpenSim seeds `c1` from the previous frame's wrap before computing it;
//! every branch of its computation overwrites it except that non-converging nearest-point case,
//! where this crate (no memory between frames) keeps the origin instead.

use crate::wrap::{WrapCode, WrapHit, WrapMethod};
use nalgebra::{Matrix4, Vector3, Vector4};

type V3 = Vector3<f64>;

const TANGENT_TOLERANCE: f64 = 1e-8;
const MU_BLEND_MIN: f64 = 0.7073;
const MU_BLEND_MAX: f64 = 0.9;
const FAN_SAMPLES: usize = 300;
const SV_BOUNDARY_BLEND: f64 = 0.3;
const ROUNDOFF: f64 = 2e-13;

fn normalize_or_zero(v: &V3) -> V3 {
    let m = v.norm();
    if m >= f64::EPSILON {
        v * (1.0 / m)
    } else {
        V3::zeros()
    }
}

fn dsign(x: f64) -> i32 {
    if x >= 0.0 {
        1
    } else {
        -1
    }
}

fn near_zero(x: f64) -> bool {
    x.abs() <= ROUNDOFF
}

/// Nearest point to `(u, v)` on the ellipse `(x/a)² + (y/b)² = 1`.
fn closest_on_ellipse(a: f64, b: f64, u: f64, v: f64) -> (f64, f64) {
    let (a2, b2) = (a * a, b * b);
    let (a2u2, b2v2) = (a2 * u * u, b2 * v * v);
    let (near_x, near_y) = (near_zero(u), near_zero(v));
    if near_x && near_y {
        return if a < b { (if u < 0.0 { -a } else { a }, v) } else { (u, if v < 0.0 { -b } else { b }) };
    }
    if near_x {
        if a >= b || v.abs() >= b - a2 / b {
            return (u, if v >= 0.0 { b } else { -b });
        }
        let y = b2 * v / (b2 - a2);
        let ydb = y / b;
        return (a * (1.0 - ydb * ydb).abs().sqrt(), y);
    }
    if near_y {
        if b >= a || u.abs() >= a - b2 / a {
            return (if u >= 0.0 { a } else { -a }, v);
        }
        let x = a2 * u / (a2 - b2);
        let xda = x / a;
        return (x, b * (1.0 - xda * xda).abs().sqrt());
    }
    let mut t = if (u / a) * (u / a) + (v / b) * (v / b) < 1.0 { 0.0 } else { a.max(b) * (u * u + v * v).sqrt() };
    let (mut p, mut q) = (0.0, 0.0);
    for _ in 0..64 {
        p = t + a2;
        q = t + b2;
        let (p2, q2) = (p * p, q * q);
        let f = p2 * q2 - a2u2 * q2 - b2v2 * p2;
        if f.abs() < 1e-9 {
            break;
        }
        let fp = 2.0 * (p * q * (p + q) - a2u2 * q - b2v2 * p);
        t -= f / fp;
    }
    (a2 * u / p, b2 * v / q)
}

/// The ellipsoid of semi-axes `a` (scaled) and `dims` (as in the file: only their sums are
/// compared, to pick a special-case plane).
struct Ellipsoid {
    a: V3,
    dims: V3,
}

impl Ellipsoid {
    /// Nearest point to `p` on the ellipsoid, written to `out`; `axis` forces the reduction to
    /// the ellipse in the plane normal to that axis (through `p`). `out` is left unchanged when
    /// the general case does not converge.
    fn closest(&self, p: &V3, axis: Option<usize>, out: &mut V3) {
        let axis = axis.or_else(|| {
            let mut best: Option<usize> = None;
            let mut min_sum = f64::INFINITY;
            for i in 0..3 {
                if near_zero(p[i]) {
                    let s: f64 = (0..3).filter(|&j| j != i).map(|j| self.dims[j]).sum();
                    if min_sum > s {
                        best = Some(i);
                        min_sum = s;
                    }
                }
            }
            best
        });
        let a = &self.a;
        match axis {
            Some(0) => {
                let (y, z) = closest_on_ellipse(a[1], a[2], p[1], p[2]);
                *out = V3::new(p[0], y, z);
                return;
            }
            Some(1) => {
                let (z, x) = closest_on_ellipse(a[2], a[0], p[2], p[0]);
                *out = V3::new(x, p[1], z);
                return;
            }
            Some(_) => {
                let (x, y) = closest_on_ellipse(a[0], a[1], p[0], p[1]);
                *out = V3::new(x, y, p[2]);
                return;
            }
            None => {}
        }
        let (a2, b2, c2) = (a[0] * a[0], a[1] * a[1], a[2] * a[2]);
        let (u, v, w) = (p[0], p[1], p[2]);
        let (a2u2, b2v2, c2w2) = (a2 * (u * u), b2 * (v * v), c2 * (w * w));
        let mut t = if (u / a[0]) * (u / a[0]) + (v / a[1]) * (v / a[1]) + (w / a[2]) * (w / a[2]) < 1.0 {
            0.0
        } else {
            a[0].max(a[1]).max(a[2]) * (u * u + v * v + w * w).sqrt()
        };
        for _ in 0..64 {
            let (pp, qq, rr) = (t + a2, t + b2, t + c2);
            let (p2, q2, r2) = (pp * pp, qq * qq, rr * rr);
            let f = p2 * q2 * r2 - a2u2 * q2 * r2 - b2v2 * p2 * r2 - c2w2 * p2 * q2;
            if f.abs() < 1e-9 {
                *out = V3::new(a2 * u / pp, b2 * v / qq, c2 * w / rr);
                return;
            }
            let (pq, pr, qr, pqr) = (pp * qq, pp * rr, qq * rr, pp * qq * rr);
            let fp = 2.0 * (pqr * (qr + pr + pq) - a2u2 * qr * (qq + rr) - b2v2 * pr * (pp + rr) - c2w2 * pq * (pp + qq));
            t -= f / fp;
        }
    }

    /// `(x/a)² + (y/b)² + (z/c)² − 1` (centre at the origin), summed in OpenSim's order.
    fn level(&self, p: &V3) -> f64 {
        let mut e = -1.0;
        for i in 0..3 {
            e += (p[i] / self.a[i]) * (p[i] / self.a[i]);
        }
        e
    }

    /// OpenSim's tangent-point iteration: `r` (from `c1`) moved to the point of the plane
    /// `vs·x + vs4 = 0` on the surface whose tangent plane contains `p` (`pe` = level of `p`).
    fn tangent_point(&self, pe: f64, r: &mut V3, p: &V3, vs: &V3, vs4: f64) {
        if pe.abs() < 0.0001 {
            *r = *p;
            return;
        }
        let a = &self.a;
        let grad = |r: &V3| V3::new(2.0 * r[0] / (a[0] * a[0]), 2.0 * r[1] / (a[1] * a[1]), 2.0 * r[2] / (a[2] * a[2]));
        let resid = |r: &V3, d1: f64| -> Vector4<f64> {
            let n = grad(r);
            Vector4::new(vs.dot(r) + vs4, self.level(r), n.dot(r) + d1, n.dot(p) + d1)
        };
        let ssq_of = |e: &Vector4<f64>| e[0] * e[0] + e[1] * e[1] + e[2] * e[2] + e[3] * e[3];
        let mut d1 = -grad(r).dot(r);
        let mut ee = resid(r, d1);
        let mut ssqo = ssq_of(&ee);
        let mut ssq = ssqo;
        let mut alpha = 0.01;
        let mut nit = 0;
        while ssq > TANGENT_TOLERANCE && nit < 50 {
            nit += 1;
            let mut jac = Matrix4::<f64>::zeros();
            for i in 0..3 {
                let a2 = a[i] * a[i];
                jac[(i, 0)] = vs[i];
                jac[(i, 1)] = 2.0 * r[i] / a2;
                jac[(i, 2)] = 2.0 * (2.0 * r[i]) / a2;
                jac[(i, 3)] = 2.0 * p[i] / a2;
            }
            jac[(3, 2)] = 1.0;
            jac[(3, 3)] = 1.0;
            let pr = normalize_or_zero(&(p - *r));
            let pm = normalize_or_zero(p);
            let pcos = pr.dot(&pm);
            let dd = if pcos > 0.1 { 1.0 - pcos.powf(100.0) } else { 1.0 };
            let mut v = Vector4::<f64>::zeros();
            for i in 0..4 {
                for j in 0..4 {
                    v[i] -= jac[(i, j)] * ee[j];
                }
            }
            let mut jj = Matrix4::<f64>::zeros();
            for i in 0..4 {
                for j in 0..4 {
                    for k in 0..4 {
                        jj[(i, j)] += jac[(i, k)] * jac[(j, k)];
                    }
                }
            }
            let diag = Vector4::new(jj[(0, 0)], jj[(1, 1)], jj[(2, 2)], jj[(3, 3)]);
            let mut vt = Vector4::<f64>::zeros();
            let mut nit2 = 0;
            while ssq >= ssqo && nit2 < 1000 {
                for i in 0..4 {
                    jj[(i, i)] = diag[i] * (1.0 + alpha);
                }
                // A singular system gives no step (OpenSim's inverse would give NaN or inf;
                // then its residual is NaN and both its loops stop the same way).
                let inv = jj.try_inverse().unwrap_or_else(|| Matrix4::from_element(f64::NAN));
                for i in 0..4 {
                    vt[i] = 0.0;
                    for j in 0..4 {
                        vt[i] += dd * inv[(i, j)] * v[j] / 16.0;
                    }
                }
                *r += vt.xyz();
                d1 += vt[3];
                ee = resid(r, d1);
                ssqo = ssq;
                ssq = ssq_of(&ee);
                alpha *= 4.0;
                nit2 += 1;
            }
            alpha /= 8.0;
            let mut fakt = 0.5;
            nit2 = 0;
            while ssq <= ssqo && nit2 < 1000 {
                fakt *= 2.0;
                *r += vt.xyz() * fakt;
                d1 += vt[3] * fakt;
                ee = resid(r, d1);
                ssqo = ssq;
                ssq = ssq_of(&ee);
                nit2 += 1;
            }
            *r -= vt.xyz() * fakt;
            d1 -= vt[3] * fakt;
            ee = resid(r, d1);
            ssq = ssq_of(&ee);
            ssqo = ssq;
        }
    }

    /// Surface length from `r1` to `r2` in the plane `(vs, vs4)`: OpenSim's polyline; returns
    /// (length, first interior vertex, last interior vertex) (`None` when it has none).
    fn surface_length(&self, r1: &V3, r2: &V3, vs: &V3, vs4: f64, far_side: bool, factor: f64) -> (f64, Option<(V3, V3)>) {
        let len = (r1 - r2).norm() / factor;
        if len < 0.001 {
            return (len * factor, None);
        }
        let segments = ((len / 0.001) as usize).min(499);
        let mut imax = 0;
        for i in 1..3 {
            if vs[i].abs() > vs[imax].abs() {
                imax = i;
            }
        }
        let mut u = V3::zeros();
        u[imax] = 1.0;
        let mu = (-vs.dot(&V3::zeros()) - vs4) / vs.dot(&u);
        let a0 = u * mu;
        let ar1 = normalize_or_zero(&(r1 - a0));
        let ar2 = normalize_or_zero(&(r2 - a0));
        let phi0 = ar1.dot(&ar2).acos();
        let dphi = if far_side {
            -(2.0 * std::f64::consts::PI - phi0) / segments as f64
        } else {
            phi0 / segments as f64
        };
        let vsz = normalize_or_zero(&ar1.cross(&ar2));
        let vsy = vsz.cross(&ar1);
        let f2 = a0.component_div(&self.a);
        let mut prev = *r1;
        let mut length = 0.0;
        let (mut first, mut last) = (V3::zeros(), V3::zeros());
        for i in 0..segments - 1 {
            let phi = (i + 1) as f64 * dphi;
            let (s, c) = (phi.sin(), phi.cos());
            let r = ar1 * c + vsy * s;
            let f1 = r.component_div(&self.a);
            let aa = f1.dot(&f1);
            let bb = 2.0 * f1.dot(&f2);
            let cc = f2.dot(&f2) - 1.0;
            let mu3 = (-bb + (bb * bb - 4.0 * aa * cc).sqrt()) / (2.0 * aa);
            let pt = a0 + r * mu3;
            if i == 0 {
                first = pt;
            }
            last = pt;
            length += (pt - prev).norm();
            prev = pt;
        }
        length += (r2 - prev).norm();
        (length, (segments > 1).then_some((first, last)))
    }
}

/// (path end points in the wrap frame, semi-axes, quadrant, method) => (action, tangent points
/// and surface length), as OpenSim's `WrapEllipsoid::wrapLine`.
pub(crate) fn ellipsoid_wrap(
    p1: &V3,
    p2: &V3,
    dims: &V3,
    quadrant: Option<(usize, i32)>,
    method: WrapMethod,
) -> (WrapCode, Option<WrapHit>) {
    let factor = 3.0 / (dims[0] + dims[1] + dims[2]);
    let (p1, p2) = (p1 * factor, p2 * factor);
    let e = Ellipsoid { a: dims * factor, dims: *dims };
    let a = e.a;
    let (p1e, p2e) = (e.level(&p1), e.level(&p2));
    if p1e < -0.0001 || p2e < -0.0001 {
        return (WrapCode::Inside, None);
    }
    let p1p2 = p1 - p2;
    let p1m = normalize_or_zero(&p1);
    let p2m = normalize_or_zero(&p2);
    if (p1m.dot(&p2m) - 1.0).abs() < 0.0001 {
        return (WrapCode::NoWrap, None);
    }
    let f1 = p1p2.component_div(&a);
    let f2 = p2.component_div(&a);
    let aa = f1.dot(&f1);
    let bb = 2.0 * f1.dot(&f2);
    let cc = f2.dot(&f2) - 1.0;
    let disc = bb * bb - 4.0 * aa * cc;
    if disc < 0.0 {
        return (WrapCode::NoWrap, None);
    }
    let l1 = (-bb + disc.sqrt()) / (2.0 * aa);
    let l2 = (-bb - disc.sqrt()) / (2.0 * aa);
    let between = |l: f64| 0.0 < l && l < 1.0;
    if !(between(l1) && between(l2)) {
        return (WrapCode::NoWrap, None);
    }
    // Where the line enters and leaves the ellipsoid.
    let x1 = p2 + p1p2 * l1;
    let x2 = p2 + p1p2 * l2;
    let chord = x2 - x1;

    // The wrapping plane's surface point c1 (and the chord point sv it comes from).
    let mut mu = normalize_or_zero(&p1p2);
    let mut t = V3::zeros();
    let mut t_sv = [V3::zeros(); 3];
    let mut t_c1 = [V3::zeros(); 3];
    for i in 0..3 {
        mu[i] = mu[i].abs();
        t[i] = -x1[i] / chord[i];
        t_sv[i] = x1 + chord * t[i];
        let sv = t_sv[i];
        e.closest(&sv, Some(i), &mut t_c1[i]);
    }
    let mut best = 0;
    for i in 1..3 {
        if mu[i] > mu[best] {
            best = i;
        }
    }
    let mut c1 = V3::zeros();
    let mut fan_weight = f64::NEG_INFINITY;
    match method {
        WrapMethod::Hybrid | WrapMethod::Axial => {
            if method == WrapMethod::Hybrid && mu[best] > MU_BLEND_MIN {
                // Fade the axial solution out when its chord point nears the chord's ends.
                let tb = t[best];
                let s = if !(0.0..=1.0).contains(&tb) {
                    0.0
                } else if tb < SV_BOUNDARY_BLEND {
                    tb / SV_BOUNDARY_BLEND
                } else if tb > 1.0 - SV_BOUNDARY_BLEND {
                    (1.0 - tb) / SV_BOUNDARY_BLEND
                } else {
                    1.0
                };
                if s < 1.0 {
                    mu[best] = MU_BLEND_MIN + s * (mu[best] - MU_BLEND_MIN);
                }
            }
            if method == WrapMethod::Axial || mu[best] > MU_BLEND_MIN {
                c1 = t_c1[best];
            }
            if method == WrapMethod::Hybrid && mu[best] < MU_BLEND_MAX {
                let mid = x1 + chord * 0.5;
                let mut sum = V3::zeros();
                let mut near = t_c1[0];
                for i in 1..FAN_SAMPLES - 1 {
                    let tt = i as f64 / FAN_SAMPLES as f64;
                    let sv = x1 + chord * tt;
                    e.closest(&sv, None, &mut near);
                    sum += normalize_or_zero(&(near - sv));
                }
                let seed = mid + normalize_or_zero(&sum);
                if mu[best] <= MU_BLEND_MIN {
                    e.closest(&seed, None, &mut c1);
                    fan_weight = 1.0;
                } else {
                    let tt = (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
                    let omt = 1.0 - tt;
                    let mut fan_c1 = t_c1[1];
                    e.closest(&seed, None, &mut fan_c1);
                    let blend = c1 * tt + fan_c1 * omt;
                    e.closest(&blend, None, &mut c1);
                    fan_weight = omt;
                }
            }
        }
        WrapMethod::Midpoint => {
            let sv = x1 + (x2 - x1) * 0.5;
            e.closest(&sv, None, &mut c1);
        }
    }
    let from_c1 = method != WrapMethod::Axial || (t[best] > 0.0 && t[best] < 1.0);
    let (mut r1, mut r2) = if from_c1 { (c1, c1) } else { (x1, x2) };
    if let Some((ax, sg)) = quadrant {
        if dsign(c1[ax]) != sg {
            let orig = c1;
            c1[ax] = -c1[ax];
            r1 = c1;
            r2 = c1;
            // OpenSim's "fan weight unset" test compares −∞ with −∞ by difference (NaN): never
            // true, so an unset weight stays −∞ and no bisection follows.
            if ((fan_weight - f64::NEG_INFINITY).abs()) <= ROUNDOFF {
                fan_weight = 1.0 - (mu[best] - MU_BLEND_MIN) / (MU_BLEND_MAX - MU_BLEND_MIN);
            }
            fan_weight = fan_weight.min(1.0);
            if fan_weight > 0.0 {
                let bisection = (orig[ax] + c1[ax]) / 2.0;
                c1[ax] += fan_weight * (bisection - c1[ax]);
                let tc1 = c1;
                e.closest(&tc1, None, &mut c1);
            }
        }
    }
    let vs = normalize_or_zero(&p1p2.cross(&(p1 - c1)));
    let vs4 = -vs.dot(&c1);
    e.tangent_point(p1e, &mut r1, &p1, &vs, vs4);
    e.tangent_point(p2e, &mut r2, &p2, &vs, vs4);
    let (mut length, ends) = e.surface_length(&r1, &r2, &vs, vs4, false, factor);
    if let (Some(_), Some((w1, w2))) = (quadrant, ends) {
        let r1p1 = normalize_or_zero(&(p1 - r1));
        let r1w1 = normalize_or_zero(&(w1 - r1));
        let r2p2 = normalize_or_zero(&(p2 - r2));
        let r2w2 = normalize_or_zero(&(w2 - r2));
        if r1p1.dot(&r1w1) > 0.0 || r2p2.dot(&r2w2) > 0.0 {
            length = e.surface_length(&r1, &r2, &vs, vs4, true, factor).0;
        }
    }
    (
        WrapCode::Mandatory,
        Some(WrapHit { r1: r1 / factor, r2: r2 / factor, length: length / factor }),
    )
}
