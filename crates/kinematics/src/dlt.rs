//! Direct linear transformation (Abdel-Aziz & Karara, "Direct linear transformation from
//! comparator coordinates into object space coordinates in close-range photogrammetry", ASP
//! Symposium on Close-Range Photogrammetry, 1971; Hartley & Zisserman, *Multiple View Geometry*,
//! 2nd ed., alg. 7.1 and 4.2 for the normalised solution).
//!
//! 3D DLT (11 parameters L1..L11), image coordinates (u, v) of a world point (X, Y, Z):
//! ```text
//! u = (L1 X + L2 Y + L3 Z + L4) / (L9 X + L10 Y + L11 Z + 1)
//! v = (L5 X + L6 Y + L7 Z + L8) / (L9 X + L10 Y + L11 Z + 1)
//! ```
//! Planar DLT (8 parameters), plane coordinates (X, Y):
//! ```text
//! u = (L1 X + L2 Y + L3) / (L7 X + L8 Y + 1),   v = (L4 X + L5 Y + L6) / (L7 X + L8 Y + 1)
//! ```
//! Calibration solves the homogeneous linear system by SVD after Hartley normalisation of both
//! coordinate sets (centroid to the origin, mean distance √3 resp. √2), then rescales so that the
//! last parameter is 1. Reconstruction of a point seen by ≥ 2 calibrated cameras solves the 2k
//! linear equations `(L1 − u L9) X + (L2 − u L10) Y + (L3 − u L11) Z = u − L4` (and the v row) by
//! least squares (normal equations with two steps of iterative refinement).

use crate::error::KinError;
use nalgebra::{DMatrix, Matrix3, Vector3};

fn svd_null_vector(a: DMatrix<f64>, what: &str) -> Result<Vec<f64>, KinError> {
    let ncols = a.ncols();
    let svd = a.svd(false, true);
    let v_t = svd
        .v_t
        .ok_or_else(|| KinError::Degenerate(format!("{what}: SVD failed")))?;
    let sv = &svd.singular_values;
    let mut idx: Vec<usize> = (0..sv.len()).collect();
    idx.sort_by(|&i, &j| sv[i].total_cmp(&sv[j]));
    let (smin, s2, smax) = (sv[idx[0]], sv[idx[1]], sv[idx[sv.len() - 1]]);
    if !(s2 > 1e-10 * smax) {
        return Err(KinError::Degenerate(format!(
            "{what}: the calibration equations have more than one solution (singular values {smin:e}, {s2:e} vs {smax:e}); control points are in a degenerate arrangement"
        )));
    }
    Ok((0..ncols).map(|c| v_t[(idx[0], c)]).collect())
}

/// Similarity normalisation of N-d points: returns (centroid, scale) with scaled mean distance √N.
fn normaliser<const N: usize>(pts: &[[f64; N]]) -> ([f64; N], f64) {
    let n = pts.len() as f64;
    let mut c = [0.0; N];
    for p in pts {
        for d in 0..N {
            c[d] += p[d] / n;
        }
    }
    let mean_dist = pts
        .iter()
        .map(|p| (0..N).map(|d| (p[d] - c[d]).powi(2)).sum::<f64>().sqrt())
        .sum::<f64>()
        / n;
    (c, (N as f64).sqrt() / mean_dist)
}

/// Ratio of the smallest to the largest singular value of the centred point set (0 = flat).
fn flatness<const N: usize>(pts: &[[f64; N]]) -> f64 {
    let (c, _) = normaliser(pts);
    let m = DMatrix::from_fn(pts.len(), N, |i, d| pts[i][d] - c[d]);
    let sv = m.singular_values();
    let mx = sv.iter().cloned().fold(0.0, f64::max);
    let mn = sv.iter().cloned().fold(f64::INFINITY, f64::min);
    if mx > 0.0 {
        mn / mx
    } else {
        0.0
    }
}

fn check_inputs<const N: usize>(
    world: &[[f64; N]],
    image: &[[f64; 2]],
    min: usize,
) -> Result<(), KinError> {
    if world.len() != image.len() {
        return Err(KinError::Shape(format!(
            "{} control points but {} image points",
            world.len(),
            image.len()
        )));
    }
    if world.len() < min {
        return Err(KinError::TooFew {
            what: "control points",
            min,
            found: world.len(),
        });
    }
    for (i, (w, u)) in world.iter().zip(image).enumerate() {
        if w.iter().chain(u.iter()).any(|v| !v.is_finite()) {
            return Err(KinError::NonFinite { point: i, frame: 0 });
        }
    }
    Ok(())
}

/// A camera calibrated by the 11-parameter 3D DLT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dlt3 {
    /// L1..L11 (see the module docs).
    pub l: [f64; 11],
    /// RMS reprojection error of the control points (image units).
    pub rms_residual: f64,
}

impl Dlt3 {
    /// Calibrates from ≥ 6 control points with known world coordinates (m) and their image
    /// coordinates.
    ///
    /// # Errors
    /// Fewer than 6 points, length mismatch, non-finite values, coplanar (or collinear) control
    /// points, other degenerate arrangements, or a camera whose DLT form cannot be normalised
    /// (world origin on the camera's principal plane).
    pub fn calibrate(world: &[[f64; 3]], image: &[[f64; 2]]) -> Result<Self, KinError> {
        check_inputs(world, image, 6)?;
        let fl = flatness(world);
        if fl < 1e-6 {
            return Err(KinError::Degenerate(format!(
                "3D DLT control points are coplanar (thickness ratio {fl:e}); use the planar DLT or add points off the plane"
            )));
        }
        let (cw, sw) = normaliser(world);
        let (ci, si) = normaliser(image);
        let n = world.len();
        let mut a = DMatrix::zeros(2 * n, 12);
        for i in 0..n {
            let x: [f64; 3] = std::array::from_fn(|d| (world[i][d] - cw[d]) * sw);
            let u = (image[i][0] - ci[0]) * si;
            let v = (image[i][1] - ci[1]) * si;
            for d in 0..3 {
                a[(2 * i, d)] = x[d];
                a[(2 * i, 8 + d)] = -u * x[d];
                a[(2 * i + 1, 4 + d)] = x[d];
                a[(2 * i + 1, 8 + d)] = -v * x[d];
            }
            a[(2 * i, 3)] = 1.0;
            a[(2 * i, 11)] = -u;
            a[(2 * i + 1, 7)] = 1.0;
            a[(2 * i + 1, 11)] = -v;
        }
        let p = svd_null_vector(a, "3D DLT")?;
        let pn = nalgebra::Matrix3x4::from_row_slice(&p);
        // P = T2^-1 Pn T3
        let t3 = nalgebra::Matrix4::new(
            sw,
            0.0,
            0.0,
            -sw * cw[0],
            0.0,
            sw,
            0.0,
            -sw * cw[1],
            0.0,
            0.0,
            sw,
            -sw * cw[2],
            0.0,
            0.0,
            0.0,
            1.0,
        );
        let t2inv = Matrix3::new(1.0 / si, 0.0, ci[0], 0.0, 1.0 / si, ci[1], 0.0, 0.0, 1.0);
        let pm = t2inv * pn * t3;
        let scale = pm[(2, 3)];
        if !(scale.abs() > 1e-12 * pm.abs().max()) {
            return Err(KinError::Degenerate("the world origin lies on the camera's principal plane, so L12 = 0 and the 11-parameter form does not exist; move the world origin".into()));
        }
        let pm = pm / scale;
        let l = [
            pm[(0, 0)],
            pm[(0, 1)],
            pm[(0, 2)],
            pm[(0, 3)],
            pm[(1, 0)],
            pm[(1, 1)],
            pm[(1, 2)],
            pm[(1, 3)],
            pm[(2, 0)],
            pm[(2, 1)],
            pm[(2, 2)],
        ];
        let mut cam = Self {
            l,
            rms_residual: 0.0,
        };
        let ss: f64 = world
            .iter()
            .zip(image)
            .map(|(w, u)| {
                let q = cam.project(*w);
                (q[0] - u[0]).powi(2) + (q[1] - u[1]).powi(2)
            })
            .sum();
        cam.rms_residual = (ss / n as f64).sqrt();
        Ok(cam)
    }

    /// Image coordinates of a world point.
    pub fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let l = &self.l;
        let w = l[8] * p[0] + l[9] * p[1] + l[10] * p[2] + 1.0;
        [
            (l[0] * p[0] + l[1] * p[1] + l[2] * p[2] + l[3]) / w,
            (l[4] * p[0] + l[5] * p[1] + l[6] * p[2] + l[7]) / w,
        ]
    }
}

/// A camera (or any projective map of a plane) calibrated by the 8-parameter planar DLT.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dlt2 {
    /// L1..L8 (see the module docs).
    pub l: [f64; 8],
    /// RMS reprojection error of the control points (image units).
    pub rms_residual: f64,
}

impl Dlt2 {
    /// Calibrates from ≥ 4 planar control points (plane coordinates, m) and their image coordinates.
    ///
    /// # Errors
    /// Fewer than 4 points, length mismatch, non-finite values, collinear control points, other
    /// degenerate arrangements, or plane origin mapped to infinity.
    pub fn calibrate(plane: &[[f64; 2]], image: &[[f64; 2]]) -> Result<Self, KinError> {
        check_inputs(plane, image, 4)?;
        let fl = flatness(plane);
        if fl < 1e-6 {
            return Err(KinError::Degenerate(format!(
                "planar DLT control points are collinear (ratio {fl:e})"
            )));
        }
        let (cw, sw) = normaliser(plane);
        let (ci, si) = normaliser(image);
        let n = plane.len();
        let mut a = DMatrix::zeros(2 * n, 9);
        for i in 0..n {
            let x = [(plane[i][0] - cw[0]) * sw, (plane[i][1] - cw[1]) * sw];
            let u = (image[i][0] - ci[0]) * si;
            let v = (image[i][1] - ci[1]) * si;
            for d in 0..2 {
                a[(2 * i, d)] = x[d];
                a[(2 * i, 6 + d)] = -u * x[d];
                a[(2 * i + 1, 3 + d)] = x[d];
                a[(2 * i + 1, 6 + d)] = -v * x[d];
            }
            a[(2 * i, 2)] = 1.0;
            a[(2 * i, 8)] = -u;
            a[(2 * i + 1, 5)] = 1.0;
            a[(2 * i + 1, 8)] = -v;
        }
        let p = svd_null_vector(a, "planar DLT")?;
        let hn = Matrix3::from_row_slice(&p);
        let t_w = Matrix3::new(sw, 0.0, -sw * cw[0], 0.0, sw, -sw * cw[1], 0.0, 0.0, 1.0);
        let t_iinv = Matrix3::new(1.0 / si, 0.0, ci[0], 0.0, 1.0 / si, ci[1], 0.0, 0.0, 1.0);
        let h = t_iinv * hn * t_w;
        let scale = h[(2, 2)];
        if !(scale.abs() > 1e-12 * h.abs().max()) {
            return Err(KinError::Degenerate(
                "the plane origin maps to infinity (L9 = 0); move the plane origin".into(),
            ));
        }
        let h = h / scale;
        let l = [
            h[(0, 0)],
            h[(0, 1)],
            h[(0, 2)],
            h[(1, 0)],
            h[(1, 1)],
            h[(1, 2)],
            h[(2, 0)],
            h[(2, 1)],
        ];
        let mut cam = Self {
            l,
            rms_residual: 0.0,
        };
        let ss: f64 = plane
            .iter()
            .zip(image)
            .map(|(w, u)| {
                let q = cam.project(*w);
                (q[0] - u[0]).powi(2) + (q[1] - u[1]).powi(2)
            })
            .sum();
        cam.rms_residual = (ss / n as f64).sqrt();
        Ok(cam)
    }

    /// Image coordinates of a plane point.
    pub fn project(&self, p: [f64; 2]) -> [f64; 2] {
        let l = &self.l;
        let w = l[6] * p[0] + l[7] * p[1] + 1.0;
        [
            (l[0] * p[0] + l[1] * p[1] + l[2]) / w,
            (l[3] * p[0] + l[4] * p[1] + l[5]) / w,
        ]
    }

    /// Plane coordinates of an image point (inverse of [`Self::project`]).
    ///
    /// # Errors
    /// Singular map, or an image point on the horizon line of the plane.
    pub fn reconstruct(&self, uv: [f64; 2]) -> Result<[f64; 2], KinError> {
        let l = &self.l;
        let h = Matrix3::new(l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], 1.0);
        let hi = h
            .try_inverse()
            .ok_or_else(|| KinError::Degenerate("planar DLT matrix is singular".into()))?;
        let p = hi * Vector3::new(uv[0], uv[1], 1.0);
        if !(p[2].abs() > 1e-300) {
            return Err(KinError::Degenerate(format!(
                "image point ({}, {}) lies on the plane's horizon",
                uv[0], uv[1]
            )));
        }
        Ok([p[0] / p[2], p[1] / p[2]])
    }
}

/// A reconstructed 3D point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reconstruction {
    /// World coordinates (m).
    pub point: [f64; 3],
    /// RMS over the cameras used of the reprojection error (image units).
    pub rms_residual: f64,
    /// Number of cameras that saw the point.
    pub cameras: usize,
}

/// Reconstructs one point from its image coordinates in several calibrated cameras
/// (`observations[c]` is `None` where camera `c` did not see it).
///
/// # Errors
/// Length mismatch, fewer than 2 observing cameras, non-finite observation, or a singular system
/// (e.g. all observing cameras on one ray).
pub fn reconstruct(
    cameras: &[Dlt3],
    observations: &[Option<[f64; 2]>],
) -> Result<Reconstruction, KinError> {
    if cameras.len() != observations.len() {
        return Err(KinError::Shape(format!(
            "{} cameras but {} observations",
            cameras.len(),
            observations.len()
        )));
    }
    let seen = observations.iter().filter(|o| o.is_some()).count();
    if seen < 2 {
        return Err(KinError::TooFew {
            what: "cameras observing the point",
            min: 2,
            found: seen,
        });
    }
    for (c, o) in observations.iter().enumerate() {
        if let Some(uv) = o {
            if !(uv[0].is_finite() && uv[1].is_finite()) {
                return Err(KinError::NonFinite { point: c, frame: 0 });
            }
        }
    }
    let rows = || {
        cameras
            .iter()
            .zip(observations)
            .filter_map(|(cam, o)| o.map(|uv| (cam, uv)))
            .flat_map(|(cam, uv)| {
                let l = &cam.l;
                [
                    (
                        Vector3::new(
                            l[0] - uv[0] * l[8],
                            l[1] - uv[0] * l[9],
                            l[2] - uv[0] * l[10],
                        ),
                        uv[0] - l[3],
                    ),
                    (
                        Vector3::new(
                            l[4] - uv[1] * l[8],
                            l[5] - uv[1] * l[9],
                            l[6] - uv[1] * l[10],
                        ),
                        uv[1] - l[7],
                    ),
                ]
            })
    };
    let mut n = Matrix3::zeros();
    let mut rhs = Vector3::zeros();
    for (a, b) in rows() {
        n += a * a.transpose();
        rhs += a * b;
    }
    let eig = n.symmetric_eigenvalues();
    let (mn, mx) = (eig.min(), eig.max());
    if !(mn > 1e-14 * mx) {
        return Err(KinError::Degenerate(format!("reconstruction normal matrix is singular (eigenvalues {mn:e} .. {mx:e}): the observing cameras do not triangulate the point")));
    }
    let lu = n.lu();
    let mut x = lu
        .solve(&rhs)
        .ok_or_else(|| KinError::Degenerate("reconstruction system singular".into()))?;
    for _ in 0..2 {
        let mut g = Vector3::zeros();
        for (a, b) in rows() {
            g += a * (b - a.dot(&x));
        }
        if let Some(dx) = lu.solve(&g) {
            x += dx;
        }
    }
    let point = [x[0], x[1], x[2]];
    let ss: f64 = cameras
        .iter()
        .zip(observations)
        .filter_map(|(cam, o)| {
            o.map(|uv| {
                let q = cam.project(point);
                (q[0] - uv[0]).powi(2) + (q[1] - uv[1]).powi(2)
            })
        })
        .sum();
    Ok(Reconstruction {
        point,
        rms_residual: (ss / seen as f64).sqrt(),
        cameras: seen,
    })
}
