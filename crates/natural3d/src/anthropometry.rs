//! Body-segment parameters of de Leva (1996), *Adjustments to Zatsiorsky–Seluyanov's
//! segment inertia parameters*, J. Biomech. 29(9):1223–1230, Table 4 (males).
//!
//! Each entry: mass as a fraction of body mass, the reference length of de Leva's sample
//! (stature 1.741 m), the centre of mass as a fraction of the length from the *proximal*
//! end point (the superior one for head and trunk parts), and the radii of gyration as fractions
//! of the length about the sagittal (medio-lateral) axis, the transverse (antero-posterior) axis
//! and the longitudinal axis. Lengths are scaled by `height / 1.741 m` when a subject's own
//! segment length is not measured; masses by body mass.

use nalgebra::{Matrix3, Vector3};

/// One segment row of de Leva's Table 4.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentParameters {
    /// Segment name as in de Leva.
    pub name: &'static str,
    /// Mass fraction of body mass.
    pub mass_fraction: f64,
    /// Length in de Leva's male sample (m).
    pub length_m: f64,
    /// Centre of mass from the proximal end, fraction of the length.
    pub com_fraction: f64,
    /// Radius of gyration about the sagittal (medio-lateral, flexion) axis, fraction of length.
    pub r_sagittal: f64,
    /// Radius of gyration about the transverse (antero-posterior) axis, fraction of length.
    pub r_transverse: f64,
    /// Radius of gyration about the longitudinal axis, fraction of length.
    pub r_longitudinal: f64,
}

const fn row(
    name: &'static str,
    m: f64,
    l_mm: f64,
    c: f64,
    rs: f64,
    rt: f64,
    rl: f64,
) -> SegmentParameters {
    SegmentParameters {
        name,
        mass_fraction: m / 100.0,
        length_m: l_mm / 1000.0,
        com_fraction: c / 100.0,
        r_sagittal: rs / 100.0,
        r_transverse: rt / 100.0,
        r_longitudinal: rl / 100.0,
    }
}

/// de Leva's male sample stature (m).
pub const DE_LEVA_STATURE_M: f64 = 1.741;

/// Head and neck (vertex → C7).
pub const HEAD: SegmentParameters = row("head", 6.94, 242.9, 59.76, 36.2, 37.6, 31.2);
/// Upper trunk (C7 → xiphoid).
pub const UPPER_TRUNK: SegmentParameters =
    row("upper_trunk", 15.96, 242.1, 50.66, 50.5, 32.0, 46.5);
/// Middle trunk (xiphoid → omphalion).
pub const MIDDLE_TRUNK: SegmentParameters =
    row("middle_trunk", 16.33, 215.5, 45.02, 48.2, 38.3, 46.8);
/// Lower trunk (omphalion → mid-hip).
pub const LOWER_TRUNK: SegmentParameters =
    row("lower_trunk", 11.17, 145.7, 61.15, 61.5, 55.1, 58.7);
/// Upper arm (shoulder → elbow centre).
pub const UPPER_ARM: SegmentParameters = row("upper_arm", 2.71, 281.7, 57.72, 28.5, 26.9, 15.8);
/// Forearm (elbow → wrist centre).
pub const FOREARM: SegmentParameters = row("forearm", 1.62, 268.9, 45.74, 27.6, 26.5, 12.1);
/// Hand (wrist → 3rd metacarpale).
pub const HAND: SegmentParameters = row("hand", 0.61, 86.2, 79.00, 62.8, 51.3, 40.1);
/// Thigh (hip → knee centre).
pub const THIGH: SegmentParameters = row("thigh", 14.16, 422.2, 40.95, 32.9, 32.9, 14.9);
/// Shank (knee → ankle centre).
pub const SHANK: SegmentParameters = row("shank", 4.33, 434.0, 44.59, 25.5, 24.9, 10.3);
/// Foot (heel → toe tip).
pub const FOOT: SegmentParameters = row("foot", 1.37, 258.1, 44.15, 25.7, 24.5, 12.4);

impl SegmentParameters {
    /// Mass (kg) for a body mass (kg).
    pub fn mass(&self, body_mass_kg: f64) -> f64 {
        self.mass_fraction * body_mass_kg
    }
    /// Length scaled by stature (m).
    pub fn scaled_length(&self, height_m: f64) -> f64 {
        self.length_m * height_m / DE_LEVA_STATURE_M
    }
    /// Principal moments of inertia about the centre of mass (kg m²) for segment length
    /// `length_m`: `[antero-posterior (x), longitudinal (y), medio-lateral (z)]`, for a body
    /// frame with x anterior, y along the segment, z medio-lateral.
    pub fn principal_moments(&self, body_mass_kg: f64, length_m: f64) -> [f64; 3] {
        let m = self.mass(body_mass_kg);
        let sq = |r: f64| m * (r * length_m) * (r * length_m);
        [
            sq(self.r_transverse),
            sq(self.r_longitudinal),
            sq(self.r_sagittal),
        ]
    }
}

/// Inertia tensor (body axes x anterior, y longitudinal, z medio-lateral) of a segment.
pub fn inertia_tensor(p: &SegmentParameters, body_mass_kg: f64, length_m: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::from(p.principal_moments(body_mass_kg, length_m)))
}
