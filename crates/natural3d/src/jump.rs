//! Whole-body pipeline of body44 on a C3D trial with the Helen Hayes full-body marker set and two
//! force plates: the vertical jump of `../shared/data/jump/vertical_jump_sample_jump2.c3d`.
//!
//! ## Landmark mapping (markers → body44's points and vectors)
//! Lab axes of the file (x right, y forward, z up, mm) are turned into body44's ground axes
//! (X forward, Y up, Z right) by the cyclic permutation `(x, y, z) → (y, z, x)` (a proper
//! rotation) and metres. Repeated 4-character labels are told apart by their descriptions
//! ([`JumpMarkers`]); only physical markers are used, none of the `V*` virtual points.
//!
//! | body44 point | from |
//! |---|---|
//! | hip centres | Bell, Pedersen & Brand (1990) from RASI, LASI, VSAC |
//! | root origin (lower torso) | mid-point of the hip centres |
//! | knee / ankle centres | mid-points of the lateral and medial epicondyle / malleolus markers (both are in the dynamic trial) |
//! | heel, toe | RHEE/LHEE, R.TO/L.TO |
//! | T12–L1 | fixed in the pelvis, on its y axis, `lower_torso` above the root origin; `lower_torso` = de Leva's (lower + middle trunk) / (lower + middle + upper trunk) fraction of the mean mid-hip → mid-shoulder distance (**assumption**: no trunk markers besides the shoulders) |
//! | C7–T1 | mid-point of RSHO and LSHO (acromion markers) |
//! | shoulder centres | acromion markers moved 0.05 m down the upper-torso axis (**assumption**) |
//! | elbow, wrist centres | RELB/LELB, RWRI/LWRI markers (single markers: no medial offset) |
//! | neck–head joint | fixed in the head frame (THEA, FHEA, RHEA) at the trial mean of the point one third of the way from C7–T1 to THEA (de Leva's neck = lower third of head + neck) |
//! | vertex | THEA |
//!
//! Segment frames: pelvis from ASIS and sacrum (x anterior, y up, z right); thigh and shank with
//! y from distal to proximal centre and z towards the lateral (right leg) / medial (left leg)
//! epicondyle or malleolus, i.e. always to the right; foot x heel → toe; upper torso y from T12–L1
//! to C7–T1, z from LSHO to RSHO made orthogonal; neck y from C7–T1 to the neck–head joint, z
//! from the head; head z = (FHEA − RHEA) × (THEA − RHEA) normalised. With one marker per arm
//! joint, humeral axial rotation, forearm pronation and the wrist angles are **not observable**:
//! the upper arm's z axis follows the upper torso's, the forearm's follows the upper arm's and the
//! hand moves with the forearm (those angles stay near 0).
//!
//! ## Steps (seed 002 §4)
//! Markers low-pass filtered (zero-lag Butterworth), landmarks built, made consistent
//! (`myodyn_kinematics::make_consistent`: constant segment lengths, rigid pelvis + hip centres + T12–L1,
//! rigid head + neck–head joint, rigid feet; the shoulder girdle is not rigid, so the acromion
//! markers are not constrained to each other), segment frames → Cardan angles (z–x–y), locked angles
//! (T12–L1 θ3, knee θ2 θ3, ankle θ3) set to their trial means, angles differentiated (5-point
//! central differences), natural coordinates rebuilt (all constraints hold), inverse dynamics per
//! frame with the measured ground reactions: plate 1 on the left foot, plate 2 on the right,
//! forces from `myodyn_mocap::c3d::platform` with the flight-phase offset removed.
//!
//! ## Body mass
//! Neither mass nor height is stored in the file. Unless given, the mass follows from
//! impulse–momentum between the lowest point of the countermovement (whole-body COM velocity 0;
//! the COM from the model's mass *fractions*, which do not depend on the mass) and take-off:
//! `m = J / (g (t_to − t_low) + v_to)`, `J = ∫ F_z dt` of both plates (offset removed), with the
//! take-off velocity from the flight time `v_to = g t_flight / 2` (**assumption**: COM at the same
//! height at take-off and landing). Take-off and landing come from the file's events if present,
//! else from the plates (total F_z below / above the contact threshold).

use crate::body44::{body44_with_geometry, hjc_local, pelvis_frame, Body44Geometry, LegGeometry};
use crate::error::{Natural3dError, Result};
use crate::inverse::{inverse_dynamics, Data, ExternalLoad};
use crate::model::Model;
use crate::pipeline::{
    clean_marker_column, frame_xz, frame_yz, lowpass_xyz, peak_moments_per_kg,
    push_residual_columns, record_joint, record_residual, spread, unwrap_and_differentiate,
    write_summary, write_tables, FrameKinematics, Tables,
};
use crate::rot::Sequence;
use myodyn_mocap::c3d::{self, C3d};
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// A marker chosen by label and, for repeated labels, description.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerRef {
    /// 4-character label.
    pub label: String,
    /// Description (`POINT:DESCRIPTIONS`) that picks one of several markers with the label.
    pub description: Option<String>,
}

fn mref(l: &str, d: Option<&str>) -> MarkerRef {
    MarkerRef {
        label: l.into(),
        description: d.map(String::from),
    }
}

/// Helen Hayes full-body marker labels (defaults: Motion Analysis' Sample_Jump2 naming).
#[derive(Clone, Debug, PartialEq)]
pub struct JumpMarkers {
    /// RASI, LASI, VSAC.
    pub pelvis: [MarkerRef; 3],
    /// Per side (right, left): lateral knee, medial knee, lateral ankle, medial ankle, heel, toe.
    pub legs: [[MarkerRef; 6]; 2],
    /// Per side: shoulder (acromion), elbow, wrist.
    pub arms: [[MarkerRef; 3]; 2],
    /// Top, front, rear of the head.
    pub head: [MarkerRef; 3],
}

impl Default for JumpMarkers {
    fn default() -> Self {
        let leg = |p: &str, n: &str| {
            [
                mref(&format!("{p}KNE"), Some(&format!("{n}.Knee"))),
                mref(&format!("{p}KNE"), Some(&format!("{n}.Knee.Medial"))),
                mref(&format!("{p}ANK"), Some(&format!("{n}.Ankle"))),
                mref(&format!("{p}ANK"), Some(&format!("{n}.Ankle.Medial"))),
                mref(&format!("{p}HEE"), None),
                mref(&format!("{p}.TO"), None),
            ]
        };
        let arm = |p: &str| {
            [
                mref(&format!("{p}SHO"), None),
                mref(&format!("{p}ELB"), None),
                mref(&format!("{p}WRI"), None),
            ]
        };
        JumpMarkers {
            pelvis: [mref("RASI", None), mref("LASI", None), mref("VSAC", None)],
            legs: [leg("R", "R"), leg("L", "L")],
            arms: [arm("R"), arm("L")],
            head: [mref("THEA", None), mref("FHEA", None), mref("RHEA", None)],
        }
    }
}

/// Options of [`run_jump`].
#[derive(Clone, Debug, PartialEq)]
pub struct JumpOptions {
    /// Marker labels.
    pub markers: JumpMarkers,
    /// Body mass (kg); `None`: estimated by impulse–momentum (module docs).
    pub mass_kg: Option<f64>,
    /// Marker low-pass cut-off (Hz).
    pub marker_cutoff_hz: f64,
    /// Ground-reaction low-pass cut-off (Hz), before resampling at the marker times.
    pub grf_cutoff_hz: f64,
    /// Butterworth order of each pass.
    pub order: usize,
    /// A foot is loaded when its plate's vertical force exceeds this (N).
    pub contact_threshold_n: f64,
    /// Plate offset window (s, file time): the flight phase.
    pub offset_window_s: (f64, f64),
    /// Plate index (0-based) under the right and the left foot.
    pub plate_of_foot: [usize; 2],
    /// Linear solver of the kinematic-consistency step (default: the fast Schur route; the
    /// dense pseudo-inverse reference is kept for comparisons).
    pub consistency_solver: myodyn_kinematics::ConsistencySolver,
}

impl Default for JumpOptions {
    fn default() -> Self {
        JumpOptions {
            markers: JumpMarkers::default(),
            mass_kg: None,
            marker_cutoff_hz: 6.0,
            grf_cutoff_hz: 6.0,
            order: 2,
            contact_threshold_n: 20.0,
            offset_window_s: (0.70, 1.18),
            plate_of_foot: [1, 0],
            consistency_solver: myodyn_kinematics::ConsistencySolver::default(),
        }
    }
}

/// Results of [`run_jump`].
#[derive(Clone, Debug)]
pub struct JumpResult {
    /// The subject's body44 (16 bodies, 44 DOF).
    pub model: Model,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Moment columns `<joint>_<axis>` (15 joints × 3 axes).
    pub moment_columns: Vec<String>,
    /// `moments[column][frame]` (N·m), signs of the module docs of [`crate::body44`] and
    /// [`JumpResult::sign_notes`].
    pub moments: Vec<Vec<f64>>,
    /// Reaction columns `<joint>_fx/_fy/_fz` (force on the distal segment, ground axes X
    /// forward, Y up, Z right) and `lower_torso_residual_fx..mz`.
    pub reaction_columns: Vec<String>,
    /// `reactions[column][frame]` (N, N·m for the residual moment).
    pub reactions: Vec<Vec<f64>>,
    /// Angle columns (`<joint>_<axis>_deg`, same signs as the moments).
    pub angle_columns: Vec<String>,
    /// `angles[column][frame]` (deg).
    pub angles: Vec<Vec<f64>>,
    /// Largest range over the trial of a constrained landmark distance, measured (m).
    pub length_variation_before: f64,
    /// The same for the model's points (m).
    pub length_variation_after: f64,
    /// Body mass (kg) and where it came from.
    pub mass_kg: f64,
    /// `"given"` or `"impulse-momentum ..."`.
    pub mass_source: String,
    /// Take-off and landing times (s).
    pub take_off_landing_s: (f64, f64),
    /// Time of the lowest COM point before take-off (s).
    pub lowest_com_s: f64,
    /// Estimated stature (m): sum of the model's vertical segment lengths plus the ankle height.
    pub height_estimate_m: f64,
    /// Sign conventions of the moment columns, one line per group.
    pub sign_notes: Vec<String>,
    /// Source file.
    pub source: PathBuf,
    /// Plausibility of the foot markers, right then left.
    pub foot_checks: [FootMarkerCheck; 2],
    /// The kinematically consistent landmarks, `[landmark][frame]` (m, the ground axes of the
    /// moments and reactions), in the module's landmark order.
    pub consistent_landmarks: Vec<Vec<[f64; 3]>>,
    /// Frames (summed over the independent groups) where the consistency step fell back to the
    /// dense reference solver.
    pub consistency_fallback_frames: usize,
    /// The consistency step's inputs, one problem per independent group (pelvis + legs, C7 +
    /// head, each arm), as solved: re-run with [`myodyn_kinematics::ConsistencyProblem::solve`].
    pub consistency_problems: Vec<myodyn_kinematics::ConsistencyProblem<3>>,
}

/// Whether one side's heel/toe markers can be on a foot (a marker that goes below the floor, or
/// a shank–foot angle that stays fixed while the knee flexes, cannot). In
/// `vertical_jump_sample_jump2.c3d` the right side fails: R.TO reaches ~20 mm below the floor and
/// RHEE/R.TO move with the shank, so that trial's right ankle angles and right-foot orientation
/// are not trustworthy (its ankle torque still uses the measured centre of pressure).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootMarkerCheck {
    /// Lowest height of the toe marker above the floor (ground Y = 0), m.
    pub toe_min_height_m: f64,
    /// Range over the trial of the 3D angle between shank (knee → ankle centre) and foot
    /// (ankle centre → toe marker), rad.
    pub ankle_angle_range_rad: f64,
    /// Range of the 3D angle between thigh (hip → knee centre) and shank, rad.
    pub knee_angle_range_rad: f64,
}

impl FootMarkerCheck {
    /// True unless the toe marker goes below −5 mm or the knee moves by more than 0.5 rad while
    /// the shank–foot angle moves by less than 0.1 rad.
    pub fn plausible(&self) -> bool {
        self.toe_min_height_m >= -0.005 && !(self.knee_angle_range_rad > 0.5 && self.ankle_angle_range_rad < 0.1)
    }
}

fn g2m(p: [f64; 3]) -> Vector3<f64> {
    // lab (x right, y forward, z up) → model ground (X forward, Y up, Z right)
    Vector3::new(p[1], p[2], p[0])
}

fn find(c: &C3d, m: &MarkerRef) -> Result<usize> {
    let cands: Vec<usize> = c.points_labelled(&m.label);
    let err = |reason: String| Natural3dError::Marker {
        file: c.source.clone(),
        marker: m.label.clone(),
        frame: usize::MAX,
        reason,
    };
    match (&m.description, cands.len()) {
        (_, 0) => Err(err(format!(
            "no marker with this label; labels: {}",
            c.point_labels.join(", ")
        ))),
        (None, 1) => Ok(cands[0]),
        (None, n) => Err(err(format!(
            "label appears {n} times; give its description"
        ))),
        (Some(d), _) => cands
            .iter()
            .copied()
            .find(|&i| {
                c.point_descriptions
                    .get(i)
                    .is_some_and(|x| x.trim().eq_ignore_ascii_case(d))
            })
            .ok_or_else(|| {
                err(format!(
                    "no marker described '{d}'; descriptions: {}",
                    cands
                        .iter()
                        .map(|&i| c.point_descriptions.get(i).cloned().unwrap_or_default())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            }),
    }
}

/// Gap-filled, filtered trajectory (model axes, m) of marker `i`.
fn trajectory(
    c: &C3d,
    ms: &myodyn_mocap::MarkerSet,
    i: usize,
    opts: &JumpOptions,
) -> Result<Vec<Vector3<f64>>> {
    let nf = ms.n_frames();
    let mut cols = [vec![0.0; nf], vec![0.0; nf], vec![0.0; nf]];
    for (f, p) in ms.positions[i].iter().enumerate() {
        let v = g2m(*p);
        for a in 0..3 {
            cols[a][f] = v[a];
        }
    }
    for col in cols.iter_mut() {
        clean_marker_column(
            col,
            ms.rate_hz,
            Some((opts.marker_cutoff_hz, opts.order)),
            &c.source,
            &c.point_labels[i],
            "missing sample that cannot be interpolated (gap at an end or longer than 0.25 s)",
        )?;
    }
    Ok((0..nf)
        .map(|f| Vector3::new(cols[0][f], cols[1][f], cols[2][f]))
        .collect())
}

/// Foot frame: x heel → toe, z normal to the plane of heel, toe and ankle centre.
fn foot_frame(heel: Vector3<f64>, toe: Vector3<f64>, ajc: Vector3<f64>) -> Matrix3<f64> {
    frame_xz(heel, toe, ajc)
}

/// Head frame: x rear → front, z = (front − rear) × (top − rear) normalised.
fn head_frame(top: Vector3<f64>, front: Vector3<f64>, rear: Vector3<f64>) -> Matrix3<f64> {
    frame_xz(rear, front, top)
}

/// Landmark indices.
mod lmk {
    pub const RASI: usize = 0;
    pub const LASI: usize = 1;
    pub const SACR: usize = 2;
    pub const T12: usize = 3;
    pub const C7: usize = 4;
    pub const HN: usize = 5;
    pub const THEA: usize = 6;
    pub const FHEA: usize = 7;
    pub const RHEA: usize = 8;
    /// Per leg (base 9 + 7 s): HJC, KJC, AJC, HEEL, TOE, KLAT, ALAT.
    pub fn leg(s: usize, k: usize) -> usize {
        9 + 7 * s + k
    }
    /// Per arm (base 23 + 3 s): SJC, EJC, WJC.
    pub fn arm(s: usize, k: usize) -> usize {
        23 + 3 * s + k
    }
    pub const N: usize = 29;
}

/// The names of [`JumpResult::consistent_landmarks`], in their order (`R`/`L` prefix per side),
/// and the lines of a stick figure between them (index pairs): the pelvis triangle, the hip
/// centres and T12, T12–C7–neck/head point, the head triangle, per leg hip → knee → ankle →
/// heel → toe → ankle, per arm C7 → shoulder → elbow → wrist.
pub fn stick_figure_lines() -> (Vec<String>, Vec<(usize, usize)>) {
    use lmk::*;
    let mut names: Vec<String> = ["RASI", "LASI", "SACR", "T12", "C7", "HN", "THEA", "FHEA", "RHEA"].iter().map(|s| s.to_string()).collect();
    for side in ["R", "L"] {
        for k in ["HJC", "KJC", "AJC", "HEEL", "TOE", "KLAT", "ALAT"] {
            names.push(format!("{side}{k}"));
        }
    }
    for side in ["R", "L"] {
        for k in ["SJC", "EJC", "WJC"] {
            names.push(format!("{side}{k}"));
        }
    }
    debug_assert_eq!(names.len(), N);
    let mut lines = vec![(RASI, LASI), (LASI, SACR), (SACR, RASI), (leg(0, 0), leg(1, 0)), (T12, leg(0, 0)), (T12, leg(1, 0)), (T12, C7), (C7, HN), (THEA, FHEA), (FHEA, RHEA), (RHEA, THEA)];
    for s in 0..2 {
        lines.extend([(leg(s, 0), leg(s, 1)), (leg(s, 1), leg(s, 2)), (leg(s, 2), leg(s, 3)), (leg(s, 3), leg(s, 4)), (leg(s, 4), leg(s, 2))]);
        lines.extend([(C7, arm(s, 0)), (arm(s, 0), arm(s, 1)), (arm(s, 1), arm(s, 2))]);
    }
    (names, lines)
}

/// Runs body44 (16 segments, 44 DOF) on a full-body C3D trial with two force plates (the
/// vertical jump of the data set): landmarks → consistent kinematics → net torques about every
/// joint's anatomical axes and all reaction forces. See the module docs.
///
/// # Errors
/// Unreadable file, missing / ambiguous markers (label, description), unfillable gaps (frame),
/// fewer than two plates, an empty offset window, no flight phase when the mass must be
/// estimated, a singular frame.
pub fn run_jump(c3d_path: &Path, opts: &JumpOptions) -> Result<JumpResult> {
    use lmk::*;
    let c = c3d::read(c3d_path)?;
    let ms = c.to_marker_set()?;
    let nf = ms.n_frames();
    if nf < 10 {
        return Err(Natural3dError::Marker {
            file: c.source.clone(),
            marker: "-".into(),
            frame: usize::MAX,
            reason: format!("{nf} frames; need at least 10"),
        });
    }
    let mk = &opts.markers;
    let tr =
        |m: &MarkerRef| -> Result<Vec<Vector3<f64>>> { trajectory(&c, &ms, find(&c, m)?, opts) };
    let pel = [tr(&mk.pelvis[0])?, tr(&mk.pelvis[1])?, tr(&mk.pelvis[2])?];
    let head = [tr(&mk.head[0])?, tr(&mk.head[1])?, tr(&mk.head[2])?];
    let mut legs = Vec::new();
    let mut arms = Vec::new();
    for s in 0..2 {
        legs.push(
            mk.legs[s]
                .iter()
                .map(tr)
                .collect::<Result<Vec<Vec<Vector3<f64>>>>>()?,
        );
        arms.push(
            mk.arms[s]
                .iter()
                .map(tr)
                .collect::<Result<Vec<Vec<Vector3<f64>>>>>()?,
        );
    }
    // ---- plausibility of the foot markers ----
    let foot_checks: [FootMarkerCheck; 2] = std::array::from_fn(|s| {
        let l = &legs[s];
        let angle = |a: Vector3<f64>, b: Vector3<f64>| a.angle(&b);
        let (mut amin, mut amax, mut kmin, mut kmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
        let mut toe_min = f64::INFINITY;
        for f in 0..nf {
            let (rp, o, w) = pelvis_frame(pel[0][f], pel[1][f], pel[2][f]);
            let hip = o + rp * hjc_local(w)[s];
            let (knee, ankle, toe) = (0.5 * (l[0][f] + l[1][f]), 0.5 * (l[2][f] + l[3][f]), l[5][f]);
            let a = angle(ankle - knee, toe - ankle);
            let k = angle(knee - hip, ankle - knee);
            amin = amin.min(a);
            amax = amax.max(a);
            kmin = kmin.min(k);
            kmax = kmax.max(k);
            toe_min = toe_min.min(toe.y);
        }
        FootMarkerCheck { toe_min_height_m: toe_min, ankle_angle_range_rad: amax - amin, knee_angle_range_rad: kmax - kmin }
    });
    // ---- raw landmarks ----
    let mut lm = vec![vec![[0.0; 3]; nf]; N];
    let put = |lm: &mut Vec<Vec<[f64; 3]>>, i: usize, f: usize, p: Vector3<f64>| {
        lm[i][f] = [p.x, p.y, p.z];
    };
    let lt_len = {
        let (ul, ll) = (
            crate::anthropometry::UPPER_TRUNK.length_m,
            crate::anthropometry::LOWER_TRUNK.length_m
                + crate::anthropometry::MIDDLE_TRUNK.length_m,
        );
        ll / (ul + ll)
    };
    // mean mid-hip → mid-shoulder distance sets the T12 position in the pelvis
    let mut hip_sh = 0.0;
    for f in 0..nf {
        let (rp, o, w) = pelvis_frame(pel[0][f], pel[1][f], pel[2][f]);
        let hj = hjc_local(w);
        let mid_hip = o + rp * (0.5 * (hj[0] + hj[1]));
        let c7 = 0.5 * (arms[0][0][f] + arms[1][0][f]);
        hip_sh += (c7 - mid_hip).norm() / nf as f64;
    }
    let lower_torso = lt_len * hip_sh;
    // neck–head point in the head frame (trial mean of C7 + (THEA − C7)/3)
    let mut hn_local = Vector3::zeros();
    for f in 0..nf {
        let c7 = 0.5 * (arms[0][0][f] + arms[1][0][f]);
        let hn = c7 + (head[0][f] - c7) / 3.0;
        let rh = head_frame(head[0][f], head[1][f], head[2][f]);
        hn_local += rh.transpose() * (hn - head[2][f]) / nf as f64;
    }
    for f in 0..nf {
        let (rp, o, w) = pelvis_frame(pel[0][f], pel[1][f], pel[2][f]);
        let hj = hjc_local(w);
        let mid_hip = o + rp * (0.5 * (hj[0] + hj[1]));
        put(&mut lm, RASI, f, pel[0][f]);
        put(&mut lm, LASI, f, pel[1][f]);
        put(&mut lm, SACR, f, pel[2][f]);
        put(&mut lm, T12, f, mid_hip + rp.column(1) * lower_torso);
        let c7 = 0.5 * (arms[0][0][f] + arms[1][0][f]);
        put(&mut lm, C7, f, c7);
        let rh = head_frame(head[0][f], head[1][f], head[2][f]);
        put(&mut lm, HN, f, head[2][f] + rh * hn_local);
        put(&mut lm, THEA, f, head[0][f]);
        put(&mut lm, FHEA, f, head[1][f]);
        put(&mut lm, RHEA, f, head[2][f]);
        let trunk_up = (c7 - (mid_hip + rp.column(1) * lower_torso)).normalize();
        for s in 0..2 {
            let l = &legs[s];
            put(&mut lm, leg(s, 0), f, o + rp * hj[s]);
            put(&mut lm, leg(s, 1), f, 0.5 * (l[0][f] + l[1][f]));
            put(&mut lm, leg(s, 2), f, 0.5 * (l[2][f] + l[3][f]));
            put(&mut lm, leg(s, 3), f, l[4][f]);
            put(&mut lm, leg(s, 4), f, l[5][f]);
            put(&mut lm, leg(s, 5), f, l[0][f]);
            put(&mut lm, leg(s, 6), f, l[2][f]);
            let a = &arms[s];
            put(&mut lm, arm(s, 0), f, a[0][f] - trunk_up * 0.05);
            put(&mut lm, arm(s, 1), f, a[1][f]);
            put(&mut lm, arm(s, 2), f, a[2][f]);
        }
    }
    // ---- kinematic consistency ----
    use myodyn_kinematics::{make_consistent, ConsistencyOptions, Link, RigidBody};
    // independent groups (solved separately: the cost of the solver grows with the cube of the
    // number of points): pelvis + legs, C7 + head, each arm. T12–C7 is not constrained here (the
    // model keeps it constant anyway: the natural coordinates are rebuilt from angles).
    let mut groups: Vec<(Vec<Link>, Vec<RigidBody>)> = vec![
        (
            Vec::new(),
            vec![RigidBody {
                points: vec![RASI, LASI, SACR, T12, leg(0, 0), leg(1, 0)],
            }],
        ),
        (
            vec![Link::new(C7, HN)],
            vec![RigidBody {
                points: vec![HN, THEA, FHEA, RHEA],
            }],
        ),
    ];
    for s in 0..2 {
        let (h, k, a) = (leg(s, 0), leg(s, 1), leg(s, 2));
        groups[0].0.extend([
            Link::new(h, k),
            Link::new(k, a),
            Link::new(h, leg(s, 5)),
            Link::new(k, leg(s, 5)),
            Link::new(k, leg(s, 6)),
            Link::new(a, leg(s, 6)),
        ]);
        groups[0].1.push(RigidBody {
            points: vec![a, leg(s, 3), leg(s, 4)],
        });
        groups.push((
            vec![
                Link::new(arm(s, 0), arm(s, 1)),
                Link::new(arm(s, 1), arm(s, 2)),
            ],
            Vec::new(),
        ));
    }
    // 1e-10 m is far below marker noise; the model's own lengths are exact anyway (rebuilt from angles)
    let copts = ConsistencyOptions {
        tolerance: 1e-10,
        solver: opts.consistency_solver,
        ..ConsistencyOptions::default()
    };
    let mut fallback_frames = 0;
    let mut problems = Vec::with_capacity(groups.len());
    let mut consistent = lm.clone();
    let mut before = 0.0f64;
    for (links, bodies) in &groups {
        let mut pts: Vec<usize> = links
            .iter()
            .flat_map(|l| [l.a, l.b])
            .chain(bodies.iter().flat_map(|b| b.points.iter().copied()))
            .collect();
        pts.sort_unstable();
        pts.dedup();
        let loc = |g: usize| pts.iter().position(|&x| x == g).unwrap_or(0);
        let sub: Vec<Vec<[f64; 3]>> = pts.iter().map(|&g| lm[g].clone()).collect();
        let l2: Vec<Link> = links
            .iter()
            .map(|l| Link::new(loc(l.a), loc(l.b)))
            .collect();
        let b2: Vec<RigidBody> = bodies
            .iter()
            .map(|b| RigidBody {
                points: b.points.iter().map(|&g| loc(g)).collect(),
            })
            .collect();
        let rep = make_consistent(&sub, &l2, &b2, &copts)?;
        problems.push(myodyn_kinematics::ConsistencyProblem { points: sub, links: l2, bodies: b2, options: copts });
        before = rep.before.iter().map(|l| l.range).fold(before, f64::max);
        fallback_frames += rep.fallback_frames;
        for (k, &g) in pts.iter().enumerate() {
            consistent[g] = rep.points[k].clone();
        }
    }
    let p = |i: usize, f: usize| Vector3::from(consistent[i][f]);
    // ---- segment frames (model body order) ----
    let nb = 16;
    let mut frames = vec![vec![Matrix3::identity(); nf]; nb];
    let mut root_origin = Vec::with_capacity(nf);
    for f in 0..nf {
        let (rp, _, _) = pelvis_frame(p(RASI, f), p(LASI, f), p(SACR, f));
        let mid_hip = 0.5 * (p(leg(0, 0), f) + p(leg(1, 0), f));
        root_origin.push(mid_hip);
        frames[0][f] = rp;
        let right = p(arm(0, 0), f) - p(arm(1, 0), f);
        let ut = frame_yz(p(C7, f) - p(T12, f), right);
        frames[1][f] = ut;
        let rh = head_frame(p(THEA, f), p(FHEA, f), p(RHEA, f));
        frames[2][f] = frame_yz(p(HN, f) - p(C7, f), rh.column(2).into_owned());
        frames[3][f] = frame_yz(p(THEA, f) - p(HN, f), rh.column(2).into_owned());
        for s in 0..2 {
            let b = 4 + 3 * s;
            let (sj, ej, wj) = (p(arm(s, 0), f), p(arm(s, 1), f), p(arm(s, 2), f));
            let ua = frame_yz(sj - ej, ut.column(2).into_owned());
            frames[b][f] = ua;
            let fa = frame_yz(ej - wj, ua.column(2).into_owned());
            frames[b + 1][f] = fa;
            frames[b + 2][f] = fa;
            let b = 10 + 3 * s;
            let sg = if s == 0 { 1.0 } else { -1.0 };
            let (h, k, a) = (p(leg(s, 0), f), p(leg(s, 1), f), p(leg(s, 2), f));
            frames[b][f] = frame_yz(h - k, sg * (p(leg(s, 5), f) - k));
            frames[b + 1][f] = frame_yz(k - a, sg * (p(leg(s, 6), f) - a));
            frames[b + 2][f] = foot_frame(p(leg(s, 3), f), p(leg(s, 4), f), a);
        }
    }
    // ---- geometry: means of the consistent landmarks ----
    let mean = |g: &dyn Fn(usize) -> Vector3<f64>| (0..nf).map(g).sum::<Vector3<f64>>() / nf as f64;
    let dist = |a: usize, b: usize| mean(&|f| Vector3::repeat((p(a, f) - p(b, f)).norm())).x;
    let local = |body: usize, origin: &dyn Fn(usize) -> Vector3<f64>, pt: usize| {
        mean(&|f| frames[body][f].transpose() * (p(pt, f) - origin(f)))
    };
    let seq = Sequence::ZXY;
    let parent_of = [0usize, 0, 1, 2, 1, 4, 5, 1, 7, 8, 0, 10, 11, 0, 13, 14];
    let mut ang = vec![vec![[0.0; 3]; nf]; nb];
    for f in 0..nf {
        ang[0][f] = seq.angles(&frames[0][f]);
        for b in 1..nb {
            ang[b][f] = seq.angles(&(frames[parent_of[b]][f].transpose() * frames[b][f]));
        }
    }
    let mean_angle = |b: usize, k: usize| (0..nf).map(|f| ang[b][f][k]).sum::<f64>() / nf as f64;
    let mut legs_geo = [LegGeometry::scaled(1.741); 2];
    let mut hips = [Vector3::zeros(); 2];
    let mut shoulders = [Vector3::zeros(); 2];
    let mut arms_len = [[0.0; 3]; 2];
    for s in 0..2 {
        let fb = 12 + 3 * s;
        legs_geo[s] = LegGeometry {
            thigh: dist(leg(s, 0), leg(s, 1)),
            shank: dist(leg(s, 1), leg(s, 2)),
            heel: local(fb, &|f| p(leg(s, 2), f), leg(s, 3)),
            toe: local(fb, &|f| p(leg(s, 2), f), leg(s, 4)),
        };
        hips[s] = local(0, &|f| root_origin[f], leg(s, 0));
        shoulders[s] = local(1, &|f| p(T12, f), arm(s, 0));
        let lfa = dist(arm(s, 1), arm(s, 2));
        arms_len[s] = [
            dist(arm(s, 0), arm(s, 1)),
            lfa,
            lfa * crate::anthropometry::HAND.length_m / crate::anthropometry::FOREARM.length_m,
        ];
    }
    let mut geo = Body44Geometry {
        lower_torso,
        hips,
        upper_torso: dist(T12, C7),
        shoulders,
        neck: dist(C7, HN),
        head: dist(HN, THEA),
        arms: arms_len,
        legs: legs_geo,
        t12l1_locked: [0.0, 0.0, mean_angle(1, 2)],
        knee_locked: [0, 1].map(|s| [0.0, mean_angle(11 + 3 * s, 1), mean_angle(11 + 3 * s, 2)]),
        ankle_locked: [0, 1].map(|s| [0.0, 0.0, mean_angle(12 + 3 * s, 2)]),
        scale: 1.0,
    };
    let height = geo.lower_torso
        + geo.upper_torso
        + geo.neck
        + geo.head
        + 0.5 * (geo.legs[0].thigh + geo.legs[1].thigh + geo.legs[0].shank + geo.legs[1].shank)
        + 0.07;
    geo.scale = height / crate::anthropometry::DE_LEVA_STATURE_M;
    // ---- minimal coordinates and their rates ----
    let unit_model = body44_with_geometry(1.0, &geo)?;
    let ndof = unit_model.n_dof;
    let mut zc = vec![vec![0.0; nf]; ndof];
    for f in 0..nf {
        let o = root_origin[f];
        let mut z = vec![o.x, o.y, o.z, ang[0][f][0], ang[0][f][1], ang[0][f][2]];
        for (b, body) in unit_model.bodies.iter().enumerate().skip(1) {
            for k in 0..3 {
                if body.spec.joint.driven[k] {
                    z.push(ang[b][f][k]);
                }
            }
        }
        for (k, v) in z.into_iter().enumerate() {
            zc[k][f] = v;
        }
    }
    let (zd, zdd) = unwrap_and_differentiate(&mut zc, 1.0 / ms.rate_hz);
    let time = ms.time.clone();
    // ---- plates ----
    let pfs = c.force_platforms()?;
    if pfs.len() < 2 || opts.plate_of_foot.iter().any(|&i| i >= pfs.len()) {
        return Err(Natural3dError::Loads {
            file: c.source.clone(),
            reason: format!(
                "{} force platforms; plates {:?} (0-based) were asked for the right and left foot",
                pfs.len(),
                opts.plate_of_foot
            ),
        });
    }
    let popts = c3d::platform::PlatformOptions {
        threshold_n: opts.contact_threshold_n,
        offset_window_s: Some(opts.offset_window_s),
    };
    let pdat = [
        pfs[opts.plate_of_foot[0]].data(&c, &popts)?,
        pfs[opts.plate_of_foot[1]].data(&c, &popts)?,
    ];
    // ---- take-off, landing, mass ----
    let fz_tot: Vec<f64> = (0..pdat[0].time.len())
        .map(|i| pdat[0].force[i][2] + pdat[1].force.get(i).map_or(0.0, |v| v[2]))
        .collect();
    let ta = &pdat[0].time;
    let ev = |n: &str| c.events.iter().find(|e| e.name() == n).map(|e| e.time_s);
    let (t_to, t_land) = match (ev("Take-Off"), ev("Landing")) {
        (Some(a), Some(b)) if b > a => (a, b),
        _ => {
            let th = opts.contact_threshold_n;
            let i0 = fz_tot.iter().position(|&v| v < th);
            let i1 = i0.and_then(|i| fz_tot[i..].iter().position(|&v| v > th).map(|k| i + k));
            match (i0, i1) {
                (Some(a), Some(b)) => (ta[a], ta[b]),
                _ => {
                    return Err(Natural3dError::Loads {
                        file: c.source.clone(),
                        reason: "no flight phase (total vertical force never below and back above the contact threshold) and no Take-Off/Landing events".into(),
                    })
                }
            }
        }
    };
    let gmag = 9.81;
    // COM of the unit-mass model (fractions only)
    let com_traj = |model: &Model| -> Vec<Vector3<f64>> {
        let mut kin = FrameKinematics::new(model, &zc, &zd, &zdd);
        let mtot: f64 = model.bodies.iter().map(|b| b.spec.inertia.mass).sum();
        (0..nf)
            .map(|f| {
                kin.motions_at(model, f);
                model
                    .bodies
                    .iter()
                    .zip(&kin.motions)
                    .map(|(b, m)| (m.origin + m.rot * b.spec.inertia.com) * b.spec.inertia.mass)
                    .sum::<Vector3<f64>>()
                    / mtot
            })
            .collect()
    };
    let com = com_traj(&unit_model);
    let f_low = (0..nf)
        .filter(|&f| time[f] < t_to)
        .min_by(|&a, &b| com[a].y.total_cmp(&com[b].y))
        .unwrap_or(0);
    let t_low = time[f_low];
    let (mass, mass_source) = match opts.mass_kg {
        Some(m) if m > 0.0 && m.is_finite() => (m, "given".to_string()),
        Some(m) => {
            return Err(Natural3dError::Model {
                body: "subject".into(),
                reason: format!("mass {m} kg must be positive"),
            })
        }
        None => {
            let mut j = 0.0;
            for i in 1..ta.len() {
                let (a, b) = (ta[i - 1], ta[i]);
                if a >= t_low && b <= t_to {
                    j += 0.5 * (fz_tot[i - 1] + fz_tot[i]) * (b - a);
                }
            }
            let v_to = gmag * (t_land - t_to) / 2.0;
            let m = j / (gmag * (t_to - t_low) + v_to);
            if !(m > 0.0 && m.is_finite()) {
                return Err(Natural3dError::Loads {
                    file: c.source.clone(),
                    reason: format!("impulse–momentum mass estimate {m} kg is not positive (impulse {j} N s over {t_low}..{t_to} s)"),
                });
            }
            (
                m,
                format!(
                    "impulse-momentum: J = {j:.2} N s over {t_low:.4}..{t_to:.4} s (lowest COM to take-off), v_to = g t_flight / 2 = {v_to:.3} m/s, flight {t_to:.4}..{t_land:.4} s"
                ),
            )
        }
    };
    let model = body44_with_geometry(mass, &geo)?;
    // ---- ground reactions at the marker times (model axes) ----
    let foot_body = [
        model.body_index("foot_r").unwrap_or(12),
        model.body_index("foot_l").unwrap_or(15),
    ];
    let mut grf: [Vec<Option<ExternalLoad>>; 2] = [vec![None; nf], vec![None; nf]];
    for s in 0..2 {
        let d = &pdat[s];
        let filt = |get: &dyn Fn(usize, usize) -> f64, what: &str| {
            lowpass_xyz(
                d.time.len(),
                get,
                d.rate_hz,
                opts.grf_cutoff_hz,
                opts.order,
                &|| {
                    format!(
                        "{} plate {} {what}",
                        c.source.display(),
                        opts.plate_of_foot[s] + 1
                    )
                },
            )
        };
        let fm: Vec<Vector3<f64>> = d.force.iter().map(|v| g2m(*v)).collect();
        let tm: Vec<Vector3<f64>> = d
            .free_moment
            .iter()
            .map(|v| {
                let m = g2m(*v);
                if m.iter().all(|x| x.is_finite()) {
                    m
                } else {
                    Vector3::zeros()
                }
            })
            .collect();
        let fcols = filt(&|i, a| fm[i][a], "force")?;
        let tcols = filt(&|i, a| tm[i][a], "free moment")?;
        for f in 0..nf {
            let t = time[f];
            let pos = d.time.partition_point(|&x| x <= t);
            if pos == 0 || pos >= d.time.len() {
                continue;
            }
            let (i, j) = (pos - 1, pos);
            let w = (t - d.time[i]) / (d.time[j] - d.time[i]);
            let lerp = |c: &Vec<f64>| c[i] * (1.0 - w) + c[j] * w;
            let force = Vector3::new(lerp(&fcols[0]), lerp(&fcols[1]), lerp(&fcols[2]));
            let raw_v = d.force[i][2] * (1.0 - w) + d.force[j][2] * w;
            let (ci, cj) = (g2m(d.cop[i]), g2m(d.cop[j]));
            if raw_v < opts.contact_threshold_n
                || force.y < opts.contact_threshold_n
                || !ci.iter().chain(cj.iter()).all(|v| v.is_finite())
            {
                continue;
            }
            grf[s][f] = Some(ExternalLoad {
                body: foot_body[s],
                force,
                point: ci * (1.0 - w) + cj * w,
                moment: Vector3::new(lerp(&tcols[0]), lerp(&tcols[1]), lerp(&tcols[2])),
            });
        }
    }
    // ---- inverse dynamics ----
    // anatomical sign per (body, axis): see sign_notes
    let anat = |b: usize, k: usize| -> f64 {
        let name = &model.bodies[b].spec.name;
        let left = name.ends_with("_l");
        let mid = matches!(b, 1..=3);
        match k {
            0 => {
                if mid || name.starts_with("shank") {
                    -1.0
                } else {
                    1.0
                }
            }
            1 if name.starts_with("foot") => {
                if left {
                    1.0
                } else {
                    -1.0
                }
            }
            _ => {
                if left {
                    -1.0
                } else {
                    1.0
                }
            }
        }
    };
    let mut moment_columns = Vec::new();
    let mut angle_columns = Vec::new();
    let mut reaction_columns = Vec::new();
    for body in model.bodies.iter().skip(1) {
        let j = &body.spec.joint;
        for a in &j.axis_names {
            moment_columns.push(format!("{}_{a}", j.name));
            angle_columns.push(format!("{}_{a}_deg", j.name));
        }
        for c in ["fx", "fy", "fz"] {
            reaction_columns.push(format!("{}_{c}", j.name));
        }
    }
    push_residual_columns(&mut reaction_columns, "lower_torso");
    let nbody = model.bodies.len();
    let mut moments = vec![vec![0.0; nf]; moment_columns.len()];
    let mut angles = vec![vec![0.0; nf]; angle_columns.len()];
    let mut reactions = vec![vec![0.0; nf]; reaction_columns.len()];
    let mut data = Data::new(&model);
    let mut kin = FrameKinematics::new(&model, &zc, &zd, &zdd);
    let mut loads: Vec<ExternalLoad> = Vec::with_capacity(2);
    // model points whose distances are segment lengths, for the "after" check
    let mut seg_len: Vec<Vec<f64>> = vec![Vec::with_capacity(nf); nbody - 1];
    for f in 0..nf {
        kin.natural_at(&model, f);
        let motions = &kin.motions;
        loads.clear();
        loads.extend(grf[0][f]);
        loads.extend(grf[1][f]);
        inverse_dynamics(&model, &mut data, &kin.q, &kin.qd, &kin.qdd, &loads, f)?;
        for b in 1..nbody {
            record_joint(
                &data.joints[b],
                |k| anat(b, k),
                3 * (b - 1),
                f,
                &mut moments,
                &mut angles,
                &mut reactions,
            );
            let pa = model.bodies[b].spec.joint.parent.unwrap_or(0);
            seg_len[b - 1].push((motions[b].origin - motions[pa].origin).norm());
        }
        record_residual(&data.joints[0], 3 * (nbody - 1), f, &mut reactions);
    }
    let after = seg_len.iter().map(|v| spread(v)).fold(0.0, f64::max);
    let sign_notes = vec![
        "hip, shoulder: + flexion, adduction, internal rotation (either side)".to_string(),
        "knee: + flexion; elbow: + flexion; wrist: + flexion (fingers forward); ankle: + dorsiflexion, inversion".to_string(),
        "t12l1, c7t1, neck_head: + flexion (forward bending), lateral bending + to the right, rotation + to the left".to_string(),
        "locked axes (t12l1 rotation, knee adduction/rotation, ankle rotation): constraint moments".to_string(),
        "moments: net moment of the proximal on the distal segment (N m); reactions: force on the distal segment, ground axes X forward, Y up, Z right (N)".to_string(),
    ];
    Ok(JumpResult {
        model,
        time,
        moment_columns,
        moments,
        reaction_columns,
        reactions,
        angle_columns,
        angles,
        length_variation_before: before,
        length_variation_after: after,
        mass_kg: mass,
        mass_source,
        take_off_landing_s: (t_to, t_land),
        lowest_com_s: t_low,
        height_estimate_m: height,
        sign_notes,
        source: c.source.clone(),
        foot_checks,
        consistent_landmarks: consistent,
        consistency_fallback_frames: fallback_frames,
        consistency_problems: problems,
    })
}

fn foot_check_json(c: &FootMarkerCheck) -> serde_json::Value {
    serde_json::json!({"toe_min_height_m": c.toe_min_height_m, "ankle_angle_range_rad": c.ankle_angle_range_rad,
        "knee_angle_range_rad": c.knee_angle_range_rad, "plausible": c.plausible()})
}

/// Sum over frames of |column| for the columns whose name ends with `suffix` (e.g.
/// `"_flexion"`), per frame: used to compare sagittal with out-of-plane torques.
pub fn sum_abs_by_suffix(r: &JumpResult, suffixes: &[&str]) -> Vec<f64> {
    let nf = r.time.len();
    let mut out = vec![0.0; nf];
    for (name, col) in r.moment_columns.iter().zip(&r.moments) {
        if suffixes.iter().any(|s| name.ends_with(s)) {
            for f in 0..nf {
                out[f] += col[f].abs();
            }
        }
    }
    out
}

/// Writes `joint_moments.csv` (N·m), `joint_moments_per_kg.csv` (N·m/kg), `joint_reactions.csv`
/// (N), `joint_reactions_per_bw.csv` (body weights), `joint_angles.csv` (deg), `summary.json`
/// (`segment_length_variation_m: {before, after}`, mass and its source, take-off/landing,
/// peak moments per kg, sign conventions) and SVG plots of the main torques per kg
/// (`torques_lower_limb_per_kg.svg`, `torques_upper_body_per_kg.svg`) into `dir`.
///
/// # Errors
/// [`Natural3dError::Io`] naming the file.
pub fn write_outputs(r: &JumpResult, dir: &Path) -> Result<()> {
    write_outputs_with(r, dir, true)
}

/// [`write_outputs`], with the SVG plots only when `plots` is true (a study's `[output] plots`).
///
/// # Errors
/// [`Natural3dError::Io`] naming the file.
pub fn write_outputs_with(r: &JumpResult, dir: &Path, plots: bool) -> Result<()> {
    let t = Tables {
        time: &r.time,
        moment_columns: &r.moment_columns,
        moments: &r.moments,
        reaction_columns: &r.reaction_columns,
        reactions: &r.reactions,
        angle_columns: &r.angle_columns,
        angles: &r.angles,
        mass_kg: r.mass_kg,
    };
    write_tables(&t, dir)?;
    let peaks = peak_moments_per_kg(&t);
    let sag: f64 = sum_abs_by_suffix(r, &["_flexion", "_dorsiflexion"])
        .iter()
        .sum();
    let all: f64 = r.moments.iter().flatten().map(|v| v.abs()).sum();
    let summary = serde_json::json!({
        "model": "body44 (16 segments, 15 joints, 44 DOF), seed 002",
        "source": r.source.display().to_string(),
        "frames": r.time.len(),
        "mass_kg": r.mass_kg,
        "mass_source": r.mass_source,
        "height_estimate_m": r.height_estimate_m,
        "take_off_s": r.take_off_landing_s.0,
        "landing_s": r.take_off_landing_s.1,
        "lowest_com_s": r.lowest_com_s,
        "segment_length_variation_m": { "before": r.length_variation_before, "after": r.length_variation_after },
        "sagittal_share_of_sum_abs_moments": sag / all.max(1e-300),
        "peak_abs_moment_n_m_per_kg": peaks,
        "sign_conventions": r.sign_notes,
        "foot_marker_checks": {
            "right": foot_check_json(&r.foot_checks[0]),
            "left": foot_check_json(&r.foot_checks[1]),
            "rule": "implausible if the toe marker goes below −0.005 m (floor Y = 0) or the knee angle moves by more than 0.5 rad while the shank–foot angle moves by less than 0.1 rad; a side that fails has untrustworthy ankle angles and foot orientation (its ankle torque still uses the measured centre of pressure)",
        },
    });
    write_summary(dir, &summary)?;
    if plots {
        plot_torques(r, dir)?;
    }
    Ok(())
}

fn plot_torques(r: &JumpResult, dir: &Path) -> Result<()> {
    use myodyn_report::plot::{figure, Panel, Series};
    let per_kg: Vec<Vec<f64>> = r
        .moments
        .iter()
        .map(|c| c.iter().map(|v| v / r.mass_kg).collect())
        .collect();
    let col = |n: &str| r.moment_columns.iter().position(|c| c == n);
    let panel = |title: &str, names: &[&str]| Panel {
        title: title.into(),
        y_label: "moment / body mass (N·m/kg)".into(),
        series: names
            .iter()
            .filter_map(|n| {
                col(n).map(|i| Series {
                    label: n.to_string(),
                    x: &r.time,
                    y: &per_kg[i],
                    dashed: n.ends_with("_l") || n.contains("_l_"),
                })
            })
            .collect(),
    };
    // support before take-off and after landing (the flight is left white)
    let t_end = r.time[r.time.len() - 1];
    let mut shaded = vec![(r.time[0], r.take_off_landing_s.0)];
    if r.take_off_landing_s.1 < t_end {
        shaded.push((r.take_off_landing_s.1, t_end));
    }
    let figs: [(&str, Vec<Panel>); 2] = [
        (
            "torques_lower_limb_per_kg.svg",
            vec![
                panel(
                    "hip flexion (+) / extension",
                    &["hip_r_flexion", "hip_l_flexion"],
                ),
                panel(
                    "knee flexion (+) / extension",
                    &["knee_r_flexion", "knee_l_flexion"],
                ),
                panel(
                    "ankle dorsiflexion (+) / plantarflexion",
                    &["ankle_r_dorsiflexion", "ankle_l_dorsiflexion"],
                ),
                panel(
                    "hip adduction and rotation (out of plane)",
                    &[
                        "hip_r_adduction",
                        "hip_l_adduction",
                        "hip_r_rotation",
                        "hip_l_rotation",
                    ],
                ),
            ],
        ),
        (
            "torques_upper_body_per_kg.svg",
            vec![
                panel(
                    "trunk and neck flexion (+)",
                    &["t12l1_flexion", "c7t1_flexion", "neck_head_flexion"],
                ),
                panel(
                    "shoulder flexion (+)",
                    &["shoulder_r_flexion", "shoulder_l_flexion"],
                ),
                panel("elbow flexion (+)", &["elbow_r_flexion", "elbow_l_flexion"]),
            ],
        ),
    ];
    for (name, panels) in figs {
        let p = dir.join(name);
        figure(
            &p,
            &format!(
                "body44 net joint moments per kg ({}; grey: support)",
                r.source
                    .file_name()
                    .map(|s| s.to_string_lossy().to_string())
                    .unwrap_or_default()
            ),
            "time (s)",
            &panels,
            &shaded,
        )
        .map_err(|e| Natural3dError::Io {
            path: p.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
    }
    Ok(())
}
