//! The built-in 23-muscle set `leg23` for the lower limb of the planar whole body `body12`
//! (seed 000, Blajer, Dziewiecki & Mazur 2006, §2: "the torques τ1..τ4 in the lower limb joints
//! replaced with the muscle forces F1..F23").
//!
//! # Source
//! Attachment/via points, maximal isometric force, optimal fibre length, tendon slack length and
//! pennation are the Delp et al. (1990) values as distributed in OpenSim's gait2392 model
//! (`opensim-org/opensim-models`, `Models/Gait2392_Simbody/gait2392_millard2012muscle.osim`, git
//! commit 84b487c4e3245359a64381e01f01b9cf4772d457, sha256 9c28e804…d464c), © Stanford / the
//! OpenSim project, CC BY 3.0, read here as facts. The right-side parameters of 23 muscles are
//! transcribed below (tests/leg23.rs checks them against the file when `MYODYN_GAIT2392_OSIM`
//! names a local copy; the golden moment arms of `tools/golden/muscle_leg23_opensim.py` check the
//! geometry in any case).
//!
//! # The 23 muscles
//! The sagittal-plane actuators of hip, knee and ankle among gait2392's 43 per leg:
//! * hip: `glut_max1`, `glut_max2`, `glut_max3`, `iliacus`, `psoas`, `add_long`, `add_mag3`;
//! * hip and knee: `semimem`, `semiten`, `bifemlh`, `rect_fem`, `sar`, `grac`;
//! * knee: `bifemsh`, `vas_med`, `vas_int`, `vas_lat`;
//! * knee and ankle: `med_gas`, `lat_gas`;
//! * ankle: `soleus`, `tib_ant`, `tib_post`, `per_long`.
//!
//! Left out: the gluteus medius/minimus, the other adductors, pectineus, piriformis, quadratus
//! femoris, gemelli, TFL (mainly abductors / rotators in the frontal and transverse planes), and
//! the toe flexors/extensors (`flex_dig`, `flex_hal`, `ext_dig`, `ext_hal`) and the peronei
//! brevis/tertius, whose insertions lie on the toes or whose sagittal ankle moment arms are small.
//! **No muscle of the set crosses the toe (MTP) joint**, so in body12 the `toe` joint keeps its net
//! torque (as do the five upper-body joints).
//!
//! # Frames
//! As [`leg9`](mod@crate::leg9): OpenSim body frames (X anterior, Y up, Z right) seen from the
//! right, OpenSim (X, Y) = our (x forward, y up), Z dropped. Bodies: [`PELVIS`]=0, [`THIGH`]=1,
//! [`SHANK`]=2, [`FOOT`]=3.
//! * pelvis: origin at the right hip joint centre, axes = the OpenSim pelvis axes;
//! * thigh: origin hip centre, x-axis hip → knee centre;
//! * shank: origin knee centre, x-axis knee → ankle centre;
//! * foot: origin ankle centre, x-axis ankle → MTP joint centre.
//!
//! The joint centres of gait2392 are those of gait10dof18musc (evaluated with OpenSim 4.6 by the
//! golden script): hip (−0.0707, −0.0661) m in the pelvis, knee = the `knee_r` spline translation
//! at 0 flexion (−0.0044999, −0.3958207) m in `femur_r` (a pin there; OpenSim's knee translates by a
//! few mm), ankle (0, −0.43) m in `tibia_r`, `calcn_r` at (−0.04877, −0.04195) m in `talus_r`, MTP
//! at (0.1788, −0.002) m in `calcn_r`.
//!
//! # body12's lower trunk and the OpenSim pelvis
//! body12's `lower_trunk` axis runs hip → lumbar, and the jump pipeline builds the lumbar landmark
//! as `hip + L·(unit(mid-ASIS − VSAC) turned +90°)`. In the OpenSim pelvis frame gait2392's scale
//! markers (`Pipelines/Gait2392_Simbody/gait2392_Scale_MarkerSet.xml`, commit a26e12cb) are
//! `R.ASIS` (0.02, 0.03, 0.128), `L.ASIS` (0.02, 0.03, −0.128), `V.Sacral` (−0.16, 0.04, 0) m: the
//! VSAC → mid-ASIS direction is (0.18, −0.01), turned +90°: (0.01, 0.18). The lower-trunk axis
//! therefore makes the angle [`LOWER_TRUNK_AXIS_IN_PELVIS`] = atan2(0.18, 0.01) = 1.51530 rad
//! (90° − 3.18°) with the pelvis x-axis, and the pelvis angle of a frame is
//! `θ_lower_trunk − LOWER_TRUNK_AXIS_IN_PELVIS` ([`pelvis_angle_from_lower_trunk`]).
//!
//! # Conditional and moving path points → fixed effective points
//! A `ConditionalPathPoint` is either kept as a fixed point or dropped, whichever gives the smaller
//! largest moment-arm error against OpenSim over the golden grid (hip −11°…97°, knee 0…103°
//! flexion, ankle −29°…23°: the range of a countermovement jump), tests/leg23.rs:
//! * kept: `semimem-P2`, `semiten-P2`, `grac-P2` (active for knee flexion up to 32°, 19°, 25°;
//!   dropping them doubles the knee errors to 1.8 cm);
//! * dropped: `iliacus-P3` and `psoas-P3` (active for hip flexion below 45°: kept, the iliopsoas
//!   loses its moment arm in the deep hip flexion of a jump, 0.2 cm instead of OpenSim's 4.5 cm;
//!   dropped, the error is ≤ 1.6 cm everywhere), `med_gas-P2` and `lat_gas-P2` (active below 45°
//!   knee flexion; knee error 2.4 → 1.3 cm), and the deep-flexion points `rect_fem-P2`,
//!   `vas_med-P3/P4`, `vas_int-P3`, `vas_lat-P3/P4` (active only beyond 69–110° knee flexion).
//!
//! The patellar `MovingPathPoint`s (tibia frame, functions of the knee angle) of `rect_fem`,
//! `vas_med`, `vas_int` and `vas_lat` are frozen at [`EFFECTIVE_KNEE_ANGLE`] (seed 001's
//! "effective attachment points").
//!
//! # Agreement with OpenSim (golden grid, 36 poses, tests/leg23.rs)
//! Moment arms: hip RMS 0.47 cm (max 2.2 cm, `glut_max3` in deep flexion), knee RMS 0.88 cm (max
//! 2.1 cm, `bifemsh`), ankle RMS 0.32 cm (max 0.6 cm). The differences come from the planar projection
//! (OpenSim's z components dropped), the pin knee and the frozen patellar points. Muscle–tendon
//! lengths within 11 % (17 % and 12 % for `glut_max3` and `add_long`, whose paths span 3–4 cm
//! mediolaterally over short sagittal distances).
//!
//! # Bilateral elements and scaling
//! body12's leg stands for both legs, so with [`Leg23Scale::bilateral`] each of the 23 force
//! elements is the left + right pair: maximal isometric force (and PCSA) doubled, geometry that of
//! the right side. Points of the thigh, shank and foot scale isotropically by the ratio of the
//! subject's segment length to the model's; pelvis points scale with the thigh ratio (body12's
//! lower-trunk length, hip → lumbar, has no counterpart in the OpenSim pelvis). Optimal fibre and
//! tendon slack lengths scale by the ratio of scaled to unscaled muscle–tendon length at the
//! reference pose (OpenSim's Scale tool). Max isometric force: [`ForceScaling`].

use crate::path::BodyPose;
use crate::planar_set::{self, Dims, ForceScaling, OsimBody::*, RawMuscle, PAT_X};
use crate::set::{MuscleSet, DEFAULT_SPECIFIC_TENSION};
use crate::MuscleError;

pub use crate::planar_set::{
    model_segment_lengths, reference_axis_angles, FOOT, PELVIS, SHANK, THIGH,
};

/// Number of muscles in the set.
pub const N_MUSCLES: usize = 23;

/// Total mass of the source model gait2392 (kg, OpenSim 4.6 `Model::getTotalMass`), the
/// reference for mass scaling.
pub const MODEL_MASS: f64 = 75.1646;

/// Knee angle (rad, OpenSim convention: negative = flexion) at which the patellar moving points
/// are frozen: −0.8 rad ≈ 46° flexion, the middle of the 0–100° range of a countermovement jump
/// (on the golden grid, knee 0°, 52°, 103°, the knee-extensor moment arms stay within 1.7 cm of
/// OpenSim's, tests/leg23.rs).
pub const EFFECTIVE_KNEE_ANGLE: f64 = -0.8;

/// The `ConditionalPathPoint`s of the source kept as fixed points (all others are dropped; see
/// the module docs for the rule).
pub const KEPT_CONDITIONAL_POINTS: [&str; 3] = ["semimem_r-P2", "semiten_r-P2", "grac_r-P2"];

/// Mid-ASIS point (R.ASIS and L.ASIS averaged) in the OpenSim pelvis frame, (X, Y) (m).
pub const MID_ASIS_IN_PELVIS: [f64; 2] = [0.02, 0.03];
/// `V.Sacral` marker in the OpenSim pelvis frame, (X, Y) (m).
pub const V_SACRAL_IN_PELVIS: [f64; 2] = [-0.16, 0.04];

/// Angle (rad) of body12's lower-trunk axis (hip → lumbar, built perpendicular to VSAC → mid-ASIS)
/// measured from the OpenSim pelvis x-axis: `atan2(d_x, −d_y)` with `d` = mid-ASIS − V.Sacral, i.e.
/// atan2(0.18, 0.01) ≈ 1.51530 rad.
pub const LOWER_TRUNK_AXIS_IN_PELVIS: f64 = 1.515_297_821_549_179_7;

/// Pelvis angle (rad) for a body12 lower-trunk segment angle `theta_lower_trunk` (rad, the angle of
/// hip → lumbar from ground +x): `θ − LOWER_TRUNK_AXIS_IN_PELVIS`.
pub fn pelvis_angle_from_lower_trunk(theta_lower_trunk: f64) -> f64 {
    theta_lower_trunk - LOWER_TRUNK_AXIS_IN_PELVIS
}

// Patellar spline ordinates (m, tibia frame) over the shared knee-angle knots.
#[rustfmt::skip]
const RF_PX: [f64; 17] = [0.0155805, 0.0179938, 0.0275081, 0.0296564, 0.0307615, 0.0365695, 0.0422074, 0.0450902, 0.048391, 0.0534299, 0.0617576, 0.0617669, 0.0617762, 0.0633083, 0.066994, 0.0733035, 0.0573481];
#[rustfmt::skip]
const RF_PY: [f64; 17] = [0.0234116, 0.0237613, 0.0251141, 0.0252795, 0.0253146, 0.0249184, 0.0242373, 0.0238447, 0.0234197, 0.0227644, 0.020984, 0.0209814, 0.0209788, 0.0205225, 0.0191754, 0.0159554, -0.0673774];
#[rustfmt::skip]
const VM_PX: [f64; 17] = [0.00981097, 0.0122243, 0.0217371, 0.0238851, 0.0249902, 0.0307959, 0.0364187, 0.0392871, 0.0425654, 0.0475764, 0.0559586, 0.0559681, 0.0559776, 0.0575419, 0.0613368, 0.0679503, 0.0629332];
#[rustfmt::skip]
const VM_PY: [f64; 17] = [0.0224154, 0.0227651, 0.0241265, 0.0242933, 0.0243287, 0.0239462, 0.0233593, 0.0230677, 0.0228342, 0.0226362, 0.0217917, 0.0217903, 0.0217889, 0.0215365, 0.0206842, 0.0183269, -0.0656205];
#[rustfmt::skip]
const VI_PX: [f64; 17] = [0.0082733, 0.0106866, 0.0202042, 0.022353, 0.0234583, 0.0292715, 0.0349465, 0.037871, 0.0412569, 0.0465287, 0.0554632, 0.0554735, 0.0554837, 0.0571717, 0.061272, 0.0684368, 0.0648818];
#[rustfmt::skip]
const VI_PY: [f64; 17] = [0.025599, 0.0259487, 0.0273124, 0.0274796, 0.0275151, 0.0271363, 0.0265737, 0.0263073, 0.0261187, 0.0260129, 0.0252923, 0.0252911, 0.0252898, 0.0250526, 0.0242191, 0.0218288, -0.0685706];
#[rustfmt::skip]
const VL_PX: [f64; 17] = [0.0142897, 0.016703, 0.0262145, 0.0283623, 0.0294674, 0.0352709, 0.0408785, 0.0437291, 0.0469704, 0.0518742, 0.0599557, 0.0599647, 0.0599738, 0.0614577, 0.0650351, 0.0711867, 0.0583766];
#[rustfmt::skip]
const VL_PY: [f64; 17] = [0.0215318, 0.0218815, 0.0232362, 0.0234019, 0.0234371, 0.0230439, 0.0223842, 0.0220151, 0.0216359, 0.0210971, 0.0195864, 0.0195842, 0.019582, 0.01919, 0.018008, 0.0151073, -0.0653421];

/// The 23 muscles as in the file: name, OpenSim name, [F_max (N), l_opt (m), l_ts (m),
/// α_opt (rad)], fixed points (body, X, Y) in file order (kept conditional points included),
/// patellar moving point.
#[rustfmt::skip]
const RAW: [RawMuscle; N_MUSCLES] = [
    RawMuscle::new("glut_max1", "glut_max1_r", [573.0, 0.142, 0.125, 0.08726646], &[(Pelvis, [-0.1195, 0.0612]), (Pelvis, [-0.1291, 0.0012]), (Femur, [-0.0457, -0.0248]), (Femur, [-0.0277, -0.0566])], None),
    RawMuscle::new("glut_max2", "glut_max2_r", [819.0, 0.147, 0.127, 0.0], &[(Pelvis, [-0.1349, 0.0176]), (Pelvis, [-0.1376, -0.052]), (Femur, [-0.0426, -0.053]), (Femur, [-0.0156, -0.1016])], None),
    RawMuscle::new("glut_max3", "glut_max3_r", [552.0, 0.144, 0.145, 0.08726646], &[(Pelvis, [-0.1556, -0.0314]), (Pelvis, [-0.1529, -0.1052]), (Femur, [-0.0299, -0.1041]), (Femur, [-0.006, -0.1419])], None),
    RawMuscle::new("iliacus", "iliacus_r", [1073.0, 0.1, 0.1, 0.12217305], &[(Pelvis, [-0.0674, 0.0365]), (Pelvis, [-0.0258, -0.055]), (Femur, [0.0017, -0.0543]), (Femur, [-0.0193, -0.0621])], None),
    RawMuscle::new("psoas", "psoas_r", [1113.0, 0.1, 0.16, 0.13962634], &[(Pelvis, [-0.0647, 0.0887]), (Pelvis, [-0.0238, -0.057]), (Femur, [0.0016, -0.0507]), (Femur, [-0.0188, -0.0597])], None),
    RawMuscle::new("add_long", "add_long_r", [627.0, 0.138, 0.11, 0.10471976], &[(Pelvis, [-0.0316, -0.0836]), (Femur, [0.005, -0.2111])], None),
    RawMuscle::new("add_mag3", "add_mag3_r", [488.0, 0.131, 0.249, 0.08726646], &[(Pelvis, [-0.11108, -0.11413]), (Femur, [0.007, -0.3837])], None),
    RawMuscle::new("semimem", "semimem_r", [1288.0, 0.08, 0.359, 0.26179939], &[(Pelvis, [-0.1192, -0.09747]), (Tibia, [-0.0348, -0.03519]), (Tibia, [-0.027, -0.04771])], None),
    RawMuscle::new("semiten", "semiten_r", [410.0, 0.201, 0.2555, 0.08726646], &[(Pelvis, [-0.12635, -0.10988]), (Tibia, [-0.04203, -0.02859]), (Tibia, [-0.03322, -0.05282]), (Tibia, [-0.0113, -0.0746]), (Tibia, [0.0027, -0.0956])], None),
    RawMuscle::new("bifemlh", "bifemlh_r", [896.0, 0.109, 0.326, 0.0], &[(Pelvis, [-0.12596, -0.10257]), (Tibia, [-0.0301, -0.036]), (Tibia, [-0.0234, -0.0563])], None),
    RawMuscle::new("rect_fem", "rect_fem_r", [1169.0, 0.114, 0.31, 0.08726646], &[(Pelvis, [-0.0295, -0.0311])], Some((&RF_PX, &RF_PY))),
    RawMuscle::new("sar", "sar_r", [156.0, 0.52, 0.1, 0.0], &[(Pelvis, [-0.0153, -0.0013]), (Femur, [-0.003, -0.3568]), (Tibia, [-0.0056, -0.0419]), (Tibia, [0.006, -0.0589]), (Tibia, [0.0243, -0.084])], None),
    RawMuscle::new("grac", "grac_r", [162.0, 0.352, 0.126, 0.05235988], &[(Pelvis, [-0.07401, -0.1187]), (Tibia, [-0.02657, -0.0319]), (Tibia, [-0.01943, -0.05153]), (Tibia, [0.006, -0.0836])], None),
    RawMuscle::new("bifemsh", "bifemsh_r", [804.0, 0.173, 0.089, 0.40142573], &[(Femur, [0.005, -0.2111]), (Tibia, [-0.0301, -0.036]), (Tibia, [-0.0234, -0.0563])], None),
    RawMuscle::new("vas_med", "vas_med_r", [1294.0, 0.089, 0.126, 0.08726646], &[(Femur, [0.014, -0.2099]), (Femur, [0.0356, -0.2769])], Some((&VM_PX, &VM_PY))),
    RawMuscle::new("vas_int", "vas_int_r", [1365.0, 0.087, 0.136, 0.05235988], &[(Femur, [0.029, -0.1924]), (Femur, [0.0335, -0.2084])], Some((&VI_PX, &VI_PY))),
    RawMuscle::new("vas_lat", "vas_lat_r", [1871.0, 0.084, 0.157, 0.08726646], &[(Femur, [0.0048, -0.1854]), (Femur, [0.0269, -0.2591])], Some((&VL_PX, &VL_PY))),
    RawMuscle::new("med_gas", "med_gas_r", [1558.0, 0.06, 0.39, 0.29670597], &[(Femur, [-0.019, -0.3929]), (Calcn, [0.0, 0.031])], None),
    RawMuscle::new("lat_gas", "lat_gas_r", [683.0, 0.064, 0.38, 0.13962634], &[(Femur, [-0.022, -0.3946]), (Calcn, [0.0, 0.031])], None),
    RawMuscle::new("soleus", "soleus_r", [3549.0, 0.05, 0.25, 0.43633231], &[(Tibia, [-0.0024, -0.1533]), (Calcn, [0.0, 0.031])], None),
    RawMuscle::new("tib_ant", "tib_ant_r", [905.0, 0.098, 0.223, 0.08726646], &[(Tibia, [0.0179, -0.1624]), (Tibia, [0.0329, -0.3951]), (Calcn, [0.1166, 0.0178])], None),
    RawMuscle::new("tib_post", "tib_post_r", [1588.0, 0.031, 0.31, 0.20943951], &[(Tibia, [-0.0094, -0.1348]), (Tibia, [-0.0144, -0.4051]), (Calcn, [0.0417, 0.0334]), (Calcn, [0.0772, 0.0159])], None),
    RawMuscle::new("per_long", "per_long_r", [943.0, 0.049, 0.345, 0.17453293], &[(Tibia, [0.0005, -0.1568]), (Tibia, [-0.0207, -0.4205]), (Tibia, [-0.0162, -0.4319]), (Calcn, [0.0438, 0.023]), (Calcn, [0.0681, 0.0106]), (Calcn, [0.0852, 0.0069]), (Calcn, [0.1203, 0.0085])], None),
];

/// Names of the 23 muscles, in column order, and the OpenSim names they come from.
pub fn leg23_names() -> [(&'static str, &'static str); N_MUSCLES] {
    planar_set::names(&RAW)
}

/// Subject dimensions for [`leg23`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leg23Scale {
    /// Thigh length, hip centre → knee centre (m).
    pub thigh: f64,
    /// Shank length, knee centre → ankle centre (m).
    pub shank: f64,
    /// Foot length, ankle centre → MTP / toe-joint landmark (m).
    pub foot: f64,
    /// Subject mass / [`MODEL_MASS`].
    pub mass_ratio: f64,
    /// Force scaling rule.
    pub force_scaling: ForceScaling,
    /// Specific tension (Pa) for PCSA = F_max / specific tension.
    pub specific_tension: f64,
    /// Each element stands for the left + right pair (F_max and PCSA × 2), as body12's leg does.
    pub bilateral: bool,
}

impl Leg23Scale {
    /// The unscaled, one-sided model (segment lengths of the source model, mass ratio 1).
    pub fn model() -> Self {
        let [thigh, shank, foot] = model_segment_lengths();
        Self {
            thigh,
            shank,
            foot,
            mass_ratio: 1.0,
            force_scaling: ForceScaling::MassTwoThirds,
            specific_tension: DEFAULT_SPECIFIC_TENSION,
            bilateral: false,
        }
    }
}

/// Poses of `[pelvis, thigh, shank, foot]` for OpenSim-convention joint angles (rad): hip
/// flexion positive, knee angle negative in flexion, ankle dorsiflexion positive; pelvis frame
/// origin (the hip centre) at `hip_position` (m) with angle `pelvis_angle` (rad). Segment lengths
/// from `scale`.
pub fn leg23_poses(
    scale: &Leg23Scale,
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

/// Build the 23-muscle set scaled to a subject. Bodies `[pelvis, thigh, shank, foot]`; joints
/// `hip` (centre = thigh origin; distal thigh, shank, foot), `knee` (shank origin; shank, foot),
/// `ankle` (foot origin; foot).
///
/// # Errors
/// [`MuscleError::InvalidParameter`] for non-positive or non-finite scale values.
pub fn leg23(scale: Leg23Scale) -> Result<MuscleSet, MuscleError> {
    let dims = Dims {
        thigh: scale.thigh,
        shank: scale.shank,
        foot: scale.foot,
        mass_ratio: scale.mass_ratio,
        force_scaling: scale.force_scaling,
        specific_tension: scale.specific_tension,
        sides: if scale.bilateral { 2.0 } else { 1.0 },
    };
    planar_set::build("leg23 scale", &RAW, EFFECTIVE_KNEE_ANGLE, &dims)
}

#[doc(hidden)]
/// Raw table access for the transcription test: (osim name, [F_max, l_opt, l_ts, α_opt], fixed
/// points (osim body name, x, y) in file order, excluding dropped conditional points).
pub fn raw_table() -> Vec<crate::leg9::RawRow> {
    planar_set::raw_rows(&RAW)
}

/// Patellar spline ordinates `(x, y)` (m, tibia frame) of a muscle with a moving point, for the
/// transcription test.
#[doc(hidden)]
pub fn raw_patella(osim_name: &str) -> Option<(&'static [f64; 17], &'static [f64; 17])> {
    RAW.iter()
        .find(|r| r.osim_name == osim_name)
        .and_then(|r| r.patella)
}

/// Knee-angle knots of the patellar splines (rad), for the transcription test.
#[doc(hidden)]
pub fn raw_patella_knots() -> &'static [f64; 17] {
    &PAT_X
}
