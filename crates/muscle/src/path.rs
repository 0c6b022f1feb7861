//! Muscle path geometry: straight-line segments through points fixed in planar bodies.
//!
//! A muscle path is an ordered list of points `P_0 … P_{n−1}` (origin, via points, insertion),
//! each fixed in one body. Between consecutive points the muscle runs in a straight line (seed 000
//! §3; seed 001's "effective attachment points" are simply such fixed points placed so that the
//! straight line keeps a realistic moment arm).
//!
//! # Conventions
//! Planar, x forward, y up, angles counter-clockwise (CCW) from +x, SI units. A body's frame is a
//! [`BodyPose`]; a point with local coordinates `c` lies at `origin + R(angle)·c` in ground.
//!
//! # Formulae
//! With unit vectors `e_k = (P_{k+1} − P_k)/|P_{k+1} − P_k|` the length is `ℓ = Σ|P_{k+1} − P_k|`
//! and `∂ℓ/∂P_k = e_{k−1} − e_k` (terms that do not exist are dropped). A unit tension therefore
//! applies to point `k` the force `f_k = e_k − e_{k−1}` — the sum of the unit vectors from `P_k`
//! toward its neighbours — which is seed 000's four-step construction of a column of `B`
//! generalised to via points. Lengthening velocity: `ℓ̇ = −Σ f_k·Ṗ_k`. Moment arm about a joint
//! centre `c` for a CCW rotation `φ` of a set of distal bodies: `r = −∂ℓ/∂φ = Σ_{k distal} (P_k − c) × f_k`
//! (positive when the tension turns the distal bodies CCW about `c`).

use crate::MuscleError;

/// Pose of a planar body frame in ground.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyPose {
    /// Frame origin in ground (m).
    pub origin: [f64; 2],
    /// Angle of the body's local x-axis, CCW from ground +x (rad).
    pub angle: f64,
}

/// Velocity of a planar body frame in ground.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVel {
    /// Velocity of the frame origin in ground (m/s).
    pub origin: [f64; 2],
    /// Angular velocity, CCW positive (rad/s).
    pub omega: f64,
}

impl BodyPose {
    /// Ground position (m) of a point with local coordinates `local` (m).
    #[inline]
    pub fn point(&self, local: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.angle.sin_cos();
        [
            self.origin[0] + c * local[0] - s * local[1],
            self.origin[1] + s * local[0] + c * local[1],
        ]
    }

    /// This pose rotated by `phi` (rad, CCW) about the ground point `centre` (m).
    pub fn rotated_about(&self, centre: [f64; 2], phi: f64) -> BodyPose {
        let (s, c) = phi.sin_cos();
        let d = [self.origin[0] - centre[0], self.origin[1] - centre[1]];
        BodyPose {
            origin: [
                centre[0] + c * d[0] - s * d[1],
                centre[1] + s * d[0] + c * d[1],
            ],
            angle: self.angle + phi,
        }
    }
}

/// Ground velocity (m/s) of a point of a body at ground position `p` (m).
#[inline]
fn point_velocity(pose: &BodyPose, vel: &BodyVel, p: [f64; 2]) -> [f64; 2] {
    let d = [p[0] - pose.origin[0], p[1] - pose.origin[1]];
    [
        vel.origin[0] - vel.omega * d[1],
        vel.origin[1] + vel.omega * d[0],
    ]
}

/// One path point: fixed in body `body` at local coordinates `local` (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Index of the body the point is fixed in (into the caller's pose slice).
    pub body: usize,
    /// Coordinates in that body's frame (m).
    pub local: [f64; 2],
}

/// Maximum number of points in one path (keeps per-frame work allocation-free).
pub const MAX_PATH_POINTS: usize = 8;

/// A muscle path: 2 ≤ n ≤ [`MAX_PATH_POINTS`] points, no two consecutive points coincident in
/// the reference data (coincidence at run time is reported as [`MuscleError::DegeneratePath`]).
#[derive(Debug, Clone, PartialEq)]
pub struct MusclePath {
    points: Vec<PathPoint>,
    max_body: usize,
}

/// Length and lengthening velocity of a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathKinematics {
    /// Muscle–tendon length ℓ (m).
    pub length: f64,
    /// Lengthening velocity ℓ̇ (m/s, positive when lengthening).
    pub velocity: f64,
}

/// Segments shorter than this (m) are treated as degenerate (no defined direction).
const MIN_SEGMENT: f64 = 1e-9;

impl MusclePath {
    /// Build a path. `name` is only used in error messages.
    ///
    /// # Errors
    /// [`MuscleError::InvalidPath`] if there are fewer than 2 or more than [`MAX_PATH_POINTS`]
    /// points, or a coordinate is not finite.
    pub fn new(name: &str, points: Vec<PathPoint>) -> Result<Self, MuscleError> {
        if points.len() < 2 || points.len() > MAX_PATH_POINTS {
            return Err(MuscleError::InvalidPath {
                muscle: name.to_string(),
                reason: format!("{} points; expected 2..={MAX_PATH_POINTS}", points.len()),
            });
        }
        if let Some((i, _)) = points
            .iter()
            .enumerate()
            .find(|(_, p)| !p.local.iter().all(|v| v.is_finite()))
        {
            return Err(MuscleError::InvalidPath {
                muscle: name.to_string(),
                reason: format!("point {i} has a non-finite coordinate"),
            });
        }
        let max_body = points.iter().map(|p| p.body).max().unwrap_or(0);
        Ok(Self { points, max_body })
    }

    /// The path points, origin first.
    pub fn points(&self) -> &[PathPoint] {
        &self.points
    }

    /// Number of bodies a pose slice must at least contain (largest body index + 1).
    pub fn bodies_needed(&self) -> usize {
        self.max_body + 1
    }

    /// Whether the path has a point on any body in `bodies`.
    pub fn touches_any(&self, bodies: &[usize]) -> bool {
        self.points.iter().any(|p| bodies.contains(&p.body))
    }

    fn check_poses(&self, n: usize) -> Result<(), MuscleError> {
        if n < self.bodies_needed() {
            return Err(MuscleError::PoseCount {
                needed: self.bodies_needed(),
                got: n,
            });
        }
        Ok(())
    }

    /// Ground positions of the points and the per-point unit-tension forces `f_k`.
    /// Returns the number of points and the length.
    fn forces(
        &self,
        poses: &[BodyPose],
        pos: &mut [[f64; 2]; MAX_PATH_POINTS],
        f: &mut [[f64; 2]; MAX_PATH_POINTS],
    ) -> Result<(usize, f64), MuscleError> {
        self.check_poses(poses.len())?;
        let n = self.points.len();
        for (k, p) in self.points.iter().enumerate() {
            pos[k] = poses[p.body].point(p.local);
            f[k] = [0.0, 0.0];
        }
        let mut length = 0.0;
        for k in 0..n - 1 {
            let d = [pos[k + 1][0] - pos[k][0], pos[k + 1][1] - pos[k][1]];
            let l = d[0].hypot(d[1]);
            if !(l > MIN_SEGMENT) {
                return Err(MuscleError::DegeneratePath {
                    segment: k,
                    length: l,
                });
            }
            let e = [d[0] / l, d[1] / l];
            length += l;
            f[k][0] += e[0];
            f[k][1] += e[1];
            f[k + 1][0] -= e[0];
            f[k + 1][1] -= e[1];
        }
        Ok((n, length))
    }

    /// Muscle–tendon length (m).
    ///
    /// # Errors
    /// [`MuscleError::PoseCount`] if `poses` is too short; [`MuscleError::DegeneratePath`] if two
    /// consecutive points coincide.
    pub fn length(&self, poses: &[BodyPose]) -> Result<f64, MuscleError> {
        let mut pos = [[0.0; 2]; MAX_PATH_POINTS];
        let mut f = [[0.0; 2]; MAX_PATH_POINTS];
        Ok(self.forces(poses, &mut pos, &mut f)?.1)
    }

    /// Length (m) and lengthening velocity (m/s) given body poses and velocities
    /// (`vels[i]` belongs to `poses[i]`).
    ///
    /// # Errors
    /// As [`MusclePath::length`]; also [`MuscleError::PoseCount`] if `vels` is too short.
    pub fn kinematics(
        &self,
        poses: &[BodyPose],
        vels: &[BodyVel],
    ) -> Result<PathKinematics, MuscleError> {
        self.check_poses(vels.len())?;
        let mut pos = [[0.0; 2]; MAX_PATH_POINTS];
        let mut f = [[0.0; 2]; MAX_PATH_POINTS];
        let (n, length) = self.forces(poses, &mut pos, &mut f)?;
        let mut velocity = 0.0;
        for k in 0..n {
            let b = self.points[k].body;
            let v = point_velocity(&poses[b], &vels[b], pos[k]);
            velocity -= f[k][0] * v[0] + f[k][1] * v[1];
        }
        Ok(PathKinematics { length, velocity })
    }

    /// Unit direction of each segment (`out[k]` points from point k to point k+1); returns the
    /// number of segments written. `out` must hold at least `points().len() − 1` entries.
    ///
    /// # Errors
    /// As [`MusclePath::length`]; [`MuscleError::BufferSize`] if `out` is too short.
    pub fn directions(
        &self,
        poses: &[BodyPose],
        out: &mut [[f64; 2]],
    ) -> Result<usize, MuscleError> {
        let n = self.points.len();
        if out.len() < n - 1 {
            return Err(MuscleError::BufferSize {
                needed: n - 1,
                got: out.len(),
            });
        }
        self.check_poses(poses.len())?;
        for k in 0..n - 1 {
            let a = poses[self.points[k].body].point(self.points[k].local);
            let b = poses[self.points[k + 1].body].point(self.points[k + 1].local);
            let d = [b[0] - a[0], b[1] - a[1]];
            let l = d[0].hypot(d[1]);
            if !(l > MIN_SEGMENT) {
                return Err(MuscleError::DegeneratePath {
                    segment: k,
                    length: l,
                });
            }
            out[k] = [d[0] / l, d[1] / l];
        }
        Ok(n - 1)
    }

    /// Column of the control-distribution matrix `B` for a unit tension (1 N), in absolute
    /// coordinates `p = [x_C0, y_C0, θ_0, x_C1, y_C1, θ_1, …]`: for every body `i`, entries
    /// `3i, 3i+1, 3i+2` receive `[F_x (N), F_y (N), moment about the body's centre of mass (N·m)]`
    /// (seed 000 §3, four steps). `coms[i]` is the ground position (m) of body `i`'s centre of
    /// mass. `out` (length ≥ 3·poses.len()) is overwritten (zeros for untouched bodies); nothing
    /// is allocated. Virtual power: `Σ_i out_i · [v_Ci, ω_i] = −ℓ̇`.
    ///
    /// # Errors
    /// As [`MusclePath::length`]; [`MuscleError::PoseCount`] if `coms` is too short;
    /// [`MuscleError::BufferSize`] if `out` is too short.
    pub fn b_column(
        &self,
        poses: &[BodyPose],
        coms: &[[f64; 2]],
        out: &mut [f64],
    ) -> Result<(), MuscleError> {
        self.check_poses(coms.len())?;
        if out.len() < 3 * poses.len() {
            return Err(MuscleError::BufferSize {
                needed: 3 * poses.len(),
                got: out.len(),
            });
        }
        let mut pos = [[0.0; 2]; MAX_PATH_POINTS];
        let mut f = [[0.0; 2]; MAX_PATH_POINTS];
        let (n, _) = self.forces(poses, &mut pos, &mut f)?;
        out[..3 * poses.len()].fill(0.0);
        for k in 0..n {
            let b = self.points[k].body;
            let r = [pos[k][0] - coms[b][0], pos[k][1] - coms[b][1]];
            out[3 * b] += f[k][0];
            out[3 * b + 1] += f[k][1];
            out[3 * b + 2] += r[0] * f[k][1] - r[1] * f[k][0];
        }
        Ok(())
    }

    /// Moment arm (m) about the joint centre `centre` (ground, m) for a CCW rotation of the
    /// bodies listed in `distal` about it: `r = −∂ℓ/∂φ` (analytic, from the path Jacobian).
    /// Positive when muscle tension turns the distal bodies CCW. Zero if the path has no point on
    /// a distal body or all its points are distal (the muscle does not cross the joint).
    ///
    /// # Errors
    /// As [`MusclePath::length`].
    pub fn moment_arm(
        &self,
        poses: &[BodyPose],
        centre: [f64; 2],
        distal: &[usize],
    ) -> Result<f64, MuscleError> {
        let mut pos = [[0.0; 2]; MAX_PATH_POINTS];
        let mut f = [[0.0; 2]; MAX_PATH_POINTS];
        let (n, _) = self.forces(poses, &mut pos, &mut f)?;
        let mut r = 0.0;
        for k in 0..n {
            if distal.contains(&self.points[k].body) {
                let d = [pos[k][0] - centre[0], pos[k][1] - centre[1]];
                r += d[0] * f[k][1] - d[1] * f[k][0];
            }
        }
        Ok(r)
    }
}
