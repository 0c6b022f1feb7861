//! Muscle-path wrapping over wrap objects, as OpenSim 4.6 computes it.
//!
//! # What is modelled
//! * `WrapCylinder` (any `quadrant`, `active`): OpenSim's tangent-point construction
//!   (`WrapCylinder::wrapLine`): the tangent lines from each path point to the cylinder's
//!   cross-section, the choice of tangent pair (nearest radial directions, or by quadrant side),
//!   the axial slide of the tangent points onto the plane through both path points and the
//!   cylinder's apex line, and the helical arc between them, whose length is
//!   `√((Rθ)² + Δz²)`. When the path has more than one `PathWrap`, OpenSim also slides each tangent
//!   point along the cylinder (up to 100 times) until the straight segment meets the helix within
//!   0.1°, sampling the helix every 0.002 m; that is reproduced, as is the outer iteration of
//!   `GeometryPath::applyWrapObjects` (each wrap object in turn, up to 8 passes until the length
//!   changes by less than 0.5 mm, the swap of the first two objects when the first misses and the
//!   second has a point inside).
//! * `PathWrap` `range` (1-based first and last path point considered, −1 for the ends) and the
//!   choice among the segments in range of the one whose length grows least (a segment that
//!   crosses the object is taken at once).
//! * The straight line that misses an unconstrained cylinder, an end point inside the cylinder's
//!   radius, and tangent points both beyond the cylinder's length: no wrap.
//!
//! * `WrapSphere` (any `quadrant`, `active`): OpenSim's `WrapSphere::wrapLine`, two of its
//!   quirks included: a far-side wrap has a *negative* arc length `−R(2π − θ)`; and when the
//!   segment is in line with the centre (within 1e-5) OpenSim reuses the previous frame's tangent
//!   points, which this crate (no memory between frames) reports as no wrap.
//!
//! * `WrapEllipsoid` (any `quadrant`, `active`, `method` hybrid / midpoint / axial): OpenSim's
//!   `WrapEllipsoid::wrapLine`, see [`crate::wrap_ellipsoid`].
//!
//! `WrapTorus` (and any other wrap object) is read but refused by name when a muscle path uses
//! it ([`crate::PathGeometry::update`] errors, the message says "not supported"): this crate
//! does not reproduce it. The `method` of a `PathWrap` only concerns ellipsoids in OpenSim.
//!
//! # Length and moment arm
//! The path is the active points with each wrap's two tangent points inserted (fixed, while the
//! pose is held, on the wrap object's body). Its length is the straight segments plus each
//! wrap's helix length. The moment arm is OpenSim's (`MomentArmSolver`): the generalized force of
//! a unit tension applied at the path points, the segment along a wrap's surface excluded (both
//! of its ends are on the same body).

use crate::error::{OsimError, Result};
use crate::model::{body_fixed_xyz, Transform};
use nalgebra::{Rotation3, Unit, Vector3};
use roxmltree::Node;

type V3 = Vector3<f64>;

/// Shape of a wrap object (dimensions in m).
#[derive(Debug, Clone, PartialEq)]
pub enum WrapShape {
    /// `WrapCylinder`: axis z of the wrap frame, centred on its origin.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// `WrapSphere`, centred on the wrap frame's origin.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// `WrapEllipsoid`, centred on the wrap frame's origin (see [`crate::wrap_ellipsoid`]).
    Ellipsoid {
        /// Semi-axes along the wrap frame's x, y, z, m.
        dims: [f64; 3],
    },
    /// A wrap object this crate reads but does not compute (`WrapTorus`, …):
    /// a path using it is refused.
    Unsupported {
        /// Element tag.
        kind: String,
    },
}

/// A wrap object attached to a body (OpenSim `WrapObject`).
#[derive(Debug, Clone, PartialEq)]
pub struct WrapObject {
    /// Name.
    pub name: String,
    /// 1-based XML line.
    pub line: u32,
    /// Body index.
    pub body: usize,
    /// The wrap frame in the body frame (`xyz_body_rotation`, `translation`).
    pub pose: Transform,
    /// `active`.
    pub active: bool,
    /// `quadrant`: `None` for "all", else `(axis 0..3, sign ±1)`.
    pub quadrant: Option<(usize, i32)>,
    /// Shape.
    pub shape: WrapShape,
}

/// `PathWrap` method (used by OpenSim only for ellipsoids).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WrapMethod {
    /// `hybrid` (default).
    Hybrid,
    /// `midpoint`.
    Midpoint,
    /// `axial`.
    Axial,
}

/// A muscle path's use of a wrap object (OpenSim `PathWrap`).
#[derive(Debug, Clone, PartialEq)]
pub struct PathWrap {
    /// Index into [`crate::OsimModel::wrap_objects`].
    pub wrap_object: usize,
    /// `range`: 1-based first and last path point considered (values < 1: the ends).
    pub range: [i32; 2],
    /// `method`.
    pub method: WrapMethod,
}

fn ch<'a, 'i>(n: Node<'a, 'i>, tag: &str) -> Option<Node<'a, 'i>> {
    n.children().find(|c| c.is_element() && c.tag_name().name() == tag)
}

fn txt<'a>(n: Node<'a, '_>) -> &'a str {
    n.text().unwrap_or("").trim()
}

/// Reads the `WrapObjectSet` of a body (or ground) element `n` into `out`.
pub(crate) fn parse_wrap_objects(
    n: Node,
    body: usize,
    file: &str,
    line_of: &dyn Fn(Node) -> u32,
    out: &mut Vec<WrapObject>,
) -> Result<()> {
    let Some(objs) = ch(n, "WrapObjectSet").and_then(|w| ch(w, "objects")) else {
        return Ok(());
    };
    for w in objs.children().filter(|c| c.is_element()) {
        let tag = w.tag_name().name();
        let name = w.attribute("name").unwrap_or("").to_string();
        let invalid = |at: Node, msg: String| OsimError::Invalid {
            file: file.into(),
            line: line_of(at),
            element: at.tag_name().name().into(),
            name: name.clone(),
            message: msg,
        };
        let numbers = |tag: &str, count: usize, default: &[f64]| -> Result<Vec<f64>> {
            match ch(w, tag) {
                None => Ok(default.to_vec()),
                Some(c) => {
                    let v: Vec<f64> = txt(c)
                        .split_whitespace()
                        .map(|t| t.parse::<f64>().map_err(|_| invalid(c, format!("<{tag}> '{t}' is not a number"))))
                        .collect::<Result<_>>()?;
                    if v.len() != count || v.iter().any(|x| !x.is_finite()) {
                        return Err(invalid(c, format!("<{tag}>: expected {count} finite numbers, found {:?}", v)));
                    }
                    Ok(v)
                }
            }
        };
        let rot = numbers("xyz_body_rotation", 3, &[0.0; 3])?;
        let tr = numbers("translation", 3, &[0.0; 3])?;
        let active = match ch(w, "active").map(txt) {
            None | Some("true") | Some("1") => true,
            Some("false") | Some("0") => false,
            Some(o) => return Err(invalid(w, format!("<active> '{o}': expected true or false"))),
        };
        let quadrant = match ch(w, "quadrant").map(txt).unwrap_or("all") {
            "all" | "ALL" | "All" | "Unassigned" | "" => None,
            "-x" | "-X" => Some((0, -1)),
            "x" | "+x" | "X" | "+X" => Some((0, 1)),
            "-y" | "-Y" => Some((1, -1)),
            "y" | "+y" | "Y" | "+Y" => Some((1, 1)),
            "-z" | "-Z" => Some((2, -1)),
            "z" | "+z" | "Z" | "+Z" => Some((2, 1)),
            o => {
                return Err(invalid(
                    w,
                    format!("<quadrant> '{o}': expected all, x, +x, -x, y, +y, -y, z, +z or -z"),
                ))
            }
        };
        let shape = match tag {
            "WrapCylinder" => {
                let radius = numbers("radius", 1, &[1.0])?[0];
                let length = numbers("length", 1, &[1.0])?[0];
                if radius < 0.0 || length < 0.0 {
                    return Err(invalid(w, format!("radius {radius} and length {length} must be >= 0")));
                }
                WrapShape::Cylinder { radius, length }
            }
            "WrapSphere" => {
                let radius = numbers("radius", 1, &[1.0])?[0];
                if radius <= 0.0 {
                    return Err(invalid(w, format!("radius {radius} must be > 0")));
                }
                WrapShape::Sphere { radius }
            }
            "WrapEllipsoid" => {
                let d = numbers("dimensions", 3, &[1.0, 1.0, 1.0])?;
                if d.iter().any(|&x| x <= 0.0) {
                    return Err(invalid(w, format!("dimensions {d:?} must all be > 0")));
                }
                WrapShape::Ellipsoid { dims: [d[0], d[1], d[2]] }
            }
            other => WrapShape::Unsupported { kind: other.to_string() },
        };
        out.push(WrapObject {
            name,
            line: line_of(w),
            body,
            pose: Transform {
                r: body_fixed_xyz(rot[0], rot[1], rot[2]),
                p: V3::new(tr[0], tr[1], tr[2]),
            },
            active,
            quadrant,
            shape,
        });
    }
    Ok(())
}

/// Reads the `PathWrapSet` of a `GeometryPath` element, resolving wrap objects by name.
pub(crate) fn parse_path_wraps(
    gp: Node,
    objects: &[WrapObject],
    file: &str,
    line_of: &dyn Fn(Node) -> u32,
    muscle: &str,
) -> Result<Vec<PathWrap>> {
    let mut out = Vec::new();
    let Some(ws) = ch(gp, "PathWrapSet").and_then(|x| ch(x, "objects")) else {
        return Ok(out);
    };
    for w in ws.children().filter(|c| c.is_element()) {
        let invalid = |at: Node, msg: String| OsimError::Invalid {
            file: file.into(),
            line: line_of(at),
            element: at.tag_name().name().into(),
            name: w.attribute("name").unwrap_or("").into(),
            message: format!("path wrap of muscle '{muscle}': {msg}"),
        };
        if w.tag_name().name() != "PathWrap" {
            return Err(invalid(w, "expected <PathWrap>".into()));
        }
        let on = ch(w, "wrap_object").map(txt).unwrap_or("");
        let wrap_object = objects
            .iter()
            .position(|o| o.name == on)
            .ok_or_else(|| invalid(w, format!("wrap object '{on}' is not in any body's WrapObjectSet")))?;
        let method = match ch(w, "method").map(txt).unwrap_or("hybrid") {
            "hybrid" | "Hybrid" | "HYBRID" | "Unassigned" | "" => WrapMethod::Hybrid,
            "midpoint" | "Midpoint" | "MIDPOINT" => WrapMethod::Midpoint,
            "axial" | "Axial" | "AXIAL" => WrapMethod::Axial,
            o => return Err(invalid(w, format!("<method> '{o}': expected hybrid, midpoint or axial"))),
        };
        let range = match ch(w, "range") {
            None => [-1, -1],
            Some(r) => {
                let v: Vec<i32> = txt(r).split_whitespace().filter_map(|t| t.parse().ok()).collect();
                if v.len() != 2 || txt(r).split_whitespace().count() != 2 {
                    return Err(invalid(r, format!("<range> '{}': expected two integers", txt(r))));
                }
                [v[0], v[1]]
            }
        };
        out.push(PathWrap { wrap_object, range, method });
    }
    Ok(out)
}

/// Outcome of one segment against one wrap object (OpenSim's `WrapAction`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum WrapCode {
    /// The segment does not wrap.
    NoWrap,
    /// An end point is inside the object.
    Inside,
    /// Wrapped (other segments may wrap with less length change).
    Wrapped,
    /// The straight segment crosses the object: this segment must wrap.
    Mandatory,
}

/// Tangent points (wrap frame) and surface length of a wrap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WrapHit {
    pub r1: V3,
    pub r2: V3,
    pub length: f64,
}

const EPS: f64 = f64::EPSILON;
const ROUNDOFF: f64 = 2e-13;
const LINE_EPS: f64 = 1e-5;
const TANGENCY_THRESHOLD: f64 = 0.1 * std::f64::consts::PI / 180.0;
const MAX_ADJUST: usize = 100;

fn unit_or_zero(v: &V3) -> (V3, f64) {
    let m = v.norm();
    if m >= EPS {
        (v / m, m)
    } else {
        (V3::zeros(), m)
    }
}

fn sign(x: f64) -> i32 {
    if x >= 0.0 {
        1
    } else {
        -1
    }
}

/// Closest point to `pt` on the line through `a` with direction `dir` (normalised here).
fn closest_on_line(pt: &V3, a: &V3, dir: &V3) -> V3 {
    let (v1, mag) = unit_or_zero(&(pt - a));
    let (v2, _) = unit_or_zero(dir);
    a + v2 * (v1.dot(&v2) * mag)
}

/// Closest points of the lines p1–p2 and p3–p4: `(on first, s, on second, t)` with `s`, `t`
/// the fractions along each; `None` when parallel.
fn intersect_lines(p1: &V3, p2: &V3, p3: &V3, p4: &V3) -> Option<(V3, f64, V3, f64)> {
    let (v1, m1) = unit_or_zero(&(p2 - p1));
    let (v2, m2) = unit_or_zero(&(p4 - p3));
    let c = v1.cross(&v2);
    let denom = c.norm_squared();
    if denom.abs() <= ROUNDOFF {
        return None;
    }
    let d = p3 - p1;
    let det = |r1: &V3| nalgebra::Matrix3::from_rows(&[d.transpose(), r1.transpose(), c.transpose()]).determinant();
    let t = det(&v1) / denom;
    let s = det(&v2) / denom;
    Some((p1 + v1 * s, s / m1, p3 + v2 * t, t / m2))
}

/// Intersection of segment pt1–pt2 with the plane `n·x + d = 0` (within a small tolerance).
fn intersect_seg_plane(pt1: &V3, pt2: &V3, n: &V3, d: f64) -> Option<V3> {
    let v = pt2 - pt1;
    let dp = v.dot(n);
    if dp.abs() < LINE_EPS {
        return None;
    }
    let t = (-d - n.dot(pt1)) / dp;
    if !(-LINE_EPS..=1.0 + LINE_EPS).contains(&t) {
        return None;
    }
    Some(pt1 + v * t)
}

fn dist2_to_z_axis(p: &V3) -> f64 {
    p.x * p.x + p.y * p.y
}

/// (path end points in the wrap frame, cylinder, quadrant, whether the path has one wrap)
/// => (action, tangent points and helix length). OpenSim's `WrapCylinder::wrapLine` and
/// `_make_spiral_path`; the cylinder's axis is z through the origin.
pub(crate) fn cylinder_wrap(
    p1: &V3,
    p2: &V3,
    radius: f64,
    length: f64,
    quadrant: Option<(usize, i32)>,
    single_wrap: bool,
) -> (WrapCode, Option<WrapHit>) {
    let dn = V3::z();
    let r2 = radius * radius;
    if dist2_to_z_axis(p1) < r2 || dist2_to_z_axis(p2) < r2 {
        return (WrapCode::Inside, None);
    }
    // Closest approach of the path line to the axis segment.
    let (near12, t12, near00) = match intersect_lines(p1, p2, &V3::new(0.0, 0.0, -0.5 * length), &V3::new(0.0, 0.0, 0.5 * length)) {
        Some((a, s, b, _)) => (a, s, b),
        None => (V3::repeat(f64::NAN), f64::NAN, V3::repeat(f64::NAN)),
    };
    let crosses = (near12 - near00).norm_squared() < r2 && t12 > 0.0 && t12 < 1.0;
    let mut code = WrapCode::Wrapped;
    if quadrant.is_none() {
        if crosses {
            code = WrapCode::Mandatory;
        } else {
            return (WrapCode::NoWrap, None);
        }
    }
    let p11 = V3::new(0.0, 0.0, p1.z);
    let p22 = V3::new(0.0, 0.0, p2.z);
    // Tangent lines from each point to the cross-section circle: two candidates each.
    let candidates = |p: &V3, pa: &V3| -> (V3, V3, f64) {
        let (vv, dist_p) = unit_or_zero(&(p - pa));
        let sin_t = radius / dist_p;
        let d = radius * sin_t;
        let pp = pa + vv * d;
        let h = (r2 - d * d).sqrt();
        let uu = dn.cross(&vv);
        (pp + uu * h, pp - uu * h, dist_p)
    };
    let (r1a, r1b, p11_dist) = candidates(p1, &p11);
    let (r2a, r2b, p22_dist) = candidates(p2, &p22);
    let (mut t1, mut t2);
    let far_side;
    let mut long_wrap = false;
    if let Some((ax, sg)) = quadrant {
        if sign(p1[ax]) == sg || sign(p2[ax]) == sg {
            if crosses {
                code = WrapCode::Mandatory;
            } else if sign(p1[ax]) != sign(p2[ax]) && sign(near12[ax]) != sg {
                code = WrapCode::Wrapped;
            } else {
                return (WrapCode::NoWrap, None);
            }
        }
        let (r1am, r1bm, r2am, r2bm) = (r1a - p11, r1b - p11, r2a - p22, r2b - p22);
        let alpha = (r1am.dot(&r2bm) / (r1am.norm() * r2bm.norm())).acos();
        let beta = (r1bm.dot(&r2am) / (r1bm.norm() * r2am.norm())).acos();
        let on = |v: &V3| sign(v[ax]) == sg;
        // (r1, r2, far side when alpha > beta)
        let pick_ba = (r1b, r2a, false);
        let pick_ab = (r1a, r2b, true);
        let choice = match (on(&r1a), on(&r1b)) {
            (true, true) => {
                if on(&r2a) {
                    pick_ba
                } else {
                    pick_ab
                }
            }
            (true, false) => pick_ab,
            (false, true) => pick_ba,
            (false, false) => {
                if on(&r2a) {
                    pick_ba
                } else if on(&r2b) {
                    pick_ab
                } else {
                    // No candidate on the active side: the pair by angle, always the far side.
                    if alpha > beta {
                        pick_ab
                    } else {
                        pick_ba
                    }
                }
            }
        };
        (t1, t2) = (choice.0, choice.1);
        far_side = if !(on(&r1a) || on(&r1b) || on(&r2a) || on(&r2b)) {
            true
        } else if choice.2 {
            // The a–b pair: far side when alpha > beta; the b–a pair: when alpha <= beta.
            alpha > beta
        } else {
            // As OpenSim's `if (alpha > beta) … else far`: true also when an angle is NaN.
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let far = !(alpha > beta);
            far
        };
        let sum_musc = (t1 - p1) + (t2 - p2);
        let sum_r = (t1 - p11) + (t2 - p22);
        long_wrap = sum_r.dot(&sum_musc) < 0.0;
    } else {
        let (a1, _) = unit_or_zero(&(r1a - p11));
        let (b1, _) = unit_or_zero(&(r1b - p11));
        let (a2, _) = unit_or_zero(&(r2a - p22));
        let (b2, _) = unit_or_zero(&(r2b - p22));
        let (d1, d2, d3, d4) = (a1.dot(&a2), a1.dot(&b2), b1.dot(&a2), b1.dot(&b2));
        far_side = false;
        (t1, t2) = if d1 > d2 && d1 > d3 && d1 > d4 {
            (r1a, r2a)
        } else if d2 > d3 && d2 > d4 {
            (r1a, r2b)
        } else if d3 > d4 {
            (r1b, r2a)
        } else {
            (r1b, r2b)
        };
    }
    // Apex line: the cylinder generator in the plane of the path and the axis point nearest
    // the path's "centre" (split in the ratio of the points' distances from the axis).
    let t = p11_dist / (p11_dist + p22_dist);
    let mpt = p1 + (p2 - p1) * t;
    let axispt = closest_on_line(&mpt, &V3::new(0.0, 0.0, -1.0), &dn);
    let (l1, _) = unit_or_zero(&(p1 - axispt));
    let (l2, _) = unit_or_zero(&(p2 - axispt));
    let pn = l1.cross(&l2).normalize();
    let (vert1, _) = unit_or_zero(&dn.cross(&pn));
    let (vert2, _) = unit_or_zero(&pn.cross(&dn));
    let apex1 = axispt + vert1 * radius;
    let apex2 = axispt + vert2 * radius;
    let first_nearer = (mpt - apex1).norm_squared() < (mpt - apex2).norm_squared();
    let apex = if far_side == first_nearer { apex2 } else { apex1 };
    // Slide the tangent points along their generators onto the plane (p1, p2, apex).
    let (uu, _) = unit_or_zero(&(p1 - apex));
    let (vv, _) = unit_or_zero(&(p2 - apex));
    let n = uu.cross(&vv).normalize();
    let d = -p1.dot(&n);
    // OpenSim measures the slide along the line through p11 with direction p22 (the z axis
    // whenever p22 is not the origin).
    if let Some(r1p) = intersect_seg_plane(&(t1 - dn * 10.0), &(t1 + dn * 10.0), &n, d) {
        let q = closest_on_line(&r1p, &p11, &p22);
        if (q - p22).norm_squared() < (p11 - p22).norm_squared() {
            t1 = r1p;
        }
    }
    if let Some(r2p) = intersect_seg_plane(&(t2 - dn * 10.0), &(t2 + dn * 10.0), &n, d) {
        let q = closest_on_line(&r2p, &p11, &p22);
        if (q - p11).norm_squared() < (p22 - p11).norm_squared() {
            t2 = r2p;
        }
    }
    let half = 0.5 * length;
    if (t1.z < -half || t1.z > half) && (t2.z < -half || t2.z > half) {
        return (WrapCode::NoWrap, None);
    }
    let len = spiral(p1, p2, long_wrap, radius, single_wrap, &mut t1, &mut t2);
    (code, Some(WrapHit { r1: t1, r2: t2, length: len }))
}

/// (path end points in the wrap frame, sphere radius, quadrant) => (action, tangent points and
/// arc length): OpenSim's `WrapSphere::wrapLine`. The tangent points lie in the plane of the two
/// points and the centre; unconstrained, the pair with the nearest directions from the centre
/// is taken (the short arc); with a quadrant, OpenSim's choice of side. As in OpenSim, a far-side
/// wrap has a *negative* arc length `−R(2π − θ)`. When the segment is (within 1e-5) in line with
/// the centre OpenSim reuses the previous frame's tangent points; this crate has no such memory
/// and reports no wrap there.
pub(crate) fn sphere_wrap(p1: &V3, p2: &V3, radius: f64, quadrant: Option<(usize, i32)>) -> (WrapCode, Option<WrapHit>) {
    let (d1, d2) = (p1.norm(), p2.norm());
    if d1 < radius || d2 < radius {
        return (WrapCode::Inside, None);
    }
    // Intersections of the line p2 + λ (p1 − p2) with the sphere: both strictly inside (0, 1).
    let ri = p1 - p2;
    let mp = -p2;
    let (a, b, c) = (ri.dot(&ri), -2.0 * mp.dot(&ri), mp.dot(&mp) - radius * radius);
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return (WrapCode::NoWrap, None);
    }
    let l1 = (-b + disc.sqrt()) / (2.0 * a);
    let l2 = (-b - disc.sqrt()) / (2.0 * a);
    if !(0.0 < l1 && l1 < 1.0 && 0.0 < l2 && l2 < 1.0) || l1 < l2 {
        return (WrapCode::NoWrap, None);
    }
    let (dir12, _) = unit_or_zero(&(p1 - p2));
    let (np2, _) = unit_or_zero(p2);
    let hp2 = dir12.cross(&np2);
    if hp2.norm() < 0.00001 {
        return (WrapCode::NoWrap, None);
    }
    let (n, _) = unit_or_zero(&hp2);
    // Tangent points from p at angle asin(R/|p|) either side of the direction to the centre, in
    // the plane with normal n.
    let tangents = |p: &V3, d: f64| -> (V3, V3) {
        let (y, _) = unit_or_zero(&(-p));
        let z = n.cross(&y);
        let a = (radius / d).asin();
        let len = d * a.cos();
        (p + (y * a.cos() - z * a.sin()) * len, p + (y * a.cos() + z * a.sin()) * len)
    };
    let (r1a, r1b) = tangents(p1, d1);
    let (r2a, r2b) = tangents(p2, d2);
    let (u1a, _) = unit_or_zero(&r1a);
    let (u1b, _) = unit_or_zero(&r1b);
    let (u2a, _) = unit_or_zero(&r2a);
    let (u2b, _) = unit_or_zero(&r2b);
    let (j1, j2, j3, j4) = (u1a.dot(&u2a), u1a.dot(&u2b), u1b.dot(&u2a), u1b.dot(&u2b));
    // The pair with the nearest directions from the centre.
    let (mut t1, mut t2) = if j1 > j2 && j1 > j3 && j1 > j4 {
        (r1a, r2a)
    } else if j2 > j3 && j2 > j4 {
        (r1a, r2b)
    } else if j3 > j4 {
        (r1b, r2a)
    } else {
        (r1b, r2b)
    };
    let mut code = WrapCode::Wrapped;
    let mut far = false;
    if let Some((ax, sg)) = quadrant {
        if sign(p1[ax]) == sg || sign(p2[ax]) == sg {
            // OpenSim measures the closest approach along the unit direction p2 → p1 from p1, in
            // metres, and compares it with (0, 1).
            let t = (-p1).dot(&dir12);
            let mm = p1 + dir12 * t;
            let tt = -t;
            if mm.norm_squared() < radius * radius && tt > 0.0 && tt < 1.0 {
                code = WrapCode::Mandatory;
            } else if !(sign(p1[ax]) != sign(p2[ax]) && sign(mm[ax]) != sg) {
                return (WrapCode::NoWrap, None);
            }
        }
        if sign(p1[ax]) != sg || sign(p2[ax]) != sg {
            let mut wrapaxis = V3::zeros();
            wrapaxis[ax] = sg as f64;
            let (sum, _) = unit_or_zero(&(-p1 - p2));
            // Each tangent point facing the path's side of the centre; the others kept.
            let (o1, o2);
            (t1, o1) = if u1a.dot(&sum) > u1b.dot(&sum) { (r1a, r1b) } else { (r1b, r1a) };
            (t2, o2) = if u2a.dot(&sum) > u2b.dot(&sum) { (r2a, r2b) } else { (r2b, r2a) };
            let (sum, _) = unit_or_zero(&((t1 - p1) + (t2 - p2)));
            if sum.dot(&wrapaxis) < 0.0 {
                (t1, t2) = (o1, o2);
            }
            let sum_musc = (t1 - p1) + (t2 - p2);
            let sum_r = t1 + t2;
            far = sum_r.dot(&sum_musc) < 0.0;
        }
    }
    let (n1, _) = unit_or_zero(&t1);
    let (n2, _) = unit_or_zero(&t2);
    let mut angle = n1.dot(&n2).acos();
    if far {
        angle = -(2.0 * std::f64::consts::PI - angle);
    }
    (code, Some(WrapHit { r1: t1, r2: t2, length: radius * angle }))
}

/// Helix from `r1` to `r2` (OpenSim's `_make_spiral_path`): returns its length; with more
/// than one wrap on the path, first slides the tangent points until tangency within 0.1°.
fn spiral(p1: &V3, p2: &V3, far: bool, radius: f64, single: bool, r1: &mut V3, r2: &mut V3) -> f64 {
    let dn = V3::z();
    let axis = Unit::new_unchecked(dn);
    let sense = if far { -1.0 } else { 1.0 };
    let mut iterations = 0;
    loop {
        let axial = r2.z - r1.z;
        let uu = V3::new(r1.x, r1.y, 0.0);
        let vv = V3::new(r2.x, r2.y, 0.0);
        let mut theta = uu.cross(&vv).dot(&dn).atan2(uu.dot(&vv));
        if far {
            theta = 2.0 * std::f64::consts::PI - theta;
        }
        let x = radius * theta;
        let len = (x * x + axial * axial).sqrt();
        if single {
            return len;
        }
        let n = ((len / 0.002) as i64).max(1);
        if n < 2 || iterations >= MAX_ADJUST {
            return len;
        }
        let at = |t: f64, r1: &V3| Rotation3::from_axis_angle(&axis, sense * t * theta) * r1 + dn * (t * axial);
        let t = 1.0 / n as f64;
        let w1 = at(t, r1);
        let a1 = adjust_tangent_point(p1, &dn, r1, &w1);
        // OpenSim samples the helix near r2 from the r1 just adjusted (angle and rise unchanged).
        let w2 = at(1.0 - t, r1);
        let a2 = adjust_tangent_point(p2, &dn, r2, &w2);
        if !(a1 || a2) {
            return len;
        }
        iterations += 1;
    }
}

/// Slides tangent point `r` along the cylinder generator when the line from `pt` to it and
/// the helix towards `w` differ in angle to the axis by more than the threshold.
fn adjust_tangent_point(pt: &V3, dn: &V3, r: &mut V3, w: &V3) -> bool {
    let (pr, _) = unit_or_zero(&(*r - pt));
    let (rw, _) = unit_or_zero(&(w - *r));
    let alpha = pr.dot(dn).acos();
    let omega = rw.dot(dn).acos();
    if (alpha - omega).abs() > TANGENCY_THRESHOLD {
        let pa = closest_on_line(pt, r, dn);
        let wa = closest_on_line(w, r, dn);
        if let Some((_, _, on2, _)) = intersect_lines(pt, w, &pa, &wa) {
            *r += (on2 - *r) * 1.5;
        }
        return true;
    }
    false
}

/// One point of a muscle's current path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PathEntry {
    /// Position in ground, m.
    pub pos: V3,
    /// Position in ground as OpenSim's path sees it (see [`apply_wraps`]), m.
    pub gpos: V3,
    /// Body the point is fixed to.
    pub body: usize,
    /// What it is.
    pub kind: EntryKind,
}

/// Kind of a current-path point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum EntryKind {
    /// Path point `i` of the muscle's `GeometryPath`.
    Point(usize),
    /// First tangent point of the muscle's path wrap `w`.
    Wrap1(usize),
    /// Second tangent point of path wrap `w`, with the surface length from `Wrap1`.
    Wrap2(usize, f64),
}

impl EntryKind {
    fn wrap(&self) -> Option<usize> {
        match self {
            EntryKind::Point(_) => None,
            EntryKind::Wrap1(w) | EntryKind::Wrap2(w, _) => Some(*w),
        }
    }
}

/// Length of a current path (straight segments between the `gpos`, surface length between a
/// wrap's points).
pub(crate) fn path_length(path: &[PathEntry]) -> f64 {
    let mut len = 0.0;
    for k in 1..path.len() {
        len += match (path[k - 1].kind, path[k].kind) {
            (EntryKind::Wrap1(a), EntryKind::Wrap2(b, l)) if a == b => l,
            _ => (path[k].gpos - path[k - 1].gpos).norm(),
        };
    }
    len
}

/// OpenSim's ground position of entry `k`: a path point's own; a tangent point's as first
/// asked for during this pose (OpenSim caches a point's ground location at the position stage
/// and moving a tangent point does not refresh that cache; `frozen[w]` holds wrap `w`'s two).
fn ground(path: &mut [PathEntry], k: usize, frozen: &mut [[Option<V3>; 2]]) -> V3 {
    let e = &mut path[k];
    let slot = match e.kind {
        EntryKind::Point(_) => return e.pos,
        EntryKind::Wrap1(w) => &mut frozen[w][0],
        EntryKind::Wrap2(w, _) => &mut frozen[w][1],
    };
    let g = *slot.get_or_insert(e.pos);
    e.gpos = g;
    g
}

/// Whether the segment from entry `k` to `k + 1` lies on a wrap surface.
pub(crate) fn on_surface(path: &[PathEntry], k: usize) -> bool {
    matches!((path[k].kind, path[k + 1].kind), (EntryKind::Wrap1(a), EntryKind::Wrap2(b, _)) if a == b)
}

/// Body states needed by [`apply_wraps`]: orientation and origin of each body in ground.
pub(crate) trait BodyPoses {
    fn pose(&self, body: usize) -> (nalgebra::Matrix3<f64>, V3);
}

fn to_wrap_frame<B: BodyPoses>(bp: &B, wo: &WrapObject, x: &V3) -> V3 {
    let (r, p) = bp.pose(wo.body);
    let xb = r.transpose() * (x - p);
    wo.pose.r.transpose() * (xb - wo.pose.p)
}

fn from_wrap_frame<B: BodyPoses>(bp: &B, wo: &WrapObject, x: &V3) -> V3 {
    let (r, p) = bp.pose(wo.body);
    p + r * wo.pose.apply(x)
}

/// (current path of active points, the muscle's path wraps, number of path points, body poses)
/// => the path with each wrap's tangent points inserted (OpenSim's
/// `GeometryPath::applyWrapObjects`). `path` must have capacity for two more points per wrap.
/// Errors if a wrap object's shape is not computed by this crate.
pub(crate) fn apply_wraps<B: BodyPoses>(
    path: &mut Vec<PathEntry>,
    frozen: &mut Vec<[Option<V3>; 2]>,
    wraps: &[PathWrap],
    objects: &[WrapObject],
    n_points: usize,
    bp: &B,
    muscle: &str,
) -> Result<()> {
    let nw = wraps.len();
    if nw == 0 {
        return Ok(());
    }
    for w in wraps {
        let wo = &objects[w.wrap_object];
        if let WrapShape::Unsupported { kind } = &wo.shape {
            if wo.active {
                return Err(OsimError::Data {
                    source_name: format!("muscle '{muscle}'"),
                    message: format!(
                        "its path wraps over <{kind}> '{}' (line {}), which is not supported: only WrapCylinder, \
                         WrapSphere and WrapEllipsoid are computed (as OpenSim 4.6 does): its length and moment arms would be wrong",
                        wo.name, wo.line
                    ),
                });
            }
        }
    }
    frozen.clear();
    frozen.resize(nw, [None, None]);
    let single = nw == 1;
    let max_iter = if nw < 2 { 1 } else { 8 };
    let mut last_length = f64::INFINITY;
    let mut order = [0usize, 1];
    let mut result0 = WrapCode::NoWrap;
    let mut result1 = WrapCode::NoWrap;
    for kk in 0..max_iter {
        for i in 0..nw {
            let wi = order.get(i).copied().unwrap_or(i);
            let w = &wraps[wi];
            let wo = &objects[w.wrap_object];
            let mut res = WrapCode::NoWrap;
            remove_wrap(path, wi);
            if wo.active {
                let ws = if w.range[0] < 1 { 0 } else { (w.range[0] - 1) as usize };
                let we = if w.range[1] < 1 { n_points - 1 } else { ((w.range[1] - 1) as usize).min(n_points - 1) };
                let find = |i: usize| path.iter().position(|e| e.kind == EntryKind::Point(i));
                let first = (ws..=we).find_map(find);
                let last = (ws..=we).rev().find_map(find);
                let (Some(start), Some(end)) = (first, last) else {
                    return Ok(());
                };
                let mut best: Option<(usize, WrapHit)> = None;
                let mut min_change = f64::INFINITY;
                for pt1 in start..end {
                    let pt2 = pt1 + 1;
                    let (k1, k2) = (path[pt1].kind.wrap(), path[pt2].kind.wrap());
                    if k1.is_some() && k2.is_some() && k1 == k2 {
                        continue;
                    }
                    let a = to_wrap_frame(bp, wo, &path[pt1].pos);
                    let b = to_wrap_frame(bp, wo, &path[pt2].pos);
                    let (code, hit) = match wo.shape {
                        WrapShape::Cylinder { radius, length } => cylinder_wrap(&a, &b, radius, length, wo.quadrant, single),
                        WrapShape::Sphere { radius } => sphere_wrap(&a, &b, radius, wo.quadrant),
                        WrapShape::Ellipsoid { dims } => {
                            crate::wrap_ellipsoid::ellipsoid_wrap(&a, &b, &V3::from(dims), wo.quadrant, w.method)
                        }
                        WrapShape::Unsupported { .. } => unreachable!("unsupported shapes refused above"),
                    };
                    res = code;
                    match (code, hit) {
                        (WrapCode::Mandatory, Some(h)) => {
                            best = Some((pt2, h));
                            break;
                        }
                        (WrapCode::Wrapped, Some(h)) => {
                            // OpenSim's calcPathLengthChange, with its ground positions.
                            let g1 = ground(path, pt1, frozen);
                            let g2 = ground(path, pt2, frozen);
                            let t1 = from_wrap_frame(bp, wo, &h.r1);
                            let t2 = from_wrap_frame(bp, wo, &h.r2);
                            let change = (g1 - t1).norm() + h.length + (g2 - t2).norm() - (g1 - g2).norm();
                            if change < min_change {
                                min_change = change;
                                best = Some((pt2, h));
                            }
                        }
                        _ => {}
                    }
                }
                if let Some((at, h)) = best {
                    let wb = wo.body;
                    let (p1, p2) = (from_wrap_frame(bp, wo, &h.r1), from_wrap_frame(bp, wo, &h.r2));
                    path.insert(at, PathEntry { pos: p1, gpos: p1, body: wb, kind: EntryKind::Wrap1(wi) });
                    path.insert(at + 1, PathEntry { pos: p2, gpos: p2, body: wb, kind: EntryKind::Wrap2(wi, h.length) });
                }
            }
            if i == 0 {
                result0 = res;
            } else if i == 1 {
                result1 = res;
            }
        }
        for k in 0..path.len() {
            ground(path, k, frozen);
        }
        let length = path_length(path);
        if (length - last_length).abs() < 0.0005 {
            break;
        }
        last_length = length;
        if kk == 0 && nw > 1 && result0 == WrapCode::NoWrap && result1 == WrapCode::Inside {
            order = [1, 0];
            remove_wrap(path, 0);
        }
    }
    Ok(())
}

fn remove_wrap(path: &mut Vec<PathEntry>, w: usize) {
    if let Some(j) = path.iter().position(|e| e.kind == EntryKind::Wrap1(w)) {
        path.remove(j);
        path.remove(j);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact length of a path in the plane z = 0 wrapping a circle of radius `r` at the origin:
    /// the two tangents plus the arc, the arc going the way `via_positive_y` says.
    fn planar_exact(p1: &V3, p2: &V3, r: f64, via_positive_y: bool) -> f64 {
        let (d1, d2) = (p1.norm(), p2.norm());
        let (f1, f2) = (p1.y.atan2(p1.x), p2.y.atan2(p2.x));
        // Angle from p1's direction to p2's direction going counter-clockwise.
        let mut ccw = (f2 - f1).rem_euclid(2.0 * std::f64::consts::PI);
        // Counter-clockwise from p1 (at about 174°) to p2 (at about 8°) passes through −y.
        if via_positive_y {
            ccw = 2.0 * std::f64::consts::PI - ccw;
        }
        let theta = ccw - (r / d1).acos() - (r / d2).acos();
        (d1 * d1 - r * r).sqrt() + (d2 * d2 - r * r).sqrt() + r * theta
    }

    fn total(p1: &V3, p2: &V3, h: &WrapHit) -> f64 {
        (p1 - h.r1).norm() + h.length + (p2 - h.r2).norm()
    }

    #[test]
    fn planar_wrap_is_exact() {
        let (p1, p2) = (V3::new(-2.0, 0.2, 0.0), V3::new(2.0, 0.3, 0.0));
        let exact = planar_exact(&p1, &p2, 1.0, true);
        for single in [true, false] {
            let (code, hit) = cylinder_wrap(&p1, &p2, 1.0, 1.0, None, single);
            assert_eq!(code, WrapCode::Mandatory);
            let h = hit.unwrap();
            assert!((total(&p1, &p2, &h) - exact).abs() < 1e-12, "{} vs {exact}", total(&p1, &p2, &h));
            assert!((h.r1.norm() - 1.0).abs() < 1e-12 && h.r1.y > 0.0 && h.r2.y > 0.0);
            // Tangency: the straight segments are perpendicular to the radius at the tangent points.
            assert!((p1 - h.r1).dot(&h.r1).abs() < 1e-12 && (p2 - h.r2).dot(&h.r2).abs() < 1e-12);
        }
        // +y quadrant: the same wrap; −y quadrant: forced round the far (−y) side.
        let (code, hit) = cylinder_wrap(&p1, &p2, 1.0, 1.0, Some((1, 1)), true);
        assert_eq!(code, WrapCode::Mandatory);
        assert!((total(&p1, &p2, &hit.unwrap()) - exact).abs() < 1e-12);
        let (code, hit) = cylinder_wrap(&p1, &p2, 1.0, 1.0, Some((1, -1)), true);
        assert_eq!(code, WrapCode::Wrapped);
        let h = hit.unwrap();
        let far = planar_exact(&p1, &p2, 1.0, false);
        assert!((total(&p1, &p2, &h) - far).abs() < 1e-12, "{} vs {far}", total(&p1, &p2, &h));
        assert!(h.r1.y < 0.0 && h.r2.y < 0.0);
    }

    #[test]
    fn no_wrap_cases() {
        // The line misses the cylinder.
        let (code, hit) = cylinder_wrap(&V3::new(-2.0, 1.5, 0.0), &V3::new(2.0, 1.2, 0.0), 1.0, 1.0, None, true);
        assert_eq!((code, hit), (WrapCode::NoWrap, None));
        // An end point inside the radius.
        let (code, _) = cylinder_wrap(&V3::new(-0.5, 0.2, 0.0), &V3::new(2.0, 0.3, 0.0), 1.0, 1.0, None, true);
        assert_eq!(code, WrapCode::Inside);
        // Crossing the axis line beyond the cylinder's length.
        let (code, _) = cylinder_wrap(&V3::new(-2.0, 0.2, 3.0), &V3::new(2.0, 0.3, 3.0), 1.0, 1.0, None, true);
        assert_eq!(code, WrapCode::NoWrap);
        // A constrained cylinder with both points and the line on the inactive side.
        let (code, _) = cylinder_wrap(&V3::new(-2.0, 1.5, 0.0), &V3::new(2.0, 1.2, 0.0), 1.0, 1.0, Some((1, -1)), true);
        assert_eq!(code, WrapCode::Wrapped, "OpenSim wraps round the active side even then");
    }

    #[test]
    fn helical_wrap_is_a_helix_and_tangent() {
        // Symmetric points at ±z: the wrap is a helix of length √((Rθ)² + Δz²) between its
        // tangent points, on the cylinder.
        let (p1, p2) = (V3::new(-2.0, 0.2, -0.3), V3::new(2.0, 0.2, 0.3));
        for single in [true, false] {
            let h = cylinder_wrap(&p1, &p2, 1.0, 2.0, None, single).1.unwrap();
            let (u, v) = (V3::new(h.r1.x, h.r1.y, 0.0), V3::new(h.r2.x, h.r2.y, 0.0));
            assert!((u.norm() - 1.0).abs() < 1e-12 && (v.norm() - 1.0).abs() < 1e-12);
            let theta = u.angle(&v);
            let helix = (theta * theta + (h.r2.z - h.r1.z).powi(2)).sqrt();
            assert!((h.length - helix).abs() < 1e-12);
            // In the cross-section the segments are tangent to the circle.
            let t1 = V3::new(p1.x - h.r1.x, p1.y - h.r1.y, 0.0);
            assert!(t1.dot(&u).abs() < 1e-12);
            // The path is no shorter than the exact geodesic solution of the same ends, and within
            // 1e-3 of it (OpenSim's construction is close to, not at, the shortest path).
            let exact = shortest_over_cylinder(&p1, &p2);
            let l = total(&p1, &p2, &h);
            assert!(l >= exact - 1e-12 && l - exact < 1e-3, "{l} vs {exact}");
        }
    }

    /// Shortest path from p1 to p2 over the unit cylinder (the +y side), by minimising over the
    /// two tangent points' heights (golden-section in each, nested; the length is convex).
    fn shortest_over_cylinder(p1: &V3, p2: &V3) -> f64 {
        let f = |z1: f64, z2: f64| {
            let a1 = p1.y.atan2(p1.x) - (1.0 / p1.xy().norm()).acos();
            let a2 = p2.y.atan2(p2.x) + (1.0 / p2.xy().norm()).acos();
            let r1 = V3::new(a1.cos(), a1.sin(), z1);
            let r2 = V3::new(a2.cos(), a2.sin(), z2);
            let th = a1 - a2;
            (p1 - r1).norm() + (th * th + (z2 - z1).powi(2)).sqrt() + (p2 - r2).norm()
        };
        let golden = |g: &dyn Fn(f64) -> f64| {
            let (mut a, mut b) = (-1.0, 1.0);
            let k = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..200 {
                let (c, d) = (b - k * (b - a), a + k * (b - a));
                if g(c) < g(d) {
                    b = d
                } else {
                    a = c
                }
            }
            g(0.5 * (a + b))
        };
        golden(&|z1| golden(&|z2| f(z1, z2)))
    }
}
