//! What the built-in planar leg sets [`leg9`](mod@crate::leg9) and
//! [`leg23`](mod@crate::leg23) share: Delp et al. (1990)'s right-leg skeleton as distributed in
//! OpenSim's `gait10dof18musc.osim` and gait2392 (the two models have the same joint centres), the
//! conversion of OpenSim body-frame points into our segment frames, the pose of
//! `[pelvis, thigh, shank, foot]` from OpenSim joint angles, and the scaling of a raw muscle table
//! to a subject. Each set keeps its own muscle table, effective knee angle for the patellar points
//! and model mass, and its genuine differences (bilateral doubling, which conditional points its
//! table keeps, the pelvis-angle helper).
//!
//! Frames, the reference pose and the scaling rules are documented in [`leg9`](mod@crate::leg9)
//! (# Frames, # Scaling); the joint-centre values below are those quoted there (knee: the
//! `knee_r` spline translation at 0 flexion, evaluated with OpenSim 4.6 by
//! `tools/golden/muscle_leg9_opensim.py` and `tools/golden/muscle_leg23_opensim.py`).

use crate::hill::HillParams;
use crate::path::{BodyPose, MusclePath, PathPoint};
use crate::set::{Joint, Muscle, MuscleSet};
use crate::MuscleError;

/// Body index of the pelvis.
pub const PELVIS: usize = 0;
/// Body index of the thigh.
pub const THIGH: usize = 1;
/// Body index of the shank.
pub const SHANK: usize = 2;
/// Body index of the foot.
pub const FOOT: usize = 3;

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

/// Knee-angle abscissae of the patellar moving-point splines (rad), as in both source files (the
/// same for every muscle with a moving point).
#[allow(clippy::approx_constant)]
pub(crate) const PAT_X: [f64; 17] = [
    -2.0944, -1.99997, -1.5708, -1.45752, -1.39626, -1.0472, -0.698132, -0.526391, -0.349066,
    -0.174533, 0.0, 0.00017453, 0.00034907, 0.0279253, 0.0872665, 0.174533, 2.0944,
];

/// OpenSim body a raw point is given in.
#[derive(Clone, Copy)]
pub(crate) enum OsimBody {
    Pelvis,
    Femur,
    Tibia,
    Calcn,
}

impl OsimBody {
    /// The body's name in the .osim file.
    fn osim_name(self) -> &'static str {
        match self {
            OsimBody::Pelvis => "pelvis",
            OsimBody::Femur => "femur_r",
            OsimBody::Tibia => "tibia_r",
            OsimBody::Calcn => "calcn_r",
        }
    }
}

/// Raw data of one muscle, as in the .osim file.
pub(crate) struct RawMuscle {
    pub name: &'static str,
    pub osim_name: &'static str,
    pub f_max: f64,
    pub l_opt: f64,
    pub l_ts: f64,
    pub alpha: f64,
    pub points: &'static [(OsimBody, [f64; 2])],
    /// Patellar moving point (x and y spline ordinates over [`PAT_X`]) appended last, if any.
    pub patella: Option<(&'static [f64; 17], &'static [f64; 17])>,
}

impl RawMuscle {
    /// A table row: names, `[F_max (N), l_opt (m), l_ts (m), α_opt (rad)]`, the fixed points in
    /// file order and the patellar spline ordinates.
    pub const fn new(
        name: &'static str,
        osim_name: &'static str,
        [f_max, l_opt, l_ts, alpha]: [f64; 4],
        points: &'static [(OsimBody, [f64; 2])],
        patella: Option<(&'static [f64; 17], &'static [f64; 17])>,
    ) -> Self {
        Self {
            name,
            osim_name,
            f_max,
            l_opt,
            l_ts,
            alpha,
            points,
            patella,
        }
    }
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

/// Subject dimensions and force rules common to both sets' scale structs.
pub(crate) struct Dims {
    /// Thigh, shank, foot lengths (m).
    pub thigh: f64,
    pub shank: f64,
    pub foot: f64,
    /// Subject mass / model mass.
    pub mass_ratio: f64,
    pub force_scaling: ForceScaling,
    /// Pa.
    pub specific_tension: f64,
    /// Force elements per muscle (1, or 2 for a left + right pair): multiplies F_max and PCSA.
    pub sides: f64,
}

/// One raw table row: (OpenSim name, [F_max, l_opt, l_ts, α_opt], fixed points (body, x, y)).
pub type RawRow = (&'static str, [f64; 4], Vec<(&'static str, [f64; 2])>);

fn mtp_in_talus() -> [f64; 2] {
    [
        CALCN_IN_TALUS[0] + MTP_IN_CALCN[0],
        CALCN_IN_TALUS[1] + MTP_IN_CALCN[1],
    ]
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

/// Model segment lengths (m): thigh (hip → knee centre), shank (knee → ankle centre), foot
/// (ankle → MTP joint centre).
pub fn model_segment_lengths() -> [f64; 3] {
    [
        norm(KNEE_IN_FEMUR),
        norm(ANKLE_IN_TIBIA),
        norm(mtp_in_talus()),
    ]
}

/// Angle (rad) of each segment's x-axis relative to its OpenSim body frame:
/// `[thigh in femur, shank in tibia, foot in talus/calcn]`.
pub fn reference_axis_angles() -> [f64; 3] {
    let mtp = mtp_in_talus();
    [
        KNEE_IN_FEMUR[1].atan2(KNEE_IN_FEMUR[0]),
        ANKLE_IN_TIBIA[1].atan2(ANKLE_IN_TIBIA[0]),
        mtp[1].atan2(mtp[0]),
    ]
}

/// Linear interpolation of a patellar spline at `q` (OpenSim uses a cubic SimmSpline; around the
/// effective angles of both sets the knots are 0.17–0.35 rad apart and the two differ by
/// < 0.1 mm).
fn interp(xs: &[f64; 17], ys: &[f64; 17], q: f64) -> f64 {
    let i = xs.iter().position(|&x| x >= q).unwrap_or(16).clamp(1, 16);
    let t = (q - xs[i - 1]) / (xs[i] - xs[i - 1]);
    ys[i - 1] + t * (ys[i] - ys[i - 1])
}

/// Unscaled points of raw muscle `r` in our segment frames, the patellar point (if any) frozen at
/// knee angle `effective_knee` (rad, OpenSim convention).
fn segment_points(r: &RawMuscle, effective_knee: f64) -> Vec<PathPoint> {
    let mtp = mtp_in_talus();
    let mut pts: Vec<PathPoint> = r
        .points
        .iter()
        .map(|&(b, p)| match b {
            OsimBody::Pelvis => PathPoint {
                body: PELVIS,
                local: [p[0] - HIP_IN_PELVIS[0], p[1] - HIP_IN_PELVIS[1]],
            },
            OsimBody::Femur => PathPoint {
                body: THIGH,
                local: to_segment(p, [0.0, 0.0], KNEE_IN_FEMUR),
            },
            OsimBody::Tibia => PathPoint {
                body: SHANK,
                local: to_segment(p, [0.0, 0.0], ANKLE_IN_TIBIA),
            },
            OsimBody::Calcn => PathPoint {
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
            interp(&PAT_X, px, effective_knee),
            interp(&PAT_X, py, effective_knee),
        ];
        pts.push(PathPoint {
            body: SHANK,
            local: to_segment(p, [0.0, 0.0], ANKLE_IN_TIBIA),
        });
    }
    pts
}

/// Poses of `[pelvis, thigh, shank, foot]` for OpenSim-convention joint angles (rad), segment
/// lengths `thigh` and `shank` (m); see `leg9_poses` / `leg23_poses`.
pub(crate) fn poses(
    thigh_length: f64,
    shank_length: f64,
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
    let knee_pos = thigh.point([thigh_length, 0.0]);
    let shank = BodyPose {
        origin: knee_pos,
        angle: tibia + a_sh,
    };
    let ankle_pos = shank.point([shank_length, 0.0]);
    let foot = BodyPose {
        origin: ankle_pos,
        angle: calcn + a_ft,
    };
    [pelvis, thigh, shank, foot]
}

/// `(name, OpenSim name)` of each row of `raw`.
pub(crate) fn names<const N: usize>(raw: &[RawMuscle; N]) -> [(&'static str, &'static str); N] {
    let mut out = [("", ""); N];
    for (o, r) in out.iter_mut().zip(raw.iter()) {
        *o = (r.name, r.osim_name);
    }
    out
}

/// The rows of `raw` for the transcription tests (fixed points with their OpenSim body names).
pub(crate) fn raw_rows(raw: &[RawMuscle]) -> Vec<RawRow> {
    raw.iter()
        .map(|r| {
            (
                r.osim_name,
                [r.f_max, r.l_opt, r.l_ts, r.alpha],
                r.points.iter().map(|&(b, p)| (b.osim_name(), p)).collect(),
            )
        })
        .collect()
}

/// Build the set of the muscles of `raw` scaled to `dims`, patellar points frozen at
/// `effective_knee` (rad). Bodies `[pelvis, thigh, shank, foot]`; joints `hip` (centre = thigh
/// origin; distal thigh, shank, foot), `knee` (shank origin; shank, foot), `ankle` (foot origin;
/// foot). `label` names the scale in errors (e.g. `"leg9 scale"`).
///
/// # Errors
/// [`MuscleError::InvalidParameter`] for non-positive or non-finite dimensions.
pub(crate) fn build(
    label: &str,
    raw: &[RawMuscle],
    effective_knee: f64,
    dims: &Dims,
) -> Result<MuscleSet, MuscleError> {
    for (field, v) in [
        ("thigh", dims.thigh),
        ("shank", dims.shank),
        ("foot", dims.foot),
        ("mass_ratio", dims.mass_ratio),
        ("specific_tension", dims.specific_tension),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(MuscleError::InvalidParameter {
                muscle: label.into(),
                field,
                value: v,
            });
        }
    }
    let model = model_segment_lengths();
    let ratio = [
        dims.thigh / model[0],
        dims.thigh / model[0],
        dims.shank / model[1],
        dims.foot / model[2],
    ];
    let ref_model = poses(model[0], model[1], [0.0, 0.0], 0.0, 0.0, 0.0, 0.0);
    let ref_subject = poses(dims.thigh, dims.shank, [0.0, 0.0], 0.0, 0.0, 0.0, 0.0);
    let f_scale = dims.sides
        * match dims.force_scaling {
            ForceScaling::Unscaled => 1.0,
            ForceScaling::MassTwoThirds => dims.mass_ratio.powf(2.0 / 3.0),
        };
    let mut muscles = Vec::with_capacity(raw.len());
    for r in raw {
        let pts = segment_points(r, effective_knee);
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
        let pcsa = f_max / dims.specific_tension;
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
