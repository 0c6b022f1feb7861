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
}
