//! From the planar project convention to the clinical (Plug-in Gait) convention.
//!
//! **Project (planar) convention**: x along progression, y up, the subject seen from its right;
//! a segment's angle θ is that of its proximal → distal landmark line, counter-clockwise from +x
//! (radians); a joint moment M is the moment exerted by the proximal segment ON the distal one,
//! counter-clockwise positive (N·m); a joint reaction is the force ON the distal segment (N);
//! ω = dθ/dt.
//!
//! **Clinical convention** (Plug-in Gait's sagittal plane):
//! - angles in degrees; hip and knee *flexion* positive, ankle *dorsiflexion* positive:
//!   - hip flexion = θ_thigh − θ_ref, with θ_ref the pelvis's downward axis (proximal → distal
//!     line of a trunk/pelvis segment that points down; −π/2 for a vertical reference), since a
//!     forward-swinging thigh turns counter-clockwise;
//!   - knee flexion = θ_thigh − θ_shank (a flexing knee turns the shank clockwise relative to
//!     the thigh);
//!   - ankle dorsiflexion = θ_foot − θ_shank − φ₀, with φ₀ the foot line's angle relative to the
//!     shank in the neutral posture (π/2 for an ankle → toe line perpendicular to the shank);
//! - *internal* moments (the moment the muscles exert, which is what M is) per kg of body mass,
//!   *extensor* positive at hip and knee and *plantarflexor* positive at the ankle: hip
//!   extensors and ankle plantarflexors turn the distal segment clockwise (−M), knee extensors
//!   counter-clockwise (+M);
//! - joint power P = M · (ω_distal − ω_proximal) per kg, positive when the joint generates
//!   energy (the same in both conventions: both factors change sign together);
//! - reactions and ground reactions per body weight (m · g, g = 9.80665 m/s²), components
//!   anterior (+x) and superior (+y).

use std::f64::consts::PI;

/// Standard gravity, m/s² (for "per body weight").
pub const G: f64 = 9.80665;

/// A joint of the leg in the sagittal plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Joint {
    /// Hip (proximal: pelvis/trunk reference, distal: thigh).
    Hip,
    /// Knee (proximal: thigh, distal: shank).
    Knee,
    /// Ankle (proximal: shank, distal: foot).
    Ankle,
}

impl Joint {
    /// `"hip"`, `"knee"`, `"ankle"`.
    pub fn as_str(self) -> &'static str {
        match self {
            Joint::Hip => "hip",
            Joint::Knee => "knee",
            Joint::Ankle => "ankle",
        }
    }
    /// Clinical angle column: `hip_flexion_deg`, `knee_flexion_deg`, `ankle_dorsiflexion_deg`.
    pub fn angle_column(self) -> &'static str {
        match self {
            Joint::Hip => "hip_flexion_deg",
            Joint::Knee => "knee_flexion_deg",
            Joint::Ankle => "ankle_dorsiflexion_deg",
        }
    }
    /// Clinical moment column: `hip_extension_moment_nm_per_kg`, `knee_extension_moment_nm_per_kg`,
    /// `ankle_plantarflexion_moment_nm_per_kg`.
    pub fn moment_column(self) -> &'static str {
        match self {
            Joint::Hip => "hip_extension_moment_nm_per_kg",
            Joint::Knee => "knee_extension_moment_nm_per_kg",
            Joint::Ankle => "ankle_plantarflexion_moment_nm_per_kg",
        }
    }
    /// Power column: `hip_power_w_per_kg`, …
    pub fn power_column(self) -> &'static str {
        match self {
            Joint::Hip => "hip_power_w_per_kg",
            Joint::Knee => "knee_power_w_per_kg",
            Joint::Ankle => "ankle_power_w_per_kg",
        }
    }
    /// Reaction columns (force ON the distal segment per body weight): `<joint>_reaction_anterior_bw`,
    /// `<joint>_reaction_superior_bw`.
    pub fn reaction_columns(self) -> [String; 2] {
        [
            format!("{}_reaction_anterior_bw", self.as_str()),
            format!("{}_reaction_superior_bw", self.as_str()),
        ]
    }
    /// Sign taking the planar joint angle θ_distal − θ_proximal to the clinical one
    /// (+1 hip, −1 knee, +1 ankle).
    pub fn angle_sign(self) -> f64 {
        match self {
            Joint::Knee => -1.0,
            _ => 1.0,
        }
    }
    /// Sign taking the planar moment M (proximal on distal, CCW) to the clinical one
    /// (−1 hip: extensor; +1 knee: extensor; −1 ankle: plantarflexor).
    pub fn moment_sign(self) -> f64 {
        match self {
            Joint::Knee => 1.0,
            _ => -1.0,
        }
    }
}

/// Column names of the ground reaction per body weight.
pub const GRF_COLUMNS: [&str; 2] = ["grf_anterior_bw", "grf_vertical_bw"];

/// Angle wrapped into (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// Clinical joint angle, degrees, from the planar segment angles (rad) of the proximal and
/// distal segment. `neutral` is φ₀ for the ankle (see the module notes; ignored otherwise).
///
/// (θ_proximal, θ_distal, φ₀) => (flexion / dorsiflexion, deg)
pub fn clinical_angle_deg(
    joint: Joint,
    theta_proximal: f64,
    theta_distal: f64,
    neutral: f64,
) -> f64 {
    let rel = wrap_pi(theta_distal - theta_proximal);
    let a = match joint {
        Joint::Ankle => wrap_pi(rel - neutral),
        _ => joint.angle_sign() * rel,
    };
    a.to_degrees()
}

/// Clinical internal moment per kg (extensor / plantarflexor positive), N·m/kg, from the planar
/// moment M (proximal on distal, CCW positive), N·m.
pub fn clinical_moment_per_kg(joint: Joint, moment: f64, body_mass: f64) -> f64 {
    joint.moment_sign() * moment / body_mass
}

/// Joint power per kg, W/kg, positive when generated: M · (ω_distal − ω_proximal) / m.
pub fn power_per_kg(moment: f64, omega_proximal: f64, omega_distal: f64, body_mass: f64) -> f64 {
    moment * (omega_distal - omega_proximal) / body_mass
}

/// A force per body weight (m · g).
pub fn per_body_weight(force: f64, body_mass: f64) -> f64 {
    force / (body_mass * G)
}

/// One joint's planar series (all of one length).
#[derive(Debug, Clone, Copy)]
pub struct PlanarJoint<'a> {
    /// The joint.
    pub joint: Joint,
    /// θ of the proximal segment (for the hip: the pelvis's downward reference axis), rad.
    pub theta_proximal: &'a [f64],
    /// θ of the distal segment, rad.
    pub theta_distal: &'a [f64],
    /// ω of the proximal segment, rad/s.
    pub omega_proximal: &'a [f64],
    /// ω of the distal segment, rad/s.
    pub omega_distal: &'a [f64],
    /// Moment of the proximal segment on the distal one, CCW positive, N·m.
    pub moment: &'a [f64],
    /// Reaction force ON the distal segment `[x, y]`, N.
    pub reaction: &'a [[f64; 2]],
    /// φ₀ of the ankle, rad (ignored for hip and knee).
    pub neutral: f64,
}

/// The clinical columns of one joint: angle, moment, power and the two reaction components,
/// named as in [`Joint`]'s column functions.
///
/// (planar θ, ω, M, reaction; body mass) => (deg, N·m/kg, W/kg, BW)
pub fn clinical_columns(
    j: &PlanarJoint<'_>,
    body_mass: f64,
) -> Result<Vec<(String, Vec<f64>)>, crate::GaitError> {
    let n = j.theta_distal.len();
    let lens = [
        j.theta_proximal.len(),
        j.omega_proximal.len(),
        j.omega_distal.len(),
        j.moment.len(),
        j.reaction.len(),
    ];
    if lens.iter().any(|&l| l != n) {
        return Err(crate::GaitError::input(
            format!("{} planar series", j.joint.as_str()),
            format!("lengths differ: θ_distal {n}, θ_proximal/ω_proximal/ω_distal/moment/reaction {lens:?}"),
        ));
    }
    if !(body_mass.is_finite() && body_mass > 0.0) {
        return Err(crate::GaitError::input(
            "body mass",
            format!("must be > 0 kg, got {body_mass}"),
        ));
    }
    let jt = j.joint;
    let [rx, ry] = jt.reaction_columns();
    Ok(vec![
        (
            jt.angle_column().into(),
            (0..n)
                .map(|i| clinical_angle_deg(jt, j.theta_proximal[i], j.theta_distal[i], j.neutral))
                .collect(),
        ),
        (
            jt.moment_column().into(),
            j.moment
                .iter()
                .map(|&m| clinical_moment_per_kg(jt, m, body_mass))
                .collect(),
        ),
        (
            jt.power_column().into(),
            (0..n)
                .map(|i| {
                    power_per_kg(
                        j.moment[i],
                        j.omega_proximal[i],
                        j.omega_distal[i],
                        body_mass,
                    )
                })
                .collect(),
        ),
        (
            rx,
            j.reaction
                .iter()
                .map(|r| per_body_weight(r[0], body_mass))
                .collect(),
        ),
        (
            ry,
            j.reaction
                .iter()
                .map(|r| per_body_weight(r[1], body_mass))
                .collect(),
        ),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
        a[0] * b[1] - a[1] * b[0]
    }
    fn dir(t: f64) -> [f64; 2] {
        [t.cos(), t.sin()]
    }

    /// Analytic case: a right leg posed with known clinical angles, held still by a vertical
    /// ground reaction W at a CoP under the forefoot; segments massless, so the moment of the
    /// proximal segment on the distal one at each joint is M = −(r_CoP − r_joint) × F.
    #[test]
    fn posed_leg_with_static_grf_gives_the_clinical_signs() {
        let (hip_flex, knee_flex, dorsi) =
            (25f64.to_radians(), 40f64.to_radians(), 10f64.to_radians());
        let pelvis_down = -PI / 2.0;
        // invert the conventions: θ_thigh = θ_ref + hip, θ_shank = θ_thigh − knee, θ_foot = θ_shank + π/2 + dorsi
        let th = pelvis_down + hip_flex;
        let sh = th - knee_flex;
        let ft = sh + PI / 2.0 + dorsi;
        // thigh pointing forward-down, shank below the knee leaning back: the knee is in front of the ankle
        assert!(dir(th)[0] > 0.0 && dir(sh)[0] < 0.0 && dir(ft)[0] > 0.0);
        assert!((clinical_angle_deg(Joint::Hip, pelvis_down, th, 0.0) - 25.0).abs() < 1e-12);
        assert!((clinical_angle_deg(Joint::Knee, th, sh, 0.0) - 40.0).abs() < 1e-12);
        assert!((clinical_angle_deg(Joint::Ankle, sh, ft, PI / 2.0) - 10.0).abs() < 1e-12);
        // positions (m): hip at the origin, thigh 0.4, shank 0.4, foot (ankle→toe) 0.15
        let hip = [0.0, 0.0];
        let knee = [hip[0] + 0.4 * dir(th)[0], hip[1] + 0.4 * dir(th)[1]];
        let ankle = [knee[0] + 0.4 * dir(sh)[0], knee[1] + 0.4 * dir(sh)[1]];
        let cop = [ankle[0] + 0.1 * dir(ft)[0], ankle[1] + 0.1 * dir(ft)[1]];
        let (mass, w) = (70.0, 700.0);
        let f = [0.0, w];
        let m_at = |j: [f64; 2]| -cross([cop[0] - j[0], cop[1] - j[1]], f);
        let (mh, mk, ma) = (m_at(hip), m_at(knee), m_at(ankle));
        // the CoP is in front of the ankle and hip and behind the knee: plantarflexor, knee
        // extensor and hip extensor moments, each equal to W × horizontal lever arm
        assert!(cop[0] > ankle[0] && cop[0] > hip[0] && cop[0] < knee[0]);
        let pf = clinical_moment_per_kg(Joint::Ankle, ma, mass);
        let ke = clinical_moment_per_kg(Joint::Knee, mk, mass);
        let he = clinical_moment_per_kg(Joint::Hip, mh, mass);
        assert!((pf - w * (cop[0] - ankle[0]) / mass).abs() < 1e-12 && pf > 0.0);
        assert!((ke - w * (knee[0] - cop[0]) / mass).abs() < 1e-12 && ke > 0.0);
        assert!((he - w * (cop[0] - hip[0]) / mass).abs() < 1e-12 && he > 0.0);
        // reaction ON the foot from the shank balances the GRF: (0, −W) → −1 BW superior at 70 kg·g
        let rf = per_body_weight(-w, mass);
        assert!((rf + w / (mass * G)).abs() < 1e-15);
    }

    /// Power: the knee extending (flexion decreasing, shank turning CCW relative to the thigh)
    /// under an extensor moment is concentric, so generation (positive); flexing under it is
    /// absorption.
    #[test]
    fn concentric_knee_extension_generates_power() {
        let m_ext = 50.0; // clinical knee extensor = +M
        let (w_thigh, w_shank_ext, w_shank_flex) = (0.5, 2.0, -1.0);
        assert!(power_per_kg(m_ext, w_thigh, w_shank_ext, 1.0) > 0.0);
        assert!(power_per_kg(m_ext, w_thigh, w_shank_flex, 1.0) < 0.0);
        // and in the clinical variables: P = M_ext · d(−flexion)/dt
        let dflex = -(w_shank_ext - w_thigh); // knee flexion rate = ω_thigh − ω_shank
        assert!((power_per_kg(m_ext, w_thigh, w_shank_ext, 1.0) - m_ext * -dflex).abs() < 1e-12);
    }

    #[test]
    fn columns_are_named_and_checked() {
        let z = [0.0, 0.1];
        let r = [[0.0, 686.0], [10.0, 700.0]];
        let j = PlanarJoint {
            joint: Joint::Knee,
            theta_proximal: &[-1.4, -1.3],
            theta_distal: &[-1.6, -1.7],
            omega_proximal: &z,
            omega_distal: &z,
            moment: &[7.0, -7.0],
            reaction: &r,
            neutral: 0.0,
        };
        let c = clinical_columns(&j, 70.0).unwrap();
        let names: Vec<&str> = c.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "knee_flexion_deg",
                "knee_extension_moment_nm_per_kg",
                "knee_power_w_per_kg",
                "knee_reaction_anterior_bw",
                "knee_reaction_superior_bw"
            ]
        );
        assert!((c[0].1[0] - 0.2f64.to_degrees()).abs() < 1e-12);
        assert_eq!(c[1].1, vec![0.1, -0.1]);
        assert!(clinical_columns(
            &PlanarJoint {
                moment: &[1.0],
                ..j
            },
            70.0
        )
        .is_err());
        assert!(clinical_columns(&j, 0.0).is_err());
        assert!((wrap_pi(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
    }
}
