//! Body mass stored in the file.
//!
//! Order of the sources: `PROCESSING:Bodymass` (Vicon Nexus; kg), else Plug-in Gait's
//! normalised ground-reaction points `LGroundReactionForce` / `RGroundReactionForce` (stored in
//! N per kg of body mass, in the POINT data with the length unit's label — checked on the
//! c3d.org Vicon walk: |plate force| / |LGroundReactionForce| = 77.79 kg over the loaded frames
//! against PROCESSING:Bodymass 77.625 kg) compared with the ground reaction of the same foot:
//! mass = median over the frames with more than 200 N of |F| / |point|. Else none.

use crate::feet::FeetResult;
use crate::presets::{strip_subject, Side};
use crate::report::LabWarning;
use crate::vec3::{finite, norm};
use myodyn_mocap::c3d::C3d;

/// A body mass found in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMassFromFile {
    /// Mass, kg.
    pub kg: f64,
    /// `"PROCESSING:Bodymass"` or `"LGroundReactionForce vs plate"` (or the R variant).
    pub source: String,
    /// Frames used (0 for the parameter).
    pub n_frames: usize,
}

/// Result of [`body_mass_from_file`]: the mass if any, and warnings (an implausible parameter,
/// sources that disagree by more than 5 %, a ratio that scatters).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMassSearch {
    /// The mass, if the file gives one.
    pub mass: Option<BodyMassFromFile>,
    /// Warnings.
    pub warnings: Vec<LabWarning>,
}

/// Mass from a normalised GRF point against a foot's reaction at the marker frames.
fn from_normalised_grf(c: &C3d, feet: &FeetResult, side: Side) -> Option<(f64, usize, f64, String)> {
    let want = if side == Side::Left {
        "LGroundReactionForce"
    } else {
        "RGroundReactionForce"
    };
    let k = c
        .point_labels
        .iter()
        .position(|l| strip_subject(l).eq_ignore_ascii_case(want))?;
    let reaction = if side == Side::Left { &feet.left_at_frames } else { &feet.right_at_frames };
    let pts = c.points.get(k)?;
    let mut ratios: Vec<f64> = (0..pts.len().min(reaction.force.len()))
        .filter(|&f| reaction.contact[f])
        .filter_map(|f| {
            let (g, p) = (norm(reaction.force[f]), pts[f]);
            (finite(p) && g > 200.0 && norm(p) > 1.0).then(|| g / norm(p))
        })
        .collect();
    if ratios.len() < 5 {
        return None;
    }
    ratios.sort_by(|a, b| a.total_cmp(b));
    let n = ratios.len();
    let med = ratios[n / 2];
    let spread = (ratios[(3 * n) / 4] - ratios[n / 4]) / med;
    Some((med, n, spread, want.to_string()))
}

/// Looks for the body mass in the file (see the module docs). `feet` enables the normalised-GRF
/// route (the reaction of the foot that the point belongs to).
pub fn body_mass_from_file(c: &C3d, feet: Option<&FeetResult>) -> BodyMassSearch {
    let mut warnings = Vec::new();
    let mut param = None;
    if let Some(p) = c.parameters.get("PROCESSING", "Bodymass") {
        match p.first_f64() {
            Some(kg) if kg.is_finite() && kg > 1.0 && kg < 500.0 => param = Some(kg),
            v => warnings.push(LabWarning::new(
                "body-mass",
                &c.source,
                None,
                format!("PROCESSING:Bodymass is {v:?}: expected a mass in kg between 1 and 500; ignored"),
            )),
        }
    }
    let grf = feet.and_then(|f| {
        from_normalised_grf(c, f, Side::Left).or_else(|| from_normalised_grf(c, f, Side::Right))
    });
    if let Some((kg, n, spread, label)) = &grf {
        if *spread > 0.05 {
            warnings.push(LabWarning::new(
                "body-mass",
                &c.source,
                None,
                format!("|ground reaction| / |{label}| scatters by {:.0} % (interquartile range / median over {n} frames): expected a constant (N per kg of body mass)", 100.0 * spread),
            ));
        }
        if let Some(p) = param {
            if (kg - p).abs() / p > 0.05 {
                warnings.push(LabWarning::new(
                    "body-mass",
                    &c.source,
                    None,
                    format!("PROCESSING:Bodymass {p} kg and |ground reaction| / |{label}| {kg:.2} kg differ by more than 5 %"),
                ));
            }
        }
    }
    let mass = match (param, grf) {
        (Some(kg), _) => Some(BodyMassFromFile {
            kg,
            source: "PROCESSING:Bodymass".into(),
            n_frames: 0,
        }),
        (None, Some((kg, n, spread, label))) if spread <= 0.05 => Some(BodyMassFromFile {
            kg,
            source: format!("{label} vs plate"),
            n_frames: n,
        }),
        _ => None,
    };
    BodyMassSearch { mass, warnings }
}
