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

use crate::hill::HillParams;
use crate::path::{BodyPose, MusclePath, PathPoint};
use crate::set::{Joint, Muscle, MuscleSet, DEFAULT_SPECIFIC_TENSION};
use crate::MuscleError;

/// Body index of the pelvis (the moving platform of seed 001).
pub const PELVIS: usize = 0;
/// Body index of the thigh.
pub const THIGH: usize = 1;
/// Body index of the shank.
pub const SHANK: usize = 2;
/// Body index of the foot.
pub const FOOT: usize = 3;

/// Total mass of the source model `gait10dof18musc.osim` (kg), the reference for mass scaling.
pub const MODEL_MASS: f64 = 75.1646;
/// Knee angle (rad, OpenSim convention: negative = flexion) at which the patellar moving points
/// are frozen into fixed effective points: −0.6 rad ≈ 34° flexion, mid-range of stance and swing
/// in gait; on the golden grid (knee 0°, 34°, 69°) the knee-extensor moment arms stay within
/// 1.3 cm of OpenSim's (tests/leg9.rs).
pub const EFFECTIVE_KNEE_ANGLE: f64 = -0.6;

/// Hip joint centre in the OpenSim pelvis frame (m).
const HIP_IN_PELVIS: [f64; 2] = [-0.0707, -0.0661];
/// Knee centre in femur_r at knee angle 0 (m).
const KNEE_IN_FEMUR: [f64; 2] = [-0.004_499_856_517_536_011, -0.395_820_696_448_350_33];
/// Ankle centre in tibia_r (m).
const ANKLE_IN_TIBIA: [f64; 2] = [0.0, -0.43];
/// calcn_r origin in talus_r (m).
const CALCN_IN_TALUS: [f64; 2] = [-0.04877, -0.04195];
/// MTP joint centre in calcn_r (m).
const MTP_IN_CALCN: [f64; 2] = [0.1788, -0.002];

#[derive(Clone, Copy)]
enum OsimBody {
    Pelvis,
    Femur,
    Tibia,
    Calcn,
}

/// Knee-angle abscissae of the patellar moving-point splines (rad), as in the file.
#[allow(clippy::approx_constant)]
const PAT_X: [f64; 17] = [
    -2.0944, -1.99997, -1.5708, -1.45752, -1.39626, -1.0472, -0.698132, -0.526391, -0.349066,
    -0.174533, 0.0, 0.00017453, 0.00034907, 0.0279253, 0.0872665, 0.174533, 2.0944,
];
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

/// Raw data of one muscle, as in the .osim file.
struct RawMuscle {
    name: &'static str,
    osim_name: &'static str,
    f_max: f64,
    l_opt: f64,
    l_ts: f64,
    alpha: f64,
    points: &'static [(OsimBody, [f64; 2])],
    /// Patellar moving point (x and y spline ordinates over [`PAT_X`]) appended last, if any.
    patella: Option<(&'static [f64; 17], &'static [f64; 17])>,
}

use OsimBody::*;

const RAW: [RawMuscle; 9] = [
    RawMuscle {
        name: "iliopsoas",
        osim_name: "iliopsoas_r",
        f_max: 2342.0,
        l_opt: 0.1,
        l_ts: 0.16,
        alpha: 0.13962634,
        points: &[
            (Pelvis, [-0.0647, 0.0887]),
            (Pelvis, [-0.0238, -0.057]),
            (Pelvis, [-0.0288, -0.0805]),
            (Femur, [0.0016, -0.0507]),
            (Femur, [-0.0188, -0.0597]),
        ],
        patella: None,
    },
    RawMuscle {
        name: "rectus_femoris",
        osim_name: "rect_fem_r",
        f_max: 1169.0,
        l_opt: 0.114,
        l_ts: 0.31,
        alpha: 0.08726646,
        points: &[(Pelvis, [-0.0295, -0.0311])],
        patella: Some((&RF_PX, &RF_PY)),
    },
    RawMuscle {
        name: "vasti",
        osim_name: "vasti_r",
        f_max: 5000.0,
        l_opt: 0.087,
        l_ts: 0.136,
        alpha: 0.05235988,
        points: &[(Femur, [0.029, -0.1924]), (Femur, [0.0335, -0.2084])],
        patella: Some((&VA_PX, &VA_PY)),
    },
    RawMuscle {
        name: "gluteus_maximus",
        osim_name: "glut_max_r",
        f_max: 1944.0,
        l_opt: 0.147,
        l_ts: 0.127,
        alpha: 0.0,
        points: &[
            (Pelvis, [-0.1349, 0.0176]),
            (Pelvis, [-0.1376, -0.052]),
            (Femur, [-0.0426, -0.053]),
            (Femur, [-0.0156, -0.1016]),
        ],
        patella: None,
    },
    RawMuscle {
        name: "hamstrings",
        osim_name: "hamstrings_r",
        f_max: 2700.0,
        l_opt: 0.109,
        l_ts: 0.326,
        alpha: 0.0,
        points: &[
            (Pelvis, [-0.12596, -0.10257]),
            (Tibia, [-0.0301, -0.036]),
            (Tibia, [-0.0234, -0.0563]),
        ],
        patella: None,
    },
    RawMuscle {
        name: "biceps_femoris_sh",
        osim_name: "bifemsh_r",
        f_max: 804.0,
        l_opt: 0.173,
        l_ts: 0.089,
        alpha: 0.40142573,
        points: &[
            (Femur, [0.005, -0.2111]),
            (Tibia, [-0.0301, -0.036]),
            (Tibia, [-0.0234, -0.0563]),
        ],
        patella: None,
    },
    RawMuscle {
        name: "gastrocnemius",
        osim_name: "gastroc_r",
        f_max: 2500.0,
        l_opt: 0.06,
        l_ts: 0.39,
        alpha: 0.29670597,
        points: &[
            (Femur, [-0.019, -0.3929]),
            (Femur, [-0.03, -0.4022]),
            (Calcn, [0.0, 0.031]),
        ],
        patella: None,
    },
    RawMuscle {
        name: "soleus",
        osim_name: "soleus_r",
        f_max: 5137.0,
        l_opt: 0.05,
        l_ts: 0.25,
        alpha: 0.43633231,
        points: &[(Tibia, [-0.0024, -0.1533]), (Calcn, [0.0, 0.031])],
        patella: None,
    },
    RawMuscle {
        name: "tibialis_anterior",
        osim_name: "tib_ant_r",
        f_max: 3000.0,
        l_opt: 0.098,
        l_ts: 0.223,
        alpha: 0.08726646,
        points: &[
            (Tibia, [0.0179, -0.1624]),
            (Tibia, [0.0329, -0.3951]),
            (Calcn, [0.1166, 0.0178]),
        ],
        patella: None,
    },
];

/// Names of the nine muscles, in column order, and the OpenSim names they come from.
pub fn leg9_names() -> [(&'static str, &'static str); 9] {
    let mut out = [("", ""); 9];
    for (o, r) in out.iter_mut().zip(RAW.iter()) {
        *o = (r.name, r.osim_name);
    }
    out
}

/// How maximal isometric forces follow the subject.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceScaling {
    /// Keep the model's forces (OpenSim's Scale tool default).
    Unscaled,
    /// Multiply by `mass_ratio^(2/3)`: geometric similarity, force ∝ PCSA ∝ length² ∝ mass^(2/3).
    #[default]
    MassTwoThirds,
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

/// Model segment lengths (m): thigh, shank, foot.
pub fn model_segment_lengths() -> [f64; 3] {
    let mtp = [
        CALCN_IN_TALUS[0] + MTP_IN_CALCN[0],
        CALCN_IN_TALUS[1] + MTP_IN_CALCN[1],
    ];
    [norm(KNEE_IN_FEMUR), norm(ANKLE_IN_TIBIA), norm(mtp)]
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

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

/// Coordinates of `p` in a frame with origin `o` and x-axis along `axis` (unit not required).
fn to_segment(p: [f64; 2], o: [f64; 2], axis: [f64; 2]) -> [f64; 2] {
    let l = norm(axis);
    let u = [axis[0] / l, axis[1] / l];
    let d = [p[0] - o[0], p[1] - o[1]];
    [d[0] * u[0] + d[1] * u[1], -d[0] * u[1] + d[1] * u[0]]
}

/// Angle (rad) of each segment's x-axis relative to its OpenSim body frame:
/// `[thigh in femur, shank in tibia, foot in talus/calcn]`.
pub fn reference_axis_angles() -> [f64; 3] {
    let mtp = [
        CALCN_IN_TALUS[0] + MTP_IN_CALCN[0],
        CALCN_IN_TALUS[1] + MTP_IN_CALCN[1],
    ];
    [
        KNEE_IN_FEMUR[1].atan2(KNEE_IN_FEMUR[0]),
        ANKLE_IN_TIBIA[1].atan2(ANKLE_IN_TIBIA[0]),
        mtp[1].atan2(mtp[0]),
    ]
}

/// Linear interpolation of a patellar spline at `q` (OpenSim uses a cubic SimmSpline; the knots
/// are ≤ 0.35 rad apart around the effective angle, where the two differ by < 0.1 mm).
fn interp(xs: &[f64; 17], ys: &[f64; 17], q: f64) -> f64 {
    let i = xs.iter().position(|&x| x >= q).unwrap_or(16).clamp(1, 16);
    let t = (q - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + t * (ys[i] - ys[i - 1])
}

/// Unscaled points of raw muscle `r` in our segment frames.
fn segment_points(r: &RawMuscle) -> Vec<PathPoint> {
    let mtp = [
        CALCN_IN_TALUS[0] + MTP_IN_CALCN[0],
        CALCN_IN_TALUS[1] + MTP_IN_CALCN[1],
    ];
    let mut pts: Vec<PathPoint> = r
        .points
        .iter()
        .map(|&(b, p)| match b {
            Pelvis => PathPoint {
                body: PELVIS,
                local: [p[0] - HIP_IN_PELVIS[0], p[1] - HIP_IN_PELVIS[1]],
            },
            Femur => PathPoint {
                body: THIGH,
                local: to_segment(p, [0.0, 0.0], KNEE_IN_FEMUR),
            },
            Tibia => PathPoint {
                body: SHANK,
                local: to_segment(p, [0.0, 0.0], ANKLE_IN_TIBIA),
            },
            Calcn => PathPoint {
                body: FOOT,
                local: to_segment(
                    [p[0] + CALCN_IN_TALUS[0], p[1] + CALCN_IN_TALUS[1]],
                    [0.0, 0.0],
                    mtp,
                ),
            },
        })
        .collect();
    if let Some((px, py)) = r.patella {
        let p = [
            interp(&PAT_X, px, EFFECTIVE_KNEE_ANGLE),
            interp(&PAT_X, py, EFFECTIVE_KNEE_ANGLE),
        ];
        pts.push(PathPoint {
            body: SHANK,
            local: to_segment(p, [0.0, 0.0], ANKLE_IN_TIBIA),
        });
    }
    pts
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
    let [a_th, a_sh, a_ft] = reference_axis_angles();
    let femur = pelvis_angle + hip;
    let tibia = femur + knee;
    let calcn = tibia + ankle;
    let pelvis = BodyPose {
        origin: hip_position,
        angle: pelvis_angle,
    };
    let thigh = BodyPose {
        origin: hip_position,
        angle: femur + a_th,
    };
    let knee_pos = thigh.point([scale.thigh, 0.0]);
    let shank = BodyPose {
        origin: knee_pos,
        angle: tibia + a_sh,
    };
    let ankle_pos = shank.point([scale.shank, 0.0]);
    let foot = BodyPose {
        origin: ankle_pos,
        angle: calcn + a_ft,
    };
    [pelvis, thigh, shank, foot]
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
    for (field, v) in [
        ("thigh", scale.thigh),
        ("shank", scale.shank),
        ("foot", scale.foot),
        ("mass_ratio", scale.mass_ratio),
        ("specific_tension", scale.specific_tension),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(MuscleError::InvalidParameter {
                muscle: "leg9 scale".into(),
                field,
                value: v,
            });
        }
    }
    let model = model_segment_lengths();
    let ratio = [
        scale.thigh / model[0],
        scale.thigh / model[0],
        scale.shank / model[1],
        scale.foot / model[2],
    ];
    let unit = Leg9Scale::model();
    let ref_model = leg9_poses(&unit, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0);
    let ref_subject = leg9_poses(&scale, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0);
    let f_scale = match scale.force_scaling {
        ForceScaling::Unscaled => 1.0,
        ForceScaling::MassTwoThirds => scale.mass_ratio.powf(2.0 / 3.0),
    };
    let mut muscles = Vec::with_capacity(9);
    for r in RAW.iter() {
        let pts = segment_points(r);
        let path0 = MusclePath::new(r.name, pts.clone())?;
        let scaled: Vec<PathPoint> = pts
            .iter()
            .map(|p| PathPoint {
                body: p.body,
                local: [p.local[0] * ratio[p.body], p.local[1] * ratio[p.body]],
            })
            .collect();
        let path = MusclePath::new(r.name, scaled)?;
        let l0 = path0.length(&ref_model).map_err(|e| e.in_muscle(r.name))?;
        let l1 = path.length(&ref_subject).map_err(|e| e.in_muscle(r.name))?;
        let lr = l1 / l0;
        let f_max = r.f_max * f_scale;
        let hill = HillParams::new(f_max, r.l_opt * lr, r.l_ts * lr, r.alpha);
        hill.validate(r.name)?;
        let pcsa = f_max / scale.specific_tension;
        muscles.push(Muscle {
            name: r.name.to_string(),
            path,
            hill,
            pcsa,
            sigma_min: 0.0,
            sigma_max: f_max / pcsa,
        });
    }
    Ok(MuscleSet {
        body_names: ["pelvis", "thigh", "shank", "foot"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        joints: vec![
            Joint {
                name: "hip".into(),
                centre_body: THIGH,
                proximal: PELVIS,
                distal: vec![THIGH, SHANK, FOOT],
            },
            Joint {
                name: "knee".into(),
                centre_body: SHANK,
                proximal: THIGH,
                distal: vec![SHANK, FOOT],
            },
            Joint {
                name: "ankle".into(),
                centre_body: FOOT,
                proximal: SHANK,
                distal: vec![FOOT],
            },
        ],
        muscles,
    })
}

/// One raw table row: (OpenSim name, [F_max, l_opt, l_ts, α_opt], fixed points (body, x, y)).
pub type RawRow = (&'static str, [f64; 4], Vec<(&'static str, [f64; 2])>);

#[doc(hidden)]
/// Raw table access for the transcription test: (osim name, f_max, l_opt, l_ts, alpha,
/// [(osim body name, x, y)] of the fixed points in file order, excluding dropped conditional points).
pub fn raw_table() -> Vec<RawRow> {
    RAW.iter()
        .map(|r| {
            (
                r.osim_name,
                [r.f_max, r.l_opt, r.l_ts, r.alpha],
                r.points
                    .iter()
                    .map(|&(b, p)| {
                        let n = match b {
                            Pelvis => "pelvis",
                            Femur => "femur_r",
                            Tibia => "tibia_r",
                            Calcn => "calcn_r",
                        };
                        (n, p)
                    })
                    .collect(),
            )
        })
        .collect()
}
