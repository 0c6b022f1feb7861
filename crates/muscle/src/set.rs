//! Muscles, joints and muscle sets.

use crate::hill::HillParams;
use crate::path::{BodyPose, MusclePath};
use crate::MuscleError;

/// Default specific tension (Pa): 60 N/cm² = 6·10⁵ Pa (within the 25–100 N/cm² range reported in
/// the literature; the value used by e.g. Crowninshield & Brand 1981 discussions and AnyBody's
/// default strength models is of this order). PCSA = F_max / specific tension.
pub const DEFAULT_SPECIFIC_TENSION: f64 = 6.0e5;

/// One muscle: path, Hill parameters and the stress data for stress-based criteria.
#[derive(Debug, Clone, PartialEq)]
pub struct Muscle {
    /// Name (e.g. `"vasti"`).
    pub name: String,
    /// Path through points fixed in bodies.
    pub path: MusclePath,
    /// Hill-type parameters.
    pub hill: HillParams,
    /// Physiological cross-sectional area (m²) = F_max / specific tension.
    pub pcsa: f64,
    /// Minimal stress σ_min (Pa), 0 unless a study says otherwise.
    pub sigma_min: f64,
    /// Maximal stress σ_max (Pa) = F_max / PCSA.
    pub sigma_max: f64,
}

/// A joint: a centre fixed at the origin of `centre_body` and the set of bodies on its distal
/// side (rotating those about the centre is a CCW change of the joint angle).
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// Name (e.g. `"knee"`).
    pub name: String,
    /// Body whose frame origin is the joint centre.
    pub centre_body: usize,
    /// Body on the proximal side (the joint's parent).
    pub proximal: usize,
    /// Bodies on the distal side.
    pub distal: Vec<usize>,
}

/// A set of muscles acting on a chain of planar bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleSet {
    /// Names of the bodies; poses passed to the set are indexed like this.
    pub body_names: Vec<String>,
    /// Joints (rows of the moment-arm matrix).
    pub joints: Vec<Joint>,
    /// Muscles (columns of the moment-arm matrix).
    pub muscles: Vec<Muscle>,
}

impl Muscle {
    /// Whether the muscle crosses `joint`: it has points both on distal and non-distal bodies.
    pub fn crosses(&self, joint: &Joint) -> bool {
        let pts = self.path.points();
        pts.iter().any(|p| joint.distal.contains(&p.body))
            && pts.iter().any(|p| !joint.distal.contains(&p.body))
    }
}

impl MuscleSet {
    /// Number of muscles.
    pub fn len(&self) -> usize {
        self.muscles.len()
    }

    /// Whether the set has no muscles.
    pub fn is_empty(&self) -> bool {
        self.muscles.is_empty()
    }

    /// Index of the muscle called `name`.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// Moment-arm matrix (m), joint-major: `out[i * m + j]` = moment arm of muscle `j` about
    /// joint `i` (positive when tension turns the distal side CCW), zero when muscle `j` does not
    /// cross joint `i`. `out.len()` must be ≥ joints × muscles; nothing is allocated.
    ///
    /// # Errors
    /// Path errors ([`MuscleError::PoseCount`], [`MuscleError::DegeneratePath`]) and
    /// [`MuscleError::BufferSize`].
    pub fn moment_arms(&self, poses: &[BodyPose], out: &mut [f64]) -> Result<(), MuscleError> {
        let m = self.muscles.len();
        let k = self.joints.len();
        if out.len() < k * m {
            return Err(MuscleError::BufferSize {
                needed: k * m,
                got: out.len(),
            });
        }
        for (i, joint) in self.joints.iter().enumerate() {
            if joint.centre_body >= poses.len() {
                return Err(MuscleError::PoseCount {
                    needed: joint.centre_body + 1,
                    got: poses.len(),
                });
            }
            let c = poses[joint.centre_body].origin;
            for (j, mus) in self.muscles.iter().enumerate() {
                out[i * m + j] = if mus.crosses(joint) {
                    mus.path
                        .moment_arm(poses, c, &joint.distal)
                        .map_err(|e| e.in_muscle(&mus.name))?
                } else {
                    0.0
                };
            }
        }
        Ok(())
    }
}
