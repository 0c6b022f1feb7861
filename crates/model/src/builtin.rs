//! Built-in models.

use crate::anthropometry::dempster_winter as dw;
use crate::planar::{InertiaSpec, MassSpec, PlanarSpec, RootMode, SegmentSpec};

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

/// `leg3`: thigh (hip → knee), shank (knee → ankle) and foot (ankle → toe landmark), with the
/// hip's motion prescribed from measurement and the hip reaction unknown (seeds 001 and 003).
///
/// Default parameters: Dempster's segment fractions as tabulated by Winter (2009, Table 4.1) —
/// masses 0.100 / 0.0465 / 0.0145 of body mass, COM 0.433 / 0.433 / 0.50 from the proximal end,
/// radius of gyration about the COM 0.323 / 0.302 / 0.475 of the length. The foot's COM fraction
/// is measured along ankle → toe landmark. Landmark roles are `hip`, `knee`, `ankle`, `toe`.
pub fn leg3_spec() -> PlanarSpec {
    let seg = |name: &str, joint: &str, prox: &str, dist: &str, parent: Option<&str>, f: crate::anthropometry::SegmentFractions| SegmentSpec {
        name: name.into(),
        joint: joint.into(),
        proximal: prox.into(),
        distal: dist.into(),
        parent: parent.map(Into::into),
        mass: MassSpec::Fraction(f.mass),
        com: f.com_from_proximal,
        com_perp: 0.0,
        inertia: InertiaSpec::Gyration(f.gyration_com),
        length: None,
        attach: None,
    };
    PlanarSpec {
        name: "leg3".into(),
        root_landmark: "hip".into(),
        root: RootMode::Prescribed,
        segments: vec![
            seg("thigh", "hip", "hip", "knee", None, dw::THIGH),
            seg("shank", "knee", "knee", "ankle", Some("thigh"), dw::SHANK),
            seg("foot", "ankle", "ankle", "toe", Some("shank"), dw::FOOT),
        ],
        gravity: STANDARD_GRAVITY,
    }
}

/// Names of the built-in models.
pub const BUILTIN_NAMES: &[&str] = &["leg3"];

/// Built-in spec by name.
pub fn builtin(name: &str) -> Option<PlanarSpec> {
    match name {
        "leg3" => Some(leg3_spec()),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn leg3_resolves_with_winter_masses() {
        let m = leg3_spec().resolve(56.7, &[0.40, 0.42, 0.15]).unwrap();
        assert_eq!(m.points, vec!["hip", "knee", "ankle", "toe"]);
        assert!((m.segments[0].mass - 5.67).abs() < 1e-12);
        assert_eq!(m.segments[2].parent, Some(1));
        assert_eq!(m.n_torques(), 3);
        assert!((m.segments[1].inertia - 2.63655 * (0.302f64 * 0.42).powi(2)).abs() < 1e-12);
    }
}
