//! Body mass stored in the file.
//!
//! Order of the sources: `PROCESSING:Bodymass` (Vicon Nexus; kg), else Plug-in Gait's
//! normalised ground-reaction points `LGroundReactionForce` / `RGroundReactionForce` (stored in
//! N per kg of body mass, in the POINT data with the length unit's label — checked on the
//! c3d.org Vicon walk: |plate force| / |LGroundReactionForce| = 77.79 kg over the loaded frames
//! against PROCESSING:Bodymass 77.625 kg) compared with the ground reaction of the same foot:
//! mass = median over the frames with more than 200 N of |F| / |point|. Else Plug-in Gait's
//! normalised ankle force `LAnkleForce` / `RAnkleForce` (N/kg: the force between shank and foot
//! over the body mass) against the same foot's reaction: over the loaded stance frames (|F| above
//! half its mean) the foot is nearly still, so |F_ankle| = |F - m_foot g up| with Plug-in Gait's
//! own (Dempster) foot mass m_foot = 0.0145 M; M = median of |F - m_foot g up| / |F_ankle / M|,
//! solved by fixed-point iteration, up = the direction of the mean loaded reaction. It is an
//! estimate (the foot's acceleration is left out; on the c3d.org Vicon walk it gives 77.76 kg
//! against PROCESSING:Bodymass 77.625 kg), so it comes with a warning. Else none.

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

/// Plug-in Gait's foot mass fraction (Dempster, as in Winter's table 4.1).
const PIG_FOOT_FRACTION: f64 = 0.0145;

/// Mass from a normalised ankle-force point against a foot's reaction at the marker frames:
/// (kg, frames, interquartile spread / median, label). See the module docs.
pub fn from_normalised_ankle_force(c: &C3d, feet: &FeetResult, side: Side) -> Option<(f64, usize, f64, String)> {
    let want = if side == Side::Left { "LAnkleForce" } else { "RAnkleForce" };
    let k = c.point_labels.iter().position(|l| strip_subject(l).eq_ignore_ascii_case(want))?;
    let reaction = if side == Side::Left { &feet.left_at_frames } else { &feet.right_at_frames };
    let pts = c.points.get(k)?;
    let n = pts.len().min(reaction.force.len());
    let loaded: Vec<usize> = (0..n).filter(|&f| reaction.contact[f] && norm(reaction.force[f]) > 50.0).collect();
    if loaded.is_empty() {
        return None;
    }
    let mean = loaded.iter().map(|&f| norm(reaction.force[f])).sum::<f64>() / loaded.len() as f64;
    let sum = loaded.iter().fold([0.0; 3], |a, &f| [a[0] + reaction.force[f][0], a[1] + reaction.force[f][1], a[2] + reaction.force[f][2]]);
    let up = {
        let l = norm(sum);
        [sum[0] / l, sum[1] / l, sum[2] / l]
    };
    let sel: Vec<usize> = loaded.into_iter().filter(|&f| norm(reaction.force[f]) > 0.5 * mean && finite(pts[f]) && norm(pts[f]) > 1.0).collect();
    if sel.len() < 5 {
        return None;
    }
    let median = |mut v: Vec<f64>| -> (f64, f64) {
        v.sort_by(|a, b| a.total_cmp(b));
        let n = v.len();
        (v[n / 2], (v[(3 * n) / 4] - v[n / 4]) / v[n / 2])
    };
    let ratios = |m: f64| -> Vec<f64> {
        sel.iter()
            .map(|&f| {
                let w = PIG_FOOT_FRACTION * m * 9.80665;
                let g = reaction.force[f];
                norm([g[0] - w * up[0], g[1] - w * up[1], g[2] - w * up[2]]) / norm(pts[f])
            })
            .collect()
    };
    let mut m = median(ratios(0.0)).0;
    for _ in 0..50 {
        let next = median(ratios(m)).0;
        let done = (next - m).abs() < 1e-9 * m;
        m = next;
        if done {
            break;
        }
    }
    let (m, spread) = median(ratios(m));
    Some((m, sel.len(), spread, want.to_string()))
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
    // last: Plug-in Gait's normalised ankle force (an estimate, said so)
    let mass = mass.or_else(|| {
        let (kg, n, spread, label) = feet.and_then(|f| from_normalised_ankle_force(c, f, Side::Left).or_else(|| from_normalised_ankle_force(c, f, Side::Right)))?;
        if spread > 0.10 || !(1.0..500.0).contains(&kg) {
            warnings.push(LabWarning::new("body-mass", &c.source, None, format!("|ground reaction - foot weight| / |{label}| scatters by {:.0} % over {n} stance frames (or gives {kg:.1} kg): not used as the body mass", 100.0 * spread)));
            return None;
        }
        warnings.push(LabWarning::new(
            "body-mass",
            &c.source,
            None,
            format!("no stored body mass: {kg:.2} kg estimated from Plug-in Gait's normalised ankle force {label} against the plate over {n} stance frames (interquartile spread {:.1} %; the foot's acceleration is neglected); give [subject] mass_kg if the subject was weighed", 100.0 * spread),
        ));
        Some(BodyMassFromFile { kg, source: format!("{label} (Plug-in Gait, N/kg) vs plate, stance estimate"), n_frames: n })
    });
    BodyMassSearch { mass, warnings }
}
