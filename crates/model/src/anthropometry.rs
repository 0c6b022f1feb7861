//! Anthropometric tables (segment mass fraction, centre-of-mass location and radius of gyration),
//! each with its citation.

/// One row of a segment-parameter table, all as fractions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentFractions {
    /// Segment mass / total body mass.
    pub mass: f64,
    /// Centre of mass distance from the proximal end / segment length.
    pub com_from_proximal: f64,
    /// Radius of gyration about the centre of mass / segment length.
    pub gyration_com: f64,
}

impl SegmentFractions {
    /// Moment of inertia about the centre of mass (kg m²) for a segment of `mass` kg and
    /// `length` m: `m (ρ L)²`.
    pub fn inertia(&self, mass: f64, length: f64) -> f64 {
        mass * (self.gyration_com * length).powi(2)
    }
}

/// Dempster (1955) segment parameters as tabulated by D. A. Winter, *Biomechanics and Motor
/// Control of Human Movement*, 4th ed. (2009), Table 4.1.
///
/// Segment definitions of the table: thigh = greater trochanter → knee joint centre,
/// leg (shank) = knee joint centre → medial malleolus, foot = lateral malleolus → second
/// metatarsal head (Winter's walking data use the 5th metatarsal marker).
pub mod dempster_winter {
    use super::SegmentFractions;
    /// Thigh: mass 0.100, COM 0.433 from the proximal end, ρ_COM 0.323.
    pub const THIGH: SegmentFractions =
        SegmentFractions { mass: 0.100, com_from_proximal: 0.433, gyration_com: 0.323 };
    /// Leg (shank): mass 0.0465, COM 0.433, ρ_COM 0.302.
    pub const SHANK: SegmentFractions =
        SegmentFractions { mass: 0.0465, com_from_proximal: 0.433, gyration_com: 0.302 };
    /// Foot: mass 0.0145, COM 0.50, ρ_COM 0.475.
    pub const FOOT: SegmentFractions =
        SegmentFractions { mass: 0.0145, com_from_proximal: 0.50, gyration_com: 0.475 };
    /// Upper arm: mass 0.028, COM 0.436, ρ_COM 0.322.
    pub const UPPER_ARM: SegmentFractions =
        SegmentFractions { mass: 0.028, com_from_proximal: 0.436, gyration_com: 0.322 };
    /// Forearm: mass 0.016, COM 0.430, ρ_COM 0.303.
    pub const FOREARM: SegmentFractions =
        SegmentFractions { mass: 0.016, com_from_proximal: 0.430, gyration_com: 0.303 };
    /// Hand: mass 0.006, COM 0.506, ρ_COM 0.297.
    pub const HAND: SegmentFractions =
        SegmentFractions { mass: 0.006, com_from_proximal: 0.506, gyration_com: 0.297 };
    /// Head and neck: mass 0.081, COM at 1.0 from C7–T1 toward the ear canal, ρ_COM 0.495.
    pub const HEAD_NECK: SegmentFractions =
        SegmentFractions { mass: 0.081, com_from_proximal: 1.0, gyration_com: 0.495 };
}


/// de Leva (1996) adjustments of Zatsiorsky–Seluyanov's segment inertia parameters, **male**
/// subjects: P. de Leva, "Adjustments to Zatsiorsky–Seluyanov's segment inertia parameters",
/// *Journal of Biomechanics* 29(9):1223–1230 (1996), Table 4.
///
/// Every fraction is relative to the segment length between the table's endpoints, and the COM
/// fraction is measured from the *first* endpoint named (de Leva's "origin"); the radius of
/// gyration given is the sagittal one (about the medio-lateral axis through the COM), which is
/// the one a planar sagittal model needs. Endpoints: VERT vertex, CERV cervicale (C7),
/// XYPH xiphoid, OMPH omphalion (navel), MIDH midpoint of the hip joint centres, HJC/KJC/EJC/WJC
/// hip/knee/elbow/wrist joint centres, SJC shoulder joint centre, LMAL lateral malleolus, MET3
/// third metacarpale, HEEL and TTIP the heel and the tip of the longest toe.
pub mod de_leva_male {
    use super::SegmentFractions;
    /// Stature of de Leva's reference male sample, m (174.1 cm).
    pub const STATURE_M: f64 = 1.741;
    /// Head, VERT → CERV (242.9 mm): mass 0.0694, COM 0.5002 from VERT, ρ_sag 0.303.
    pub const HEAD: SegmentFractions = SegmentFractions { mass: 0.0694, com_from_proximal: 0.5002, gyration_com: 0.303 };
    /// Upper trunk, CERV → XYPH (242.1 mm): mass 0.1596, COM 0.5066 from CERV, ρ_sag 0.505.
    pub const UPPER_TRUNK: SegmentFractions = SegmentFractions { mass: 0.1596, com_from_proximal: 0.5066, gyration_com: 0.505 };
    /// Middle trunk, XYPH → OMPH (215.5 mm): mass 0.1633, COM 0.4502 from XYPH, ρ_sag 0.482.
    pub const MIDDLE_TRUNK: SegmentFractions = SegmentFractions { mass: 0.1633, com_from_proximal: 0.4502, gyration_com: 0.482 };
    /// Lower trunk, OMPH → MIDH (145.7 mm): mass 0.1117, COM 0.6115 from OMPH, ρ_sag 0.615.
    pub const LOWER_TRUNK: SegmentFractions = SegmentFractions { mass: 0.1117, com_from_proximal: 0.6115, gyration_com: 0.615 };
    /// Upper arm, SJC → EJC (281.7 mm): mass 0.0271, COM 0.5772 from SJC, ρ_sag 0.285.
    pub const UPPER_ARM: SegmentFractions = SegmentFractions { mass: 0.0271, com_from_proximal: 0.5772, gyration_com: 0.285 };
    /// Forearm, EJC → WJC (268.9 mm): mass 0.0162, COM 0.4574 from EJC, ρ_sag 0.276.
    pub const FOREARM: SegmentFractions = SegmentFractions { mass: 0.0162, com_from_proximal: 0.4574, gyration_com: 0.276 };
    /// Hand, WJC → MET3 (86.2 mm): mass 0.0061, COM 0.7900 from WJC, ρ_sag 0.628.
    pub const HAND: SegmentFractions = SegmentFractions { mass: 0.0061, com_from_proximal: 0.7900, gyration_com: 0.628 };
    /// Thigh, HJC → KJC (422.2 mm): mass 0.1416, COM 0.4095 from HJC, ρ_sag 0.329.
    pub const THIGH: SegmentFractions = SegmentFractions { mass: 0.1416, com_from_proximal: 0.4095, gyration_com: 0.329 };
    /// Shank, KJC → LMAL (434.0 mm): mass 0.0433, COM 0.4459 from KJC, ρ_sag 0.255.
    pub const SHANK: SegmentFractions = SegmentFractions { mass: 0.0433, com_from_proximal: 0.4459, gyration_com: 0.255 };
    /// Foot, HEEL → TTIP (258.1 mm): mass 0.0137, COM 0.4415 from HEEL, ρ_sag 0.257.
    pub const FOOT: SegmentFractions = SegmentFractions { mass: 0.0137, com_from_proximal: 0.4415, gyration_com: 0.257 };
    /// Segment lengths of the table (m): head (VERT–CERV), upper trunk (CERV–XYPH), middle trunk
    /// (XYPH–OMPH), lower trunk (OMPH–MIDH), upper arm, forearm, hand (WJC–MET3), thigh, shank,
    /// foot (HEEL–TTIP).
    pub const LENGTH_M: [f64; 10] = [0.2429, 0.2421, 0.2155, 0.1457, 0.2817, 0.2689, 0.0862, 0.4222, 0.4340, 0.2581];
}

/// Two adjacent segments on one line merged into one (e.g. de Leva's upper and middle trunk):
/// `a` runs from point P over length `la` to point Q, `b` from Q over `lb` to R; the result runs
/// P → R (length `la + lb`), with the summed mass, the combined COM and the radius of gyration
/// about it by the parallel-axis theorem. Fractions in, fractions out.
pub fn combine_collinear(a: SegmentFractions, la: f64, b: SegmentFractions, lb: f64) -> SegmentFractions {
    let m = a.mass + b.mass;
    let ca = a.com_from_proximal * la;
    let cb = la + b.com_from_proximal * lb;
    let c = (a.mass * ca + b.mass * cb) / m;
    let i = a.mass * (a.gyration_com * la).powi(2) + a.mass * (ca - c).powi(2) + b.mass * (b.gyration_com * lb).powi(2) + b.mass * (cb - c).powi(2);
    let l = la + lb;
    SegmentFractions { mass: m, com_from_proximal: c / l, gyration_com: (i / m).sqrt() / l }
}

impl SegmentFractions {
    /// The same segment described from its other end: COM fraction `1 − c`.
    pub fn reversed(self) -> Self {
        Self { com_from_proximal: 1.0 - self.com_from_proximal, ..self }
    }
    /// Both sides together (the two legs or arms moving in parallel, seed 000): twice the mass,
    /// same COM and radius of gyration.
    pub fn bilateral(self) -> Self {
        Self { mass: 2.0 * self.mass, ..self }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn winter_thigh_inertia_matches_book_value() {
        // Winter's data README: thigh 5.670 kg, I = 0.0535 kg m² for a 56.7 kg subject. With
        // ρ = 0.323 L this implies L ≈ 0.3009 m, close to Winter's hip–knee marker distance.
        let m = dempster_winter::THIGH.mass * 56.7;
        assert!((m - 5.67).abs() < 1e-12);
        let l = (0.0535f64 / m).sqrt() / 0.323;
        assert!((dempster_winter::THIGH.inertia(m, l) - 0.0535).abs() < 1e-12);
        assert!(l > 0.28 && l < 0.33, "implied thigh length {l}");
    }

    #[test]
    fn de_leva_male_masses_sum_to_one_and_trunk_parts_recombine() {
        use de_leva_male as d;
        let sum = d::HEAD.mass + d::UPPER_TRUNK.mass + d::MIDDLE_TRUNK.mass + d::LOWER_TRUNK.mass
            + 2.0 * (d::UPPER_ARM.mass + d::FOREARM.mass + d::HAND.mass + d::THIGH.mass + d::SHANK.mass + d::FOOT.mass);
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
        // de Leva's whole trunk (CERV–MIDH, 603.3 mm) has COM 0.5138 from CERV; the three parts
        // merged must land near it (the published parts and whole are rounded independently)
        let l = d::LENGTH_M;
        let ut = combine_collinear(d::UPPER_TRUNK, l[1], d::MIDDLE_TRUNK, l[2]);
        let t = combine_collinear(ut, l[1] + l[2], d::LOWER_TRUNK, l[3]);
        assert!((t.mass - 0.4346).abs() < 1e-12);
        assert!((t.com_from_proximal - 0.5138).abs() < 0.01, "{}", t.com_from_proximal);
        // whole trunk ρ_sag 0.328 in de Leva's table
        assert!((t.gyration_com - 0.328).abs() < 0.02, "{}", t.gyration_com);
        // a single segment split in two and merged back is unchanged
        let a = SegmentFractions { mass: 0.3, com_from_proximal: 0.5, gyration_com: (1.0f64 / 12.0).sqrt() };
        let ab = combine_collinear(a, 1.0, a, 1.0);
        assert!((ab.com_from_proximal - 0.5).abs() < 1e-12 && (ab.gyration_com - (1.0f64 / 12.0).sqrt()).abs() < 1e-12);
    }
}
