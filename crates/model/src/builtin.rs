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


/// Segment names of [`body12_spec`], in model order.
pub const BODY12_SEGMENTS: [&str; 10] = ["lower_trunk", "thigh", "shank", "foot", "toes", "upper_trunk", "head", "upper_arm", "forearm", "hand"];

/// Landmark names of [`body12_spec`] (the model's basic points, root first): hip H (root point),
/// lumbar joint L (at the omphalion level), knee, ankle, toe joint (2nd metatarsal head, MTP),
/// toe tip, neck (cervicale), head vertex, shoulder, elbow, wrist, hand end (3rd metacarpale).
pub const BODY12_LANDMARKS: [&str; 12] = ["hip", "lumbar", "knee", "ankle", "mtp", "toe_tip", "neck", "vertex", "shoulder", "elbow", "wrist", "hand_end"];

/// Share of the toes in the mass of the whole foot (foot + toes), 0.2166 / (1.25 + 0.10 + 0.2166):
/// the toes, calcaneus and talus bodies of OpenSim's gait10dof18musc model (Delp et al. 1990
/// lower limb, as shipped in opensim-models, `Models/Gait10dof18musc/gait10dof18musc.osim`).
pub const TOES_SHARE_OF_FOOT: f64 = 0.2166 / (1.25 + 0.10 + 0.2166);

/// Inertial fractions of the 10 body12 segments, in [`BODY12_SEGMENTS`] order, each relative to
/// the segment's own proximal → distal landmarks (see [`body12_spec`] for the sources).
pub fn body12_fractions() -> [crate::anthropometry::SegmentFractions; 10] {
    use crate::anthropometry::{combine_collinear, de_leva_male as d, SegmentFractions};
    let l = d::LENGTH_M;
    // upper trunk of the model = de Leva's upper + middle trunk (CERV → OMPH), described from OMPH
    let upper = combine_collinear(d::UPPER_TRUNK, l[1], d::MIDDLE_TRUNK, l[2]).reversed();
    let foot_total = d::FOOT.mass;
    [
        d::LOWER_TRUNK.reversed(), // MIDH → OMPH
        d::THIGH.bilateral(),
        d::SHANK.bilateral(),
        // foot (ankle → MTP): mass = de Leva's foot less the toes; COM and ρ of Dempster's foot,
        // which has exactly these endpoints (lateral malleolus → metatarsal head; Winter 2009 Table 4.1)
        SegmentFractions { mass: foot_total * (1.0 - TOES_SHARE_OF_FOOT), ..dempster_winter_foot() }.bilateral(),
        // toes (MTP → toe tip): the remaining mass, as a uniform slender rod (no table gives the toes)
        SegmentFractions { mass: foot_total * TOES_SHARE_OF_FOOT, com_from_proximal: 0.5, gyration_com: (1.0f64 / 12.0).sqrt() }.bilateral(),
        upper,
        d::HEAD.reversed(), // CERV → VERT
        d::UPPER_ARM.bilateral(),
        d::FOREARM.bilateral(),
        d::HAND.bilateral(),
    ]
}

fn dempster_winter_foot() -> crate::anthropometry::SegmentFractions {
    dw::FOOT
}

/// Segment lengths (m) of [`body12_spec`] for a subject of stature `height_m`: de Leva's
/// (1996) male segment lengths scaled by `height_m / 1.741 m` (upper trunk = CERV–OMPH, lower
/// trunk = OMPH–MIDH, hand = WJC–MET3), foot (ankle → MTP) and toes (MTP → toe tip) as 0.55 and
/// 0.25 of de Leva's foot length HEEL–TTIP (an approximation of this project: no table gives
/// them; used only where the data have no landmark, or for generated motions).
pub fn body12_lengths(height_m: f64) -> [f64; 10] {
    use crate::anthropometry::de_leva_male as d;
    let k = height_m / d::STATURE_M;
    let l = d::LENGTH_M;
    [l[3] * k, l[7] * k, l[8] * k, 0.55 * l[9] * k, 0.25 * l[9] * k, (l[1] + l[2]) * k, l[0] * k, l[4] * k, l[5] * k, l[6] * k]
}

/// `body12`: the planar whole-body model of seed 000 (Blajer, Dziewiecki & Mazur 2006, Fig. 1):
/// N = 10 segments branching from the pelvis, 9 joints, k = 12 coordinates
/// `q = [x_H, y_H, φ₁ … φ₁₀]`, with the two legs and the two arms moving together (each limb
/// segment stands for the pair: twice the mass and inertia of one side; its joint torques are the
/// sum of the two sides).
///
/// | # | segment | proximal → distal landmark | parent | proximal joint |
/// |---|---|---|---|---|
/// | 0 | `lower_trunk` (pelvis) | hip H → lumbar L | — (root) | — |
/// | 1 | `thigh` | hip → knee | lower_trunk | `hip` |
/// | 2 | `shank` | knee → ankle | thigh | `knee` |
/// | 3 | `foot` | ankle → mtp | shank | `ankle` |
/// | 4 | `toes` | mtp → toe_tip | foot | `toe` |
/// | 5 | `upper_trunk` | lumbar → neck | lower_trunk | `lumbar` |
/// | 6 | `head` | neck → vertex | upper_trunk | `neck` |
/// | 7 | `upper_arm` | shoulder → elbow | upper_trunk (attached point) | `shoulder` |
/// | 8 | `forearm` | elbow → wrist | upper_arm | `elbow` |
/// | 9 | `hand` | wrist → hand_end | forearm | `wrist` |
///
/// Root point = hip H, free (flight and support are both analysed with a free root; support adds
/// ground contacts). The shoulder is an attached point of the upper trunk: its place `[ξ, η]` on
/// the lumbar → neck line is `None` here and must be filled from the data (the trial mean) or
/// given before resolving.
///
/// Inertial parameters ([`body12_fractions`]): de Leva (1996, Table 4, male) for trunk parts,
/// head, arm segments, thigh and shank (sagittal radii of gyration), the model's upper trunk
/// merging de Leva's upper and middle trunk by the parallel-axis theorem; the foot (ankle → MTP)
/// with Dempster's COM 0.50 and ρ 0.475 (Winter 2009, Table 4.1) and the toes (uniform rod) sharing
/// de Leva's foot mass by OpenSim gait10dof18musc's toes/foot mass ratio ([`TOES_SHARE_OF_FOOT`]).
/// The fractions sum to the body mass exactly. Lengths: `None` (taken from the data); see
/// [`body12_lengths`] for stature-scaled ones.
pub fn body12_spec() -> PlanarSpec {
    let f = body12_fractions();
    let seg = |i: usize, joint: &str, prox: &str, dist: &str, parent: Option<&str>| SegmentSpec {
        name: BODY12_SEGMENTS[i].into(),
        joint: joint.into(),
        proximal: prox.into(),
        distal: dist.into(),
        parent: parent.map(Into::into),
        mass: MassSpec::Fraction(f[i].mass),
        com: f[i].com_from_proximal,
        com_perp: 0.0,
        inertia: InertiaSpec::Gyration(f[i].gyration_com),
        length: None,
        attach: None,
    };
    PlanarSpec {
        name: "body12".into(),
        root_landmark: "hip".into(),
        root: RootMode::Free,
        segments: vec![
            seg(0, "pelvis", "hip", "lumbar", None),
            seg(1, "hip", "hip", "knee", Some("lower_trunk")),
            seg(2, "knee", "knee", "ankle", Some("thigh")),
            seg(3, "ankle", "ankle", "mtp", Some("shank")),
            seg(4, "toe", "mtp", "toe_tip", Some("foot")),
            seg(5, "lumbar", "lumbar", "neck", Some("lower_trunk")),
            seg(6, "neck", "neck", "vertex", Some("upper_trunk")),
            seg(7, "shoulder", "shoulder", "elbow", Some("upper_trunk")),
            seg(8, "elbow", "elbow", "wrist", Some("upper_arm")),
            seg(9, "wrist", "wrist", "hand_end", Some("forearm")),
        ],
        gravity: STANDARD_GRAVITY,
    }
}

/// [`body12_spec`] with stature-scaled lengths ([`body12_lengths`]) and the shoulder attached at
/// `shoulder = [ξ, η]` on the upper trunk (e.g. `[0.95, 0.0]`), ready to resolve without data.
pub fn body12_spec_scaled(height_m: f64, shoulder: [f64; 2]) -> PlanarSpec {
    let mut s = body12_spec();
    for (seg, l) in s.segments.iter_mut().zip(body12_lengths(height_m)) {
        seg.length = Some(l);
    }
    s.segments[7].attach = Some(shoulder);
    s
}

/// Names of the built-in models.
pub const BUILTIN_NAMES: &[&str] = &["leg3", "body12"];

/// Built-in spec by name.
pub fn builtin(name: &str) -> Option<PlanarSpec> {
    match name {
        "leg3" => Some(leg3_spec()),
        "body12" => Some(body12_spec()),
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

    #[test]
    fn body12_has_10_segments_9_joints_12_dof_and_the_whole_mass() {
        let spec = body12_spec_scaled(1.80, [0.95, 0.0]);
        assert_eq!(spec.landmarks(), BODY12_LANDMARKS.to_vec());
        let m = spec.resolve(80.0, &[1.0; 10]).unwrap();
        assert_eq!(m.n_segments(), 10);
        assert_eq!(m.n_torques(), 9);
        assert_eq!(m.points.len(), 12);
        assert_eq!(2 + m.n_segments(), 12);
        assert!((m.total_mass() - 80.0).abs() < 1e-9, "{}", m.total_mass());
        assert_eq!(m.attachments().len(), 1);
        let i = m.segment_index("thigh").unwrap();
        assert!((m.segments[i].mass - 2.0 * 0.1416 * 80.0).abs() < 1e-9);
        assert!((m.segments[i].length - 0.4222 * 1.80 / 1.741).abs() < 1e-12);
        // without the shoulder's place the spec refuses to resolve, naming what to give
        let e = body12_spec().resolve(80.0, &[0.3; 10]).unwrap_err();
        assert!(e.to_string().contains("attach"), "{e}");
        assert_eq!(builtin("body12").unwrap().name, "body12");
    }
}
