//! Planar multibody models: segments joined by revolute joints in a tree.
//!
//! Every segment is a rigid body defined by two landmarks, *proximal* and *distal*. Its local
//! frame has its origin at the proximal landmark, local x-axis along proximal → distal and local
//! y-axis 90° counter-clockwise from it. A segment's *proximal joint* is a revolute joint at its
//! proximal landmark, which is also a landmark of its parent segment (its proximal or distal one)
//! or, for a segment without a parent, the model's *root point*.
//!
//! The root point either has a prescribed (measured) motion — the hip of the 3-segment leg in
//! seeds 001 and 003, whose reaction is an unknown of inverse dynamics — or is free (a flying
//! body). With a prescribed root, every segment has a proximal joint with a net torque; with a
//! free root the segments attached at the root point have no joint to the environment.

use serde::{Deserialize, Serialize};

/// Errors in building a model; they name the segment and the parameter.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter is out of its physical range.
    #[error("segment '{segment}': {parameter} = {value} is not valid ({expected})")]
    BadParameter {
        /// Segment name.
        segment: String,
        /// Parameter name.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A structural problem (unknown parent, a joint that is not at a parent landmark, ...).
    #[error("model '{model}': {message}")]
    Structure {
        /// Model name.
        model: String,
        /// What is wrong.
        message: String,
    },
}

/// How the root point moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RootMode {
    /// Root point motion given by the data (inverse dynamics) — its reaction is unknown; the
    /// root segments have a torque from the (unmodelled) platform.
    Prescribed,
    /// Root point free: two more coordinates, no reaction and no torque at the root.
    Free,
}

/// Segment mass as given in a spec.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum MassSpec {
    /// Absolute mass, kg.
    Kg(f64),
    /// Fraction of the body mass.
    Fraction(f64),
}

/// Moment of inertia about the COM as given in a spec.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum InertiaSpec {
    /// Absolute, kg m².
    KgM2(f64),
    /// Radius of gyration about the COM as a fraction of the segment length.
    Gyration(f64),
}

/// One segment of a [`PlanarSpec`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentSpec {
    /// Segment name (`thigh`).
    pub name: String,
    /// Name of the proximal joint (`hip`); used for output columns.
    pub joint: String,
    /// Landmark at the proximal end (the joint centre).
    pub proximal: String,
    /// Landmark at the distal end.
    pub distal: String,
    /// Parent segment name; `None` for a segment attached at the root point.
    pub parent: Option<String>,
    /// Mass.
    pub mass: MassSpec,
    /// COM position along proximal → distal as a fraction of the length, from the proximal end.
    pub com: f64,
    /// COM offset perpendicular to the segment axis (counter-clockwise side) as a fraction of the
    /// length; 0 for the usual tables.
    pub com_perp: f64,
    /// Moment of inertia about the COM.
    pub inertia: InertiaSpec,
    /// Segment length (m); `None`: taken from the data.
    pub length: Option<f64>,
    /// Where the proximal joint sits on the parent when it is not one of the parent's two
    /// landmarks (e.g. the shoulder on the trunk): local fractional coordinates `[ξ, η]` on the
    /// parent (see [`local_to_ground`]). `None`: the proximal landmark must be a parent landmark,
    /// or the caller fills this from the data (the trial mean) before resolving.
    #[serde(default)]
    pub attach: Option<[f64; 2]>,
}

/// Editable description of a planar model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanarSpec {
    /// Model name.
    pub name: String,
    /// Landmark at the root point.
    pub root_landmark: String,
    /// Root mode.
    pub root: RootMode,
    /// Segments, each after its parent.
    pub segments: Vec<SegmentSpec>,
    /// Gravitational acceleration magnitude (m/s²), acting along −y.
    pub gravity: f64,
}

/// A resolved segment: SI values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Segment {
    /// Segment name.
    pub name: String,
    /// Proximal joint name.
    pub joint: String,
    /// Parent segment index (`None`: root point).
    pub parent: Option<usize>,
    /// Index of the proximal landmark in [`PlanarModel::points`].
    pub prox: usize,
    /// Index of the distal landmark in [`PlanarModel::points`].
    pub dist: usize,
    /// Mass, kg.
    pub mass: f64,
    /// COM in local coordinates as fractions of the length: `[along, perpendicular]`.
    pub com: [f64; 2],
    /// Moment of inertia about the COM, kg m².
    pub inertia: f64,
    /// Segment length (prox–dist distance) used for the model, m.
    pub length: f64,
    /// Local fractional coordinates of the proximal joint on the parent when it is not one of
    /// the parent's landmarks (an *attached point*); `None` otherwise.
    pub attach: Option<[f64; 2]>,
}

impl Segment {
    /// COM position from the proximal/distal landmark positions `a`, `b` (ground, m):
    /// `r_C = a + ξ (b − a) + η R₉₀ (b − a)`.
    #[inline]
    pub fn com_position(&self, a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
        local_to_ground(a, b, self.com)
    }
}

/// Point with local fractional coordinates `xi = [ξ, η]` on the segment whose landmarks are
/// at `a` (proximal) and `b` (distal): `a + ξ d + η R₉₀ d`, `d = b − a`.
#[inline]
pub fn local_to_ground(a: [f64; 2], b: [f64; 2], xi: [f64; 2]) -> [f64; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    [a[0] + xi[0] * d[0] - xi[1] * d[1], a[1] + xi[0] * d[1] + xi[1] * d[0]]
}

/// Inverse of [`local_to_ground`]: fractional local coordinates of ground point `r`.
#[inline]
pub fn ground_to_local(a: [f64; 2], b: [f64; 2], r: [f64; 2]) -> [f64; 2] {
    let d = [b[0] - a[0], b[1] - a[1]];
    let l2 = d[0] * d[0] + d[1] * d[1];
    let e = [r[0] - a[0], r[1] - a[1]];
    [(e[0] * d[0] + e[1] * d[1]) / l2, (-e[0] * d[1] + e[1] * d[0]) / l2]
}

/// A resolved planar model. Immutable; algorithms keep their work in separate `Data` structs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlanarModel {
    /// Model name.
    pub name: String,
    /// Landmark names of the model's basic points (root point first).
    pub points: Vec<String>,
    /// Index of the root point in `points` (always 0).
    pub root_point: usize,
    /// Root mode.
    pub root: RootMode,
    /// Segments in topological order (parents first).
    pub segments: Vec<Segment>,
    /// Children of each segment.
    pub children: Vec<Vec<usize>>,
    /// Gravity magnitude (m/s², along −y).
    pub gravity: f64,
}

impl PlanarModel {
    /// Number of segments.
    pub fn n_segments(&self) -> usize {
        self.segments.len()
    }
    /// Number of joints with a net torque: one per segment with a prescribed root; with a free
    /// root, one per segment that has a parent.
    pub fn n_torques(&self) -> usize {
        match self.root {
            RootMode::Prescribed => self.segments.len(),
            RootMode::Free => self.segments.iter().filter(|s| s.parent.is_some()).count(),
        }
    }
    /// Segment indices that have a proximal joint with a torque and a reaction, in output order.
    pub fn jointed_segments(&self) -> impl Iterator<Item = usize> + '_ {
        let root = self.root;
        self.segments
            .iter()
            .enumerate()
            .filter(move |(_, s)| root == RootMode::Prescribed || s.parent.is_some())
            .map(|(i, _)| i)
    }
    /// Total mass, kg.
    pub fn total_mass(&self) -> f64 {
        self.segments.iter().map(|s| s.mass).sum()
    }
    /// Attached points: `(point index, parent segment, [ξ, η])` for every segment whose proximal
    /// joint sits on its parent away from the parent's landmarks. Several segments may share one.
    pub fn attachments(&self) -> Vec<(usize, usize, [f64; 2])> {
        let mut v: Vec<(usize, usize, [f64; 2])> = Vec::new();
        for s in &self.segments {
            if let (Some(p), Some(xi)) = (s.parent, s.attach) {
                if !v.iter().any(|a| a.0 == s.prox) {
                    v.push((s.prox, p, xi));
                }
            }
        }
        v
    }
    /// Index of the segment named `name`.
    pub fn segment_index(&self, name: &str) -> Option<usize> {
        self.segments.iter().position(|s| s.name == name)
    }
    /// Index of the basic point with landmark `name`.
    pub fn point_index(&self, name: &str) -> Option<usize> {
        self.points.iter().position(|p| p == name)
    }
    /// Whether segment `s` is `anc` or lies below it in the tree.
    pub fn in_subtree(&self, s: usize, anc: usize) -> bool {
        let mut k = Some(s);
        while let Some(i) = k {
            if i == anc {
                return true;
            }
            k = self.segments[i].parent;
        }
        false
    }
}

impl PlanarSpec {
    /// Distinct landmark names the spec needs, root first, then in segment order.
    pub fn landmarks(&self) -> Vec<String> {
        let mut v = vec![self.root_landmark.clone()];
        for s in &self.segments {
            for n in [&s.proximal, &s.distal] {
                if !v.contains(n) {
                    v.push(n.clone());
                }
            }
        }
        v
    }

    /// Resolve into a [`PlanarModel`] for a subject of `body_mass` kg. `lengths[i]` is used for
    /// segment `i` unless the spec gives a length (typically the trial's mean landmark distance).
    pub fn resolve(&self, body_mass: f64, lengths: &[f64]) -> Result<PlanarModel, ModelError> {
        let structure = |message: String| ModelError::Structure { model: self.name.clone(), message };
        if self.segments.is_empty() {
            return Err(structure("the model has no segments".into()));
        }
        if lengths.len() != self.segments.len() {
            return Err(structure(format!(
                "{} segment lengths given for {} segments",
                lengths.len(),
                self.segments.len()
            )));
        }
        if !(self.gravity.is_finite() && self.gravity >= 0.0) {
            return Err(structure(format!("gravity {} m/s² is not a finite non-negative number", self.gravity)));
        }
        let points = self.landmarks();
        let mut segments: Vec<Segment> = Vec::with_capacity(self.segments.len());
        for (i, s) in self.segments.iter().enumerate() {
            let bad = |parameter: &'static str, value: f64, expected: &'static str| ModelError::BadParameter {
                segment: s.name.clone(),
                parameter,
                value,
                expected,
            };
            if segments.iter().any(|o| o.name == s.name) {
                return Err(structure(format!("segment name '{}' is used twice", s.name)));
            }
            let parent = match &s.parent {
                None => None,
                Some(p) => Some(segments.iter().position(|o| &o.name == p).ok_or_else(|| {
                    structure(format!(
                        "segment '{}' names parent '{}', which is not a segment listed before it",
                        s.name, p
                    ))
                })?),
            };
            let prox = points.iter().position(|p| p == &s.proximal).unwrap_or(0);
            let dist = points.iter().position(|p| p == &s.distal).unwrap_or(0);
            if prox == dist {
                return Err(structure(format!("segment '{}' has the same proximal and distal landmark", s.name)));
            }
            match parent {
                None => {
                    if prox != 0 {
                        return Err(structure(format!(
                            "segment '{}' has no parent, so its proximal landmark must be the root point '{}', not '{}'",
                            s.name, self.root_landmark, s.proximal
                        )));
                    }
                }
                Some(p) => {
                    let ps = &segments[p];
                    if prox != ps.prox && prox != ps.dist {
                        let Some(xi) = s.attach else {
                            return Err(structure(format!(
                                "segment '{}': its proximal landmark '{}' is not a landmark of its parent '{}' ('{}' or '{}'): give `attach = [ξ, η]` (its place on the parent as fractions of the parent's length)",
                                s.name, s.proximal, ps.name, points[ps.prox], points[ps.dist]
                            )));
                        };
                        if !(xi[0].is_finite() && xi[1].is_finite()) {
                            return Err(bad("attach", xi[0], "finite local coordinates on the parent"));
                        }
                    }
                }
            }
            let length = s.length.unwrap_or(lengths[i]);
            if !(length.is_finite() && length > 0.0) {
                return Err(bad("length", length, "a positive length in metres"));
            }
            let mass = match s.mass {
                MassSpec::Kg(m) => m,
                MassSpec::Fraction(f) => {
                    if !(body_mass.is_finite() && body_mass > 0.0) {
                        return Err(bad("body mass", body_mass, "a positive subject mass in kg"));
                    }
                    f * body_mass
                }
            };
            if !(mass.is_finite() && mass > 0.0) {
                return Err(bad("mass", mass, "a positive mass in kg"));
            }
            if !s.com.is_finite() || !s.com_perp.is_finite() {
                return Err(bad("com", s.com, "a finite fraction of the segment length"));
            }
            let inertia = match s.inertia {
                InertiaSpec::KgM2(j) => j,
                InertiaSpec::Gyration(r) => mass * (r * length).powi(2),
            };
            if !(inertia.is_finite() && inertia >= 0.0) {
                return Err(bad("inertia", inertia, "a non-negative moment of inertia in kg m²"));
            }
            segments.push(Segment {
                name: s.name.clone(),
                joint: s.joint.clone(),
                parent,
                prox,
                dist,
                mass,
                com: [s.com, s.com_perp],
                inertia,
                length,
                attach: match parent {
                    Some(p) if prox != segments[p].prox && prox != segments[p].dist => s.attach,
                    _ => None,
                },
            });
        }
        // a basic point is defined once: as a distal landmark, or as an attached point
        for s in segments.iter().filter(|s| s.attach.is_some()) {
            if let Some(o) = segments.iter().find(|o| o.dist == s.prox) {
                return Err(structure(format!(
                    "landmark '{}' is the distal landmark of '{}' and cannot also be attached to the parent of '{}'",
                    points[s.prox], o.name, s.name
                )));
            }
        }
        let mut children = vec![Vec::new(); segments.len()];
        for (i, s) in segments.iter().enumerate() {
            if let Some(p) = s.parent {
                children[p].push(i);
            }
        }
        Ok(PlanarModel {
            name: self.name.clone(),
            points,
            root_point: 0,
            root: self.root,
            segments,
            children,
            gravity: self.gravity,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn local_ground_round_trip() {
        let a = [0.3, 1.0];
        let b = [0.5, 0.6];
        for xi in [[0.0, 0.0], [1.0, 0.0], [0.433, 0.1], [-0.2, -0.7]] {
            let r = local_to_ground(a, b, xi);
            let back = ground_to_local(a, b, r);
            assert!((back[0] - xi[0]).abs() < 1e-14 && (back[1] - xi[1]).abs() < 1e-14);
        }
        assert_eq!(local_to_ground(a, b, [1.0, 0.0]), b);
    }

    #[test]
    fn structure_errors_name_the_segment() {
        let mut spec = crate::builtin::leg3_spec();
        spec.segments[2].parent = Some("pelvis".into());
        let e = spec.resolve(70.0, &[0.4, 0.4, 0.2]).unwrap_err();
        assert!(e.to_string().contains("'foot'") && e.to_string().contains("'pelvis'"), "{e}");
        let spec = crate::builtin::leg3_spec();
        let e = spec.resolve(70.0, &[0.4, -0.4, 0.2]).unwrap_err();
        assert!(e.to_string().contains("shank") && e.to_string().contains("length"), "{e}");
    }
}
