//! The built-in 9-muscle set `leg9` for the planar 3-segment leg (seeds 001 and 003).
//!
//! # Source
//! Attachment/via points, maximal isometric force, optimal fibre length, tendon slack length and
//! pennation are the Delp et al. (1990) values as distributed in the OpenSim model
//! `gait10dof18musc.osim` (right leg: `iliopsoas_r, rect_fem_r, vasti_r, glut_max_r,
//! hamstrings_r, bifemsh_r, gastroc_r, soleus_r, tib_ant_r`), © Stanford / the OpenSim project,
//! CC BY 3.0, read here as facts. The numbers below are transcribed from that file (a test checks
//! them against the file when `shared/data` is present).
//!
//! # Frames
//! OpenSim body frames (X anterior, Y up, Z right) are seen from the right: OpenSim (X, Y) = our
//! (x forward, y up); Z is dropped. Bodies: `PELVIS`=0, `THIGH`=1, `SHANK`=2, `FOOT`=3.
//! * pelvis: origin at the right hip joint centre, axes = the OpenSim pelvis axes (so pelvis
//!   angle 0 = OpenSim pelvis at its default orientation);
//! * thigh: origin hip centre, x-axis hip → knee centre;
//! * shank: origin knee centre, x-axis knee → ankle centre;
//! * foot: origin ankle centre, x-axis ankle → MTP joint centre (the model's `mtp_r` joint, used as
//!   the toe landmark);
//!
//! Local y = local x rotated +90°.
//!
//! The reference pose is the model's default pose (all coordinates 0); the knee centre is the
//! tibia origin at knee angle 0, i.e. the `knee_r` spline translation at 0 flexion:
//! (−0.004499856517536, −0.395820696448350) m in `femur_r` (evaluated with OpenSim 4.6,
//! `tools/golden/muscle_leg9_opensim.py`). The knee is a pin at that point (OpenSim's knee
//! translates by a few mm over its range; not modelled). Calcaneus points are moved to the talus
//! (= ankle) frame by the `subtalar_r` weld offset (−0.04877, −0.04195) m; the MTP centre is at
//! (0.1788, −0.002) m in `calcn_r`.
//!
//! # Conditional and moving path points → fixed effective points
//! * `ConditionalPathPoint`s active at the reference pose are kept as fixed points
//!   (`psoas_r-P3`, active for hip ∈ [−90°, 45°]; `med_gas_r-P2`, active for knee ∈ [−45°, 10°]);
//!   the inactive ones are dropped (`rect_fem_r-P2`, `vas_int_r-P3`: only active in deep knee
//!   flexion beyond 81–84°).
//! * The patellar `MovingPathPoint`s of rectus femoris and vasti (`rect_fem_r-P3`, `vas_int_r-P4`,
//!   tibia frame, functions of knee angle) are replaced by the point they occupy at knee angle
//!   [`EFFECTIVE_KNEE_ANGLE`] (seed 001's "effective attachment points").
//!
//! # Scaling
//! Points of the thigh, shank and foot scale isotropically by the ratio of the subject's segment
//! length to the model's; pelvis points scale with the thigh ratio. Optimal fibre and tendon slack
//! lengths scale by the ratio of the scaled to unscaled muscle–tendon length at the reference pose
//! (OpenSim's Scale tool convention). Max isometric force: [`ForceScaling`].

use crate::path::BodyPose;
use crate::planar_set::{self, Dims, OsimBody::*, RawMuscle};
use crate::set::{MuscleSet, DEFAULT_SPECIFIC_TENSION};
use crate::MuscleError;

pub use crate::planar_set::{
    model_segment_lengths, reference_axis_angles, ForceScaling, RawRow, FOOT, PELVIS, SHANK, THIGH,
};

/// Total mass of the source model `gait10dof18musc.osim` (kg), the reference for mass scaling.
pub const MODEL_MASS: f64 = 75.1646;
/// Knee angle (rad, OpenSim convention: negative = flexion) at which the patellar moving points
/// are frozen into fixed effective points: −0.6 rad ≈ 34° flexion, mid-range of stance and swing
/// in gait; on the golden grid (knee 0°, 34°, 69°) the knee-extensor moment arms stay within
/// 1.3 cm of OpenSim's (tests/leg9.rs).
pub const EFFECTIVE_KNEE_ANGLE: f64 = -0.6;

// Patellar spline ordinates (m, tibia frame) over the shared knee-angle knots.
const RF_PX: [f64; 17] = [
    0.0155805, 0.0179938, 0.0275081, 0.0296564, 0.0307615, 0.0365695, 0.0422074, 0.0450902,
    0.048391, 0.0534299, 0.0617576, 0.0617669, 0.0617762, 0.0633083, 0.066994, 0.0733035,
    0.0573481,
];
const RF_PY: [f64; 17] = [
    0.0234116, 0.0237613, 0.0251141, 0.0252795, 0.0253146, 0.0249184, 0.0242373, 0.0238447,
    0.0234197, 0.0227644, 0.020984, 0.0209814, 0.0209788, 0.0205225, 0.0191754, 0.0159554,
    -0.0673774,
];
const VA_PX: [f64; 17] = [
    0.0082733, 0.0106866, 0.0202042, 0.022353, 0.0234583, 0.0292715, 0.0349465, 0.037871,
    0.0412569, 0.0465287, 0.0554632, 0.0554735, 0.0554837, 0.0571717, 0.061272, 0.0684368,
    0.0648818,
];
const VA_PY: [f64; 17] = [
    0.025599, 0.0259487, 0.0273124, 0.0274796, 0.0275151, 0.0271363, 0.0265737, 0.0263073,
    0.0261187, 0.0260129, 0.0252923, 0.0252911, 0.0252898, 0.0250526, 0.0242191, 0.0218288,
    -0.0685706,
];

/// The nine muscles as in the file: name, OpenSim name, [F_max (N), l_opt (m), l_ts (m),
/// α_opt (rad)], fixed points (body, X, Y) in file order, patellar moving point.
#[rustfmt::skip]
const RAW: [RawMuscle; 9] = [
    RawMuscle::new("iliopsoas", "iliopsoas_r", [2342.0, 0.1, 0.16, 0.13962634], &[(Pelvis, [-0.0647, 0.0887]), (Pelvis, [-0.0238, -0.057]), (Pelvis, [-0.0288, -0.0805]), (Femur, [0.0016, -0.0507]), (Femur, [-0.0188, -0.0597])], None),
    RawMuscle::new("rectus_femoris", "rect_fem_r", [1169.0, 0.114, 0.31, 0.08726646], &[(Pelvis, [-0.0295, -0.0311])], Some((&RF_PX, &RF_PY))),
    RawMuscle::new("vasti", "vasti_r", [5000.0, 0.087, 0.136, 0.05235988], &[(Femur, [0.029, -0.1924]), (Femur, [0.0335, -0.2084])], Some((&VA_PX, &VA_PY))),
    RawMuscle::new("gluteus_maximus", "glut_max_r", [1944.0, 0.147, 0.127, 0.0], &[(Pelvis, [-0.1349, 0.0176]), (Pelvis, [-0.1376, -0.052]), (Femur, [-0.0426, -0.053]), (Femur, [-0.0156, -0.1016])], None),
    RawMuscle::new("hamstrings", "hamstrings_r", [2700.0, 0.109, 0.326, 0.0], &[(Pelvis, [-0.12596, -0.10257]), (Tibia, [-0.0301, -0.036]), (Tibia, [-0.0234, -0.0563])], None),
    RawMuscle::new("biceps_femoris_sh", "bifemsh_r", [804.0, 0.173, 0.089, 0.40142573], &[(Femur, [0.005, -0.2111]), (Tibia, [-0.0301, -0.036]), (Tibia, [-0.0234, -0.0563])], None),
    RawMuscle::new("gastrocnemius", "gastroc_r", [2500.0, 0.06, 0.39, 0.29670597], &[(Femur, [-0.019, -0.3929]), (Femur, [-0.03, -0.4022]), (Calcn, [0.0, 0.031])], None),
    RawMuscle::new("soleus", "soleus_r", [5137.0, 0.05, 0.25, 0.43633231], &[(Tibia, [-0.0024, -0.1533]), (Calcn, [0.0, 0.031])], None),
    RawMuscle::new("tibialis_anterior", "tib_ant_r", [3000.0, 0.098, 0.223, 0.08726646], &[(Tibia, [0.0179, -0.1624]), (Tibia, [0.0329, -0.3951]), (Calcn, [0.1166, 0.0178])], None),
];

/// Names of the nine muscles, in column order, and the OpenSim names they come from.
pub fn leg9_names() -> [(&'static str, &'static str); 9] {
    planar_set::names(&RAW)
}

/// Subject dimensions for [`leg9`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg9Scale {
    /// Thigh length, hip centre → knee centre (m).
    pub thigh: f64,
    /// Shank length, knee centre → ankle centre (m).
    pub shank: f64,
    /// Foot length, ankle centre → toe landmark (m); the model's is ankle → MTP centre.
    pub foot: f64,
    /// Subject mass / [`MODEL_MASS`].
    pub mass_ratio: f64,
    /// Force scaling rule.
    pub force_scaling: ForceScaling,
    /// Specific tension (Pa) for PCSA = F_max / specific tension.
    pub specific_tension: f64,
}

impl Leg9Scale {
    /// The unscaled model (segment lengths of the source model, mass ratio 1).
    pub fn model() -> Self {
        let [thigh, shank, foot] = model_segment_lengths();
        Self {
            thigh,
            shank,
            foot,
            mass_ratio: 1.0,
            force_scaling: ForceScaling::MassTwoThirds,
            specific_tension: DEFAULT_SPECIFIC_TENSION,
        }
    }
}

/// Poses of `[pelvis, thigh, shank, foot]` for OpenSim-convention joint angles (rad): hip
/// flexion positive, knee angle negative in flexion, ankle dorsiflexion positive; pelvis frame
/// origin (the hip centre) at `hip_position` (m) with angle `pelvis_angle` (rad). Segment lengths
/// from `scale`.
pub fn leg9_poses(
    scale: &Leg9Scale,
    hip_position: [f64; 2],
    pelvis_angle: f64,
    hip: f64,
    knee: f64,
    ankle: f64,
) -> [BodyPose; 4] {
    planar_set::poses(
        scale.thigh,
        scale.shank,
        hip_position,
        pelvis_angle,
        hip,
        knee,
        ankle,
    )
}

/// Pelvis angle (rad) from a landmark pair: `atan2(rib − hip) − π/2 + offset`. With offset 0 the
/// hip→rib line (e.g. Winter's greater trochanter → lower rib markers) is taken as the pelvis y
/// axis, i.e. vertical in the OpenSim pelvis frame when the trunk is upright.
pub fn pelvis_angle_from_landmarks(hip: [f64; 2], rib: [f64; 2], offset: f64) -> f64 {
    (rib[1] - hip[1]).atan2(rib[0] - hip[0]) - std::f64::consts::FRAC_PI_2 + offset
}

/// Build the 9-muscle set scaled to a subject. Joints: `hip` (centre = thigh origin, distal thigh,
/// shank, foot), `knee` (shank origin; shank, foot), `ankle` (foot origin; foot).
///
/// # Errors
/// [`MuscleError::InvalidParameter`] for non-positive or non-finite scale values.
pub fn leg9(scale: Leg9Scale) -> Result<MuscleSet, MuscleError> {
    let dims = Dims {
        thigh: scale.thigh,
        shank: scale.shank,
        foot: scale.foot,
        mass_ratio: scale.mass_ratio,
        force_scaling: scale.force_scaling,
        specific_tension: scale.specific_tension,
        sides: 1.0,
    };
    planar_set::build("leg9 scale", &RAW, EFFECTIVE_KNEE_ANGLE, &dims)
}

#[doc(hidden)]
/// Raw table access for the transcription test: (osim name, f_max, l_opt, l_ts, alpha,
/// [(osim body name, x, y)] of the fixed points in file order, excluding dropped conditional points).
pub fn raw_table() -> Vec<RawRow> {
    planar_set::raw_rows(&RAW)
}
