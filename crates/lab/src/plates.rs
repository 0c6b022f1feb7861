//! Force plates as the lab stages use them: geometry plus output in lab axes.

use crate::report::LabError;
use myodyn_mocap::c3d::platform::PlatformOptions;
use myodyn_mocap::c3d::{C3d, PlatformData};

/// One force plate: its corners and its output (lab axes, SI, force on the subject).
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// 1-based plate number (as in the C3D `FORCE_PLATFORM` group).
    pub number: usize,
    /// Corners of the working surface, lab, m.
    pub corners: [[f64; 3]; 4],
    /// Output at the analog rate (see `myodyn_mocap::c3d::platform` for the conventions).
    pub data: PlatformData,
}

impl Plate {
    /// Unit normal of the surface from the corners, `(c1 − c2) × (c1 − c4)` normalised (its
    /// sign follows the corner order; the callers orient it with the loads), or `None` for
    /// degenerate corners.
    pub fn corner_normal(&self) -> Option<[f64; 3]> {
        use crate::vec3::{cross, sub, unit};
        let c = &self.corners;
        unit(cross(sub(c[0], c[1]), sub(c[0], c[3])))
    }

    /// Mean of the corners, lab, m.
    pub fn centre(&self) -> [f64; 3] {
        let mut m = [0.0; 3];
        for c in &self.corners {
            for d in 0..3 {
                m[d] += c[d] / 4.0;
            }
        }
        m
    }
}

/// Every plate of a C3D file at the analog rate.
///
/// # Errors
/// The reader's error (bad `FORCE_PLATFORM` group, bad offset window), as a [`LabError`]
/// naming the file.
pub fn plates_from_c3d(c: &C3d, opts: &PlatformOptions) -> Result<Vec<Plate>, LabError> {
    let fps = c
        .force_platforms()
        .map_err(|e| LabError::new("force-plates", &c.source, None, e.to_string()))?;
    fps.iter()
        .map(|fp| {
            let data = fp
                .data(c, opts)
                .map_err(|e| LabError::new("force-plates", &c.source, None, e.to_string()))?;
            Ok(Plate {
                number: fp.index + 1,
                corners: fp.corners,
                data,
            })
        })
        .collect()
}
