//! Sagittal-plane projection of 3D marker data for planar analyses.
//!
//! Basis: `up` (given, e.g. Z up = [0, 0, 1]); `forward` = the direction of progression, taken as
//! the principal (largest-variance) horizontal direction of a reference marker's trajectory
//! (e.g. sacrum or pelvis), signed so that the reference marker's net horizontal displacement
//! (last valid frame − first valid frame) is positive; `lateral = forward × up` (right-handed
//! triad forward, up, lateral; lateral points to the walker's right when forward and up are
//! walking direction and vertical). Planar coordinates are `x = p·forward` (forward) and
//! `y = p·up` (up), about the lab origin, so heights are preserved.

use crate::error::KinError;

/// Result of a sagittal projection.
#[derive(Clone, Debug, PartialEq)]
pub struct SagittalProjection {
    /// Unit forward (progression) direction in lab coordinates.
    pub forward: [f64; 3],
    /// Unit vertical direction in lab coordinates.
    pub up: [f64; 3],
    /// Unit normal of the plane, forward × up.
    pub lateral: [f64; 3],
    /// Planar trajectories `[marker][frame] = [x forward, y up]` (m); NaN where the input was NaN.
    pub points: Vec<Vec<[f64; 2]>>,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn unit(a: [f64; 3], name: &'static str) -> Result<[f64; 3], KinError> {
    let n = dot(a, a).sqrt();
    if !(n.is_finite() && n > 1e-12) {
        return Err(KinError::InvalidParameter {
            name,
            reason: format!("vector {a:?} has no usable direction"),
        });
    }
    Ok([a[0] / n, a[1] / n, a[2] / n])
}

/// Projects with an explicit basis: `up` is normalised, `forward` is made orthogonal to `up`
/// (Gram–Schmidt) and normalised.
///
/// # Errors
/// Zero/non-finite vectors, or `forward` parallel to `up`.
pub fn sagittal_projection_with_basis(
    points: &[Vec<[f64; 3]>],
    forward: [f64; 3],
    up: [f64; 3],
) -> Result<SagittalProjection, KinError> {
    let up = unit(up, "up")?;
    let k = dot(forward, up);
    let fwd = unit(
        [
            forward[0] - k * up[0],
            forward[1] - k * up[1],
            forward[2] - k * up[2],
        ],
        "forward (after removing its vertical part)",
    )?;
    let lateral = cross(fwd, up);
    let pts = points
        .iter()
        .map(|m| m.iter().map(|p| [dot(*p, fwd), dot(*p, up)]).collect())
        .collect();
    Ok(SagittalProjection {
        forward: fwd,
        up,
        lateral,
        points: pts,
    })
}

/// Projects with the direction of progression found from marker `reference`'s trajectory (see the
/// module docs). Frames where the reference marker is NaN are ignored for the direction.
///
/// # Errors
/// Bad reference index, fewer than 2 valid reference frames, a reference marker that does not
/// move horizontally, zero `up`.
pub fn sagittal_projection(
    points: &[Vec<[f64; 3]>],
    reference: usize,
    up: [f64; 3],
) -> Result<SagittalProjection, KinError> {
    let upn = unit(up, "up")?;
    let traj = points
        .get(reference)
        .ok_or_else(|| KinError::InvalidParameter {
            name: "reference",
            reason: format!(
                "marker index {reference} out of range ({} markers)",
                points.len()
            ),
        })?;
    // orthonormal horizontal basis e1, e2
    let trial = if upn[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = unit(cross(upn, trial), "horizontal axis")?;
    let e2 = cross(upn, e1);
    let h: Vec<[f64; 2]> = traj
        .iter()
        .filter(|p| p.iter().all(|v| v.is_finite()))
        .map(|p| [dot(*p, e1), dot(*p, e2)])
        .collect();
    if h.len() < 2 {
        return Err(KinError::TooFew {
            what: "valid frames of the reference marker",
            min: 2,
            found: h.len(),
        });
    }
    let n = h.len() as f64;
    let (mx, my) = (
        h.iter().map(|p| p[0]).sum::<f64>() / n,
        h.iter().map(|p| p[1]).sum::<f64>() / n,
    );
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for p in &h {
        sxx += (p[0] - mx) * (p[0] - mx);
        syy += (p[1] - my) * (p[1] - my);
        sxy += (p[0] - mx) * (p[1] - my);
    }
    if !(sxx + syy > 1e-18 * n) {
        return Err(KinError::Degenerate(format!("reference marker {reference} does not move horizontally; give the forward direction explicitly")));
    }
    let theta = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (s, c) = theta.sin_cos();
    let mut dir = [c, s];
    let disp = [h[h.len() - 1][0] - h[0][0], h[h.len() - 1][1] - h[0][1]];
    if dir[0] * disp[0] + dir[1] * disp[1] < 0.0 {
        dir = [-dir[0], -dir[1]];
    }
    let fwd = [
        dir[0] * e1[0] + dir[1] * e2[0],
        dir[0] * e1[1] + dir[1] * e2[1],
        dir[0] * e1[2] + dir[1] * e2[2],
    ];
    sagittal_projection_with_basis(points, fwd, upn)
}
