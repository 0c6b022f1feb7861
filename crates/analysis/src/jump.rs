//! `myodyn jump STUDY.toml`: the seed-000 whole body (`body12`) on a recorded jump — push-off,
//! flight and landing from a C3D file with force platforms.
//!
//! # Data flow
//! 1. **Markers** (C3D, mm → m) → the physical markers picked by label *and* description (the
//!    file repeats 4-character labels: `RKNE` is both "R.Knee" and "R.Knee.Medial") → gaps of at
//!    most [`MAX_GAP_FRAMES`] filled by a cubic spline → **sagittal projection** with `up` = lab +Z
//!    and `forward` = up × (mean LASI → RASI direction) (the pelvis's facing direction; a
//!    vertical jump has no progression to find it from) → zero-lag Butterworth
//!    low-pass → landmarks by the rules of [`LANDMARK_RULES`], from one side's markers
//!    (`[jump] side`; `auto` rejects a side whose toe marker goes below the floor or whose
//!    shank–foot angle stays fixed while the knee flexes: [`FootCheck`]).
//! 2. **Plates**: forces from the FORCE_PLATFORM group (type 4, calibration matrix; the unit
//!    labels of the channels are not used), at the analog rate. The flight offset (≈ 25 N summed)
//!    is removed: a provisional flight is found where the summed vertical force is below
//!    `offset_detect_n`, its interior (0.05 s in from each end) is the offset window of every
//!    plate. The plates are **summed** (the model's two legs move together); the sagittal centre
//!    of pressure is `Σ x_i F_zi / Σ F_zi`.
//! 3. **Phases** from the summed vertical force with `threshold_n` (crossings interpolated
//!    between analog samples), compared with the file's events.
//! 4. **Kinematics** of the 10 segments (projection formulation: `p = [x_C, y_C, θ]` from each
//!    segment's two landmarks, central differences), the whole-body COM and the angular momentum
//!    about it.
//! 5. **Body mass** ([`estimate_mass`]) when the study does not give it, by two independent routes.
//! 6. **Inverse dynamics** per frame: flight frames with a free root (seed 000 eq. 10: torques in
//!    the controlled subspace, the r = 3 residuals of the uncontrolled one), support frames with a
//!    ground contact whose wrench λ* is an unknown (seed 000 eq. 11): flat foot = contact on the
//!    `foot` with the reaction about the ankle, on the toes = contact on the `toes` about the toe
//!    joint (Fig. 4), chosen by the heel's rise above its lowest height in that support phase.
//! 7. **Muscles** (optional, `[muscles] set = "leg23"`): the hybrid actuation of seed 000, see
//!    below.
//! 8. **Outputs**: the leg's tables plus flight residuals, computed vs measured ground reaction,
//!    normalised curves (N/BW, N·m/kg), COM and angular momentum, `summary.json`, SVG plots; with
//!    muscles also `muscle_forces.csv`, `muscle_activations.csv`, `joint_reactions_muscles.csv`,
//!    `muscle_status.csv`, `muscle_geometry.csv` and their plots.
//!
//! # Actuation
//! Without `[muscles]`: net joint torques at all 9 joints (the deterministic variant of seed 000,
//! `u′ = [τ₁ … τ₉]`). With `[muscles] set = "leg23"`: seed 000's hybrid `u = [F₁ … F₂₃ τ₅ … τ₉]`
//! — the hip, knee and ankle torques of every frame (push-off, flight and landing; from eq. 10 in
//! flight, eq. 11 in support) are shared among the 23 muscle forces of
//! [`leg23`](myodyn_muscle::leg23) (Delp et al. 1990 via OpenSim gait2392; each force element is
//! the left + right pair, F_max × 2) by the study's criterion ([`crate::muscles`]: cubic stress,
//! activation Σaᵖ, seed 000 eq. 12 pseudo-inverse with negative forces removed, or min/max). The
//! **toe** joint keeps its net torque (no muscle of the set crosses the MTP joint) and so do the
//! five upper-body joints (lumbar, neck, shoulder, elbow, wrist). The muscle set's pelvis is
//! body12's `lower_trunk`, turned by [`LOWER_TRUNK_AXIS_IN_PELVIS`](myodyn_muscle::leg23::LOWER_TRUNK_AXIS_IN_PELVIS)
//! (the lumbar landmark is built perpendicular to VSAC → mid-ASIS, and gait2392's pelvis markers
//! put that line 3.18° forward of the pelvis y-axis). The joint reactions are then recomputed
//! with the muscle forces (seed 001 eq. 13: force on the distal segment, ground axes) beside the
//! torque-model ones of `joint_reactions.csv`.

// Small dense kernels index several arrays with one loop variable.
#![allow(clippy::needless_range_loop)]

use crate::muscles::{MuscleFrame, MuscleOptions, MuscleRun, MuscleStage, PelvisSeries};
use crate::output;
use crate::planar::{Formulation, PlanarResult};
use crate::{Context, Result};
use myodyn_dynamics::planar::{natural, projection, Contact, JointLoads, PointKinematics, SegmentKinematics};
use myodyn_mocap::c3d::{self, platform::PlatformOptions, C3d};
use myodyn_model::builtin::{body12_lengths, body12_spec, BODY12_LANDMARKS};
use myodyn_model::planar::{ground_to_local, local_to_ground};
use myodyn_model::{PlanarModel, PlanarSpec};
use myodyn_report::plot::{figure, Panel, Series};
use myodyn_report::{OutputSet, Table};
use myodyn_signal::DiffScheme;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Summed vertical force (N) below which the provisional flight (for the plate offset) is taken.
pub const DEFAULT_OFFSET_DETECT_N: f64 = 60.0;
/// Heel rise (m) above its lowest height in a support phase beyond which the contact is "on the
/// toes".
pub const DEFAULT_HEEL_RISE_M: f64 = 0.02;
/// Cut-off (Hz) of the trial stage's whole-body centre of mass ([`trial_jump`]): fixed, so that
/// the body mass and the phases do not depend on the model analysed or the study's cut-off.
pub const TRIAL_COM_CUTOFF_HZ: f64 = 8.0;

/// Longest marker gap (frames) filled by interpolation; a longer one is an error naming the marker.
pub const MAX_GAP_FRAMES: usize = 12;

/// How each landmark of `body12` comes from the markers (documented in the summary too).
pub const LANDMARK_RULES: [(&str, &str); 13] = [
    ("hip", "right hip joint centre by Harrington et al. (2007, J Biomech 40:595) from RASI, LASI and the sacral marker VSAC (pelvis frame: x forward from VSAC to mid-ASIS, z to the right); then projected"),
    ("lumbar", "hip + L_lt · (unit vector mid-ASIS − VSAC turned 90° up): a point of the pelvis on its long axis; L_lt = de Leva's OMPH–MIDH length scaled by stature"),
    ("side", "the markers named R… below are the right side's; with side = \"left\" (or \"auto\" choosing it) the left side's (LKNE 'L.Knee', LANK 'L.Ankle', L.TO, LHEE, LSHO, LELB, LWRI) and the left hip joint centre"),
    ("knee", "RKNE 'R.Knee' (the lateral marker, not 'R.Knee.Medial')"),
    ("ankle", "RANK 'R.Ankle' (the lateral malleolus, not 'R.Ankle.Medial')"),
    ("mtp", "R.TO 'R.Toe' (Helen Hayes: on the 2nd metatarsal head)"),
    ("toe_tip", "mtp + L_toes along +x (the toes lie flat; their motion is not measured); L_toes scaled by stature"),
    ("neck", "midpoint of RSHO and LSHO (no C7 marker)"),
    ("vertex", "THEA 'Top.Head'"),
    ("shoulder", "the attached point of the upper trunk at the trial mean of RSHO's local coordinates on lumbar → neck (so the joint stays on the trunk)"),
    ("elbow", "RELB"),
    ("wrist", "RWRI"),
    ("hand_end", "wrist + L_hand along elbow → wrist (hand in line with the forearm; no hand marker); L_hand = de Leva's WJC–MET3 scaled by stature"),
];

// ---------------------------------------------------------------------------------------------
// Study file
// ---------------------------------------------------------------------------------------------

/// A jump study (TOML, see `examples/jump/study.toml`); paths are relative to the study file.
#[derive(Debug, Clone, PartialEq)]
pub struct JumpConfig {
    /// The C3D file.
    pub file: PathBuf,
    /// Formulation of inverse dynamics.
    pub formulation: Formulation,
    /// Body mass (kg) if known; otherwise estimated from the plates.
    pub mass_kg: Option<f64>,
    /// Stature (m) if known; otherwise estimated from the marker segment lengths.
    pub height_m: Option<f64>,
    /// Marker low-pass cut-off, Hz.
    pub cutoff_hz: f64,
    /// Plate-force low-pass cut-off, Hz (by default the markers', so that computed and measured
    /// forces stay comparable).
    pub force_cutoff_hz: f64,
    /// Butterworth order (run forward and backward).
    pub order: usize,
    /// Contact threshold on the summed vertical force, N.
    pub threshold_n: f64,
    /// Remove each plate's mean reading over the flight.
    pub remove_flight_offset: bool,
    /// Summed vertical force (N) below which the provisional flight (for the offset) is taken.
    pub offset_detect_n: f64,
    /// Heel rise (m) above its lowest height in the support phase beyond which the contact is
    /// "on the toes".
    pub heel_rise_m: f64,
    /// Write plots.
    pub plots: bool,
    /// `[muscles]`: the hybrid actuation (None = net torques at all joints).
    pub muscles: Option<MuscleOptions>,
    /// The landmark map (file labels of the markers the model uses).
    pub markers: crate::marker_map::MarkerMap,
    /// Which side's leg and arm markers give the model's limbs.
    pub side: SidePick,
    /// Where `mass_kg` came from (None: given in the study).
    pub mass_source: Option<String>,
}

/// `[jump] side`: the side whose markers give body12's (bilateral) leg and arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SidePick {
    /// The right side's markers.
    Right,
    /// The left side's markers.
    Left,
    /// The right side unless its foot markers fail the plausibility checks of
    /// [`FootCheck`] and the left side's pass (the default).
    Auto,
}

/// Plausibility of one side's foot markers over the trial (reported in `summary.json`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootCheck {
    /// Lowest height (m) of the toe marker above the lab floor (z = 0, the plates' surface).
    pub toe_min_height_m: f64,
    /// Range (rad) of the sagittal shank–foot angle (knee → ankle vs ankle → toe) over the trial.
    pub ankle_angle_range_rad: f64,
    /// Range (rad) of the sagittal knee angle (hip → knee vs knee → ankle) over the trial.
    pub knee_angle_range_rad: f64,
}

impl FootCheck {
    /// Lowest toe-marker height accepted (m): a marker on the foot cannot go below the floor.
    pub const MIN_TOE_HEIGHT_M: f64 = -0.005;
    /// A jump that flexes the knee by more than 0.5 rad moves the ankle by far more than this.
    pub const MIN_ANKLE_RANGE_RAD: f64 = 0.1;
    /// True if the foot markers can be on a foot.
    pub fn plausible(&self) -> bool {
        self.toe_min_height_m >= Self::MIN_TOE_HEIGHT_M
            && !(self.knee_angle_range_rad > 0.5 && self.ankle_angle_range_rad < Self::MIN_ANKLE_RANGE_RAD)
    }
}

impl JumpConfig {
    /// Defaults for a file: projection, mass and height estimated, 6 Hz, order 2, 20 N, offset
    /// removed (detected below 60 N), heel rise 0.02 m, plots on.
    pub fn for_file(file: PathBuf) -> Self {
        Self {
            file,
            formulation: Formulation::Projection,
            mass_kg: None,
            height_m: None,
            cutoff_hz: 6.0,
            force_cutoff_hz: 6.0,
            order: 2,
            threshold_n: crate::study::DEFAULT_THRESHOLD_N,
            remove_flight_offset: true,
            offset_detect_n: DEFAULT_OFFSET_DETECT_N,
            heel_rise_m: DEFAULT_HEEL_RISE_M,
            plots: true,
            muscles: None,
            side: SidePick::Auto,
            mass_source: None,
            markers: crate::marker_map::MarkerMap::helen_hayes(crate::marker_map::BODY12_KEYS),
        }
    }

    /// The configuration of a `builtin = "body12"` study (already checked by
    /// [`Study::from_str`](crate::study::Study::from_str)).
    pub fn from_study(study: &crate::study::Study, path: &Path) -> Result<Self> {
        use crate::study::Cutoff;
        let mut c = Self::for_file(study.markers.file.clone());
        c.formulation = Formulation::parse(&study.formulation())?;
        c.side = match study.model.side.as_deref().unwrap_or("auto") {
            "right" => SidePick::Right,
            "left" => SidePick::Left,
            _ => SidePick::Auto,
        };
        c.mass_kg = study.subject.mass_kg;
        c.height_m = study.subject.height_m;
        c.cutoff_hz = match study.markers.cutoff_hz {
            Cutoff::Hz(f) => f,
            _ => bail!(Study, "{}: [markers] cutoff_hz must be a number (Hz) for body12", path.display()),
        };
        c.force_cutoff_hz = match study.forces_cutoff() {
            Cutoff::Hz(f) => f,
            _ => bail!(Study, "{}: [forces] cutoff_hz must be a number (Hz) for body12", path.display()),
        };
        c.order = study.markers.order;
        c.threshold_n = study.threshold_n();
        if let Some(f) = &study.forces {
            c.remove_flight_offset = f.remove_flight_offset.unwrap_or(true);
            c.offset_detect_n = f.offset_detect_n.unwrap_or(DEFAULT_OFFSET_DETECT_N);
        }
        c.heel_rise_m = study.contact.as_ref().and_then(|c| c.heel_rise_m).unwrap_or(DEFAULT_HEEL_RISE_M);
        c.plots = study.plots();
        // body44's trial stage runs this model too: it takes body12's share of the landmarks
        let keys = crate::marker_map::BODY12_KEYS;
        let overrides: std::collections::BTreeMap<String, String> = study.markers.landmarks.iter().filter(|(k, _)| study.family != crate::study::Family::Body44 || keys.contains(&k.as_str())).map(|(k, v)| (k.clone(), v.clone())).collect();
        c.markers = crate::marker_map::MarkerMap::resolve(study.markers.preset.as_deref(), &overrides, keys, "body12", path)?;
        if let Some(m) = &study.muscles {
            c.muscles = Some(MuscleOptions::from_section(m, path)?);
        }
        c.check().map_err(|e| e.context(path.display()))?;
        Ok(c)
    }

    fn check(&self) -> Result<()> {
        let pos = |v: f64, what: &str| -> Result<()> {
            if !(v.is_finite() && v > 0.0) {
                bail!("{what} = {v}: expected a positive number");
            }
            Ok(())
        };
        if let Some(m) = self.mass_kg {
            pos(m, "[subject] mass_kg")?;
        }
        if let Some(h) = self.height_m {
            pos(h, "[subject] height_m")?;
        }
        pos(self.cutoff_hz, "[markers] cutoff_hz")?;
        pos(self.force_cutoff_hz, "[forces] cutoff_hz")?;
        pos(self.threshold_n, "[forces] threshold_n")?;
        pos(self.offset_detect_n, "[forces] offset_detect_n")?;
        pos(self.heel_rise_m, "[contact] heel_rise_m")?;
        if self.order == 0 || self.order > 8 {
            bail!("[markers] order = {}: expected 1 to 8", self.order);
        }
        Ok(())
    }
}

// ---------------------------------------------------------------------------------------------
// Phases
// ---------------------------------------------------------------------------------------------

/// Kind of a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PhaseKind {
    /// Feet on the plates (summed vertical force above the threshold).
    Support,
    /// No contact.
    Flight,
}

/// One phase: `[start_s, end_s]`, crossings interpolated between samples.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Phase {
    /// Kind.
    pub kind: PhaseKind,
    /// Start time, s (the first sample's time for the first phase).
    pub start_s: f64,
    /// End time, s.
    pub end_s: f64,
}

/// Phases of a force signal `fz` (N, sampled at `time`, s) against `threshold` (N): support
/// where `fz > threshold`. Each change is placed at the linearly interpolated crossing.
pub fn detect_phases(time: &[f64], fz: &[f64], threshold: f64) -> Vec<Phase> {
    let mut out = Vec::new();
    if time.is_empty() || time.len() != fz.len() {
        return out;
    }
    let kind = |f: f64| if f > threshold { PhaseKind::Support } else { PhaseKind::Flight };
    let mut cur = kind(fz[0]);
    let mut start = time[0];
    for i in 1..fz.len() {
        let k = kind(fz[i]);
        if k != cur {
            let (f0, f1) = (fz[i - 1], fz[i]);
            let s = if (f1 - f0).abs() > 0.0 { ((threshold - f0) / (f1 - f0)).clamp(0.0, 1.0) } else { 0.5 };
            let tc = time[i - 1] + s * (time[i] - time[i - 1]);
            out.push(Phase { kind: cur, start_s: start, end_s: tc });
            cur = k;
            start = tc;
        }
    }
    out.push(Phase { kind: cur, start_s: start, end_s: time[time.len() - 1] });
    out
}

/// The flight of a jump: the longest flight phase that has support before and after it
/// (take-off and landing times, s).
pub fn main_flight(phases: &[Phase]) -> Option<(f64, f64)> {
    (1..phases.len().saturating_sub(1))
        .filter(|&i| phases[i].kind == PhaseKind::Flight)
        .max_by(|&a, &b| (phases[a].end_s - phases[a].start_s).total_cmp(&(phases[b].end_s - phases[b].start_s)))
        .map(|i| (phases[i].start_s, phases[i].end_s))
}

// ---------------------------------------------------------------------------------------------
// Whole-body quantities
// ---------------------------------------------------------------------------------------------

/// Whole-body centre of mass and angular momentum per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyMotion {
    /// COM position, m.
    pub com: Vec<[f64; 2]>,
    /// COM velocity, m/s.
    pub com_v: Vec<[f64; 2]>,
    /// COM acceleration, m/s².
    pub com_a: Vec<[f64; 2]>,
    /// Angular momentum about the COM, kg m²/s (CCW +): `Σ J_i ω_i + m_i (r_i − r_G) × (v_i − v_G)`.
    pub angular_momentum: Vec<f64>,
}

/// COM (position, velocity, acceleration) and the angular momentum about it from segment
/// kinematics; the COM does not depend on the body mass, only on the mass fractions.
pub fn body_motion(model: &PlanarModel, kin: &[SegmentKinematics]) -> BodyMotion {
    let mt = model.total_mass();
    let n = kin.len();
    let mut b = BodyMotion { com: vec![[0.0; 2]; n], com_v: vec![[0.0; 2]; n], com_a: vec![[0.0; 2]; n], angular_momentum: vec![0.0; n] };
    for (f, k) in kin.iter().enumerate() {
        let (mut r, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        for (i, s) in model.segments.iter().enumerate() {
            for c in 0..2 {
                r[c] += s.mass * k.p[i][c] / mt;
                v[c] += s.mass * k.pd[i][c] / mt;
                a[c] += s.mass * k.pdd[i][c] / mt;
            }
        }
        let mut h = 0.0;
        for (i, s) in model.segments.iter().enumerate() {
            let d = [k.p[i][0] - r[0], k.p[i][1] - r[1]];
            let dv = [k.pd[i][0] - v[0], k.pd[i][1] - v[1]];
            h += s.inertia * k.pd[i][2] + s.mass * (d[0] * dv[1] - d[1] * dv[0]);
        }
        b.com[f] = r;
        b.com_v[f] = v;
        b.com_a[f] = a;
        b.angular_momentum[f] = h;
    }
    b
}

/// Least-squares parabola `y = c₀ + c₁ (t − t̄) + c₂ (t − t̄)²`; returns `([c₀, c₁, c₂], σ(c₂))`
/// with σ the standard error from the fit residuals. Needs 4 or more samples.
pub fn fit_parabola(t: &[f64], y: &[f64]) -> Option<([f64; 3], f64)> {
    let n = t.len();
    if n < 4 || y.len() != n {
        return None;
    }
    let tm = t.iter().sum::<f64>() / n as f64;
    let mut a = [[0.0; 3]; 3];
    let mut b = [0.0; 3];
    for (&ti, &yi) in t.iter().zip(y) {
        let x = ti - tm;
        let phi = [1.0, x, x * x];
        for r in 0..3 {
            b[r] += phi[r] * yi;
            for c in 0..3 {
                a[r][c] += phi[r] * phi[c];
            }
        }
    }
    let inv = inv3(a)?;
    let c: [f64; 3] = std::array::from_fn(|r| (0..3).map(|k| inv[r][k] * b[k]).sum());
    let ss: f64 = t.iter().zip(y).map(|(&ti, &yi)| {
        let x = ti - tm;
        (yi - c[0] - c[1] * x - c[2] * x * x).powi(2)
    }).sum();
    let s2 = ss / (n - 3) as f64;
    Some((c, (s2 * inv[2][2]).sqrt()))
}

fn inv3(a: [[f64; 3]; 3]) -> Option<[[f64; 3]; 3]> {
    let det = a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    if !det.is_finite() || det.abs() <= 1e-300 {
        return None;
    }
    let mut m = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            let (r1, r2) = ((c + 1) % 3, (c + 2) % 3);
            let (c1, c2) = ((r + 1) % 3, (r + 2) % 3);
            m[r][c] = (a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1]) / det;
        }
    }
    Some(m)
}

/// Contact mode of a support frame (seed 000 Fig. 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactMode {
    /// Whole foot on the ground: reaction on the `foot`, moment about the ankle.
    FlatFoot,
    /// On the toes: reaction on the `toes`, moment about the toe joint.
    Toes,
}

/// Ground contact of `mode` at one frame of segment kinematics (`foot` = segment 3,
/// `toes` = segment 4 of body12; the point is the segment's proximal landmark).
pub fn contact_for(mode: ContactMode, sk: &SegmentKinematics) -> Contact {
    match mode {
        ContactMode::FlatFoot => Contact { segment: 3, point: sk.prox[3] },
        ContactMode::Toes => Contact { segment: 4, point: sk.prox[4] },
    }
}

/// What a frame is: flight, or support in a contact mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameState {
    /// Free flight (no contact).
    Flight,
    /// Support with the given contact.
    Support(ContactMode),
}

/// Inverse dynamics of body12 frames: flight frames without contact (the residuals are the
/// r = 3 conditions of seed 000 §5), support frames with the contact of their mode (λ* in
/// `contact[0]`). `pks` is needed for the natural formulation only.
pub fn inverse_dynamics_frames(model: &PlanarModel, formulation: Formulation, kin: &[SegmentKinematics], pks: &[PointKinematics], states: &[FrameState], time: &[f64]) -> Result<Vec<JointLoads>> {
    let mut loads: Vec<JointLoads> = (0..kin.len()).map(|_| JointLoads::zeros(model.n_segments())).collect();
    let mut pdata = projection::ProjectionData::new(model);
    let mut ndata = natural::NaturalData::new(model);
    let mut contacts: Vec<Contact> = Vec::with_capacity(1);
    for f in 0..kin.len() {
        contacts.clear();
        if let FrameState::Support(m) = states[f] {
            contacts.push(contact_for(m, &kin[f]));
        }
        let r = match formulation {
            Formulation::Projection => projection::inverse_dynamics_with_contacts(model, &mut pdata, &kin[f], &[], &contacts, &mut loads[f]),
            Formulation::Natural => {
                let pk = pks.get(f).ok_or_else(|| err!("natural formulation: no point kinematics for frame {}", f + 1))?;
                natural::inverse_dynamics_with_contacts(model, &mut ndata, pk, &[], &contacts, &mut loads[f])
            }
        };
        r.map_err(|e| err!("body12 inverse dynamics, frame {} (t = {:.4} s): {e}", f + 1, time.get(f).copied().unwrap_or(f64::NAN)))?;
    }
    Ok(loads)
}

/// Centre of pressure on the ground line `y = ground_y` of a ground wrench `[R_x, R_y, M]`
/// given about `point`: `x = p_x + (M + (y_g − p_y) R_x) / R_y` (NaN when `R_y` ≤ 1 N).
pub fn cop_from_wrench(w: [f64; 3], point: [f64; 2], ground_y: f64) -> f64 {
    if w[1] > 1.0 {
        point[0] + (w[2] + (ground_y - point[1]) * w[0]) / w[1]
    } else {
        f64::NAN
    }
}

// ---------------------------------------------------------------------------------------------
// Body mass
// ---------------------------------------------------------------------------------------------

/// One body-mass estimate with its uncertainty.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MassEstimate {
    /// Route name.
    pub route: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Uncertainty, kg (see the route's description).
    pub uncertainty_kg: f64,
    /// How it was obtained.
    pub description: String,
}

/// Inputs of [`estimate_mass`].
pub struct MassInputs<'a> {
    /// Analog time, s.
    pub t_analog: &'a [f64],
    /// Summed vertical plate force, offset removed, unfiltered, N.
    pub fz_analog: &'a [f64],
    /// Marker frame time, s.
    pub time: &'a [f64],
    /// COM height per frame (m) and its vertical velocity (m/s) and acceleration (m/s²).
    pub com_y: &'a [f64],
    /// COM vertical velocity, m/s.
    pub com_vy: &'a [f64],
    /// COM vertical acceleration, m/s².
    pub com_ay: &'a [f64],
    /// Summed vertical force at the frames, filtered like the markers, N.
    pub fz_frames: &'a [f64],
    /// Take-off and landing, s.
    pub take_off: f64,
    /// Landing, s.
    pub landing: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// Marker cut-off, Hz (for the effective number of independent samples of route B).
    pub cutoff_hz: f64,
    /// Frames at each end of the trial left out of route B (filter and difference end effects).
    pub edge_frames: usize,
}

fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let i = t.partition_point(|&v| v <= x).clamp(1, t.len() - 1);
    let (t0, t1) = (t[i - 1], t[i]);
    let s = ((x - t0) / (t1 - t0)).clamp(0.0, 1.0);
    y[i - 1] + s * (y[i] - y[i - 1])
}

/// Impulse of `f` over `[a, b]` by the trapezoidal rule on the samples, with the ends
/// interpolated (N s).
fn impulse(t: &[f64], f: &[f64], a: f64, b: f64) -> f64 {
    let mut s = 0.0;
    let mut prev = (a, interp(t, f, a));
    for i in 0..t.len() {
        if t[i] > a && t[i] < b {
            s += 0.5 * (prev.1 + f[i]) * (t[i] - prev.0);
            prev = (t[i], f[i]);
        }
    }
    s + 0.5 * (prev.1 + interp(t, f, b)) * (b - prev.0)
}

/// Body mass from the jump by two independent routes.
///
/// **A, impulse–momentum** (plates + timing): from the lowest COM point of the countermovement
/// `t_s` (where the COM velocity is zero) to take-off, `∫F dt − m g (t_TO − t_s) = m (v_TO − v_s)`,
/// with the take-off velocity from the flight time `T` and the COM heights at take-off and
/// landing (`v_TO = g T/2 + (y_L − y_TO)/T`, the ballistic flight) and `v_s` the marker COM
/// velocity at `t_s` (≈ 0). The COM enters only through positions and times. Uncertainty: the
/// largest change of `m` when `t_s` moves ±2 frames, the flight time by ±1 analog sample at each
/// end, or the plate offset by ±1 N.
///
/// **B, support-phase least squares** of `m (a_y + g) = F_z` over the push-off frames (COM
/// acceleration from the segment model, force filtered like the markers). Uncertainty: the
/// regression's standard error inflated by `√(n / n_eff)`, `n_eff` = duration × 2 f_c (the
/// filtered samples are not independent).
pub fn estimate_mass(inp: &MassInputs) -> Result<[MassEstimate; 2]> {
    let (to, land, g) = (inp.take_off, inp.landing, inp.g);
    let pre: Vec<usize> = (0..inp.time.len()).filter(|&f| inp.time[f] < to).collect();
    if pre.len() < 10 {
        bail!("body mass: only {} marker frames before take-off ({to:.4} s); need 10", pre.len());
    }
    let tf = land - to;
    let frame_dt = if inp.time.len() > 1 { inp.time[1] - inp.time[0] } else { 0.0 };
    if tf.is_finite() && tf < 1.5 * frame_dt {
        bail!("body mass: no flight phase was found (the summed plate force never falls below [forces] threshold_n): a jump needs one; if the plates read an offset in the air, keep [forces] remove_flight_offset = true, or raise threshold_n");
    }
    if tf.is_nan() || tf <= 0.05 {
        bail!("body mass: flight time {tf:.4} s is too short to estimate the take-off velocity");
    }
    let low = *pre.iter().min_by(|&&a, &&b| inp.com_y[a].total_cmp(&inp.com_y[b])).unwrap();
    let route_a = |low: usize, to: f64, land: f64, off: f64| -> f64 {
        let ts = inp.time[low];
        let tf = land - to;
        let y_to = interp(inp.time, inp.com_y, to);
        let y_l = interp(inp.time, inp.com_y, land);
        let v_to = 0.5 * g * tf + (y_l - y_to) / tf;
        let j = impulse(inp.t_analog, inp.fz_analog, ts, to) + off * (to - ts);
        j / (g * (to - ts) + v_to - inp.com_vy[low])
    };
    let ma = route_a(low, to, land, 0.0);
    let dta = inp.t_analog.get(1).map_or(0.0, |t1| t1 - inp.t_analog[0]);
    let mut ua: f64 = 0.0;
    for dl in [-2i64, -1, 1, 2] {
        let l = low as i64 + dl;
        if l >= 0 && (l as usize) < pre.len() {
            ua = ua.max((route_a(l as usize, to, land, 0.0) - ma).abs());
        }
    }
    for (a, b) in [(-dta, 0.0), (dta, 0.0), (0.0, -dta), (0.0, dta)] {
        ua = ua.max((route_a(low, to + a, land + b, 0.0) - ma).abs());
    }
    for off in [-1.0, 1.0] {
        ua = ua.max((route_a(low, to, land, off) - ma).abs());
    }
    let sup: Vec<usize> = pre.iter().copied().filter(|&f| f >= inp.edge_frames).collect();
    if sup.len() < 5 {
        bail!("body mass: too few push-off frames for the least-squares route");
    }
    let (mut sfa, mut saa) = (0.0, 0.0);
    for &f in &sup {
        let a = inp.com_ay[f] + g;
        sfa += inp.fz_frames[f] * a;
        saa += a * a;
    }
    let mb = sfa / saa;
    let ss: f64 = sup.iter().map(|&f| (inp.fz_frames[f] - mb * (inp.com_ay[f] + g)).powi(2)).sum();
    let n = sup.len() as f64;
    let se = (ss / (n - 1.0)).sqrt() / saa.sqrt();
    let dur = inp.time[*sup.last().unwrap()] - inp.time[sup[0]];
    let n_eff = (dur * 2.0 * inp.cutoff_hz).max(1.0);
    let ub = se * (n / n_eff).max(1.0).sqrt();
    Ok([
        MassEstimate {
            route: "impulse_momentum".into(),
            mass_kg: ma,
            uncertainty_kg: ua,
            description: format!(
                "∫F dt from the lowest COM point (t = {:.4} s) to take-off ({to:.4} s) = m [g (t_TO − t_s) + v_TO − v_s], v_TO = g T/2 + Δy/T from the flight time T = {tf:.4} s; ± the largest change for t_s ± 2 frames, T ± 1 analog sample at each end, offset ± 1 N",
                inp.time[low]
            ),
        },
        MassEstimate {
            route: "support_least_squares".into(),
            mass_kg: mb,
            uncertainty_kg: ub,
            description: format!(
                "least squares of m (a_COM,y + g) = F_z over {} push-off frames ({:.4}–{:.4} s), COM from the segment model; ± standard error × √(n/n_eff), n_eff = duration × 2 f_c",
                sup.len(),
                inp.time[sup[0]],
                inp.time[*sup.last().unwrap()]
            ),
        },
    ])
}

// ---------------------------------------------------------------------------------------------
// Markers
// ---------------------------------------------------------------------------------------------

/// Index of the marker with `label` whose description is `description` (exact, case-insensitive);
/// with `description = None`, the only marker with that label.
pub fn find_marker(c: &C3d, label: &str, description: Option<&str>) -> Result<usize> {
    let cands: Vec<usize> = c.points_labelled(label);
    if cands.is_empty() {
        bail!("{}: no marker labelled '{label}' (labels: {})", c.source.display(), c.point_labels.join(", "));
    }
    match description {
        None if cands.len() == 1 => Ok(cands[0]),
        None => bail!("{}: marker label '{label}' appears {} times; say which by its description", c.source.display(), cands.len()),
        Some(d) => cands
            .iter()
            .copied()
            .find(|&i| c.point_descriptions.get(i).is_some_and(|x| x.trim().eq_ignore_ascii_case(d)))
            .ok_or_else(|| {
                err!(
                    "{}: marker '{label}' with description '{d}' not found; the '{label}' markers are described as: {}",
                    c.source.display(),
                    cands.iter().map(|&i| format!("'{}'", c.point_descriptions.get(i).map(String::as_str).unwrap_or(""))).collect::<Vec<_>>().join(", ")
                )
            }),
    }
}

/// Harrington et al. (2007) hip joint centre regression (J Biomech 40:595–602), in the pelvis
/// frame: x = −0.24 PD − 9.9 mm, y = −0.30 PW − 10.9 mm, z = ±(0.33 PW + 7.3 mm) from the mid-ASIS
/// point, PW = inter-ASIS distance, PD = mid-ASIS to sacrum depth (mm). `right = true` for the
/// right hip. Inputs and output in metres, lab frame.
pub fn harrington_hjc(rasi: [f64; 3], lasi: [f64; 3], sacrum: [f64; 3], right: bool) -> [f64; 3] {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let cross = |a: [f64; 3], b: [f64; 3]| [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let unit = |a: [f64; 3]| {
        let n = dot(a, a).sqrt();
        [a[0] / n, a[1] / n, a[2] / n]
    };
    let mid = [(rasi[0] + lasi[0]) / 2.0, (rasi[1] + lasi[1]) / 2.0, (rasi[2] + lasi[2]) / 2.0];
    let z = unit(sub(rasi, lasi)); // to the right
    let fwd = sub(mid, sacrum);
    let x = unit(sub(fwd, [z[0] * dot(fwd, z), z[1] * dot(fwd, z), z[2] * dot(fwd, z)]));
    let y = cross(z, x);
    let pw = dot(sub(rasi, lasi), sub(rasi, lasi)).sqrt() * 1000.0;
    let pd = dot(fwd, x) * 1000.0;
    let lx = (-0.24 * pd - 9.9) / 1000.0;
    let ly = (-0.30 * pw - 10.9) / 1000.0;
    let lz = (0.33 * pw + 7.3) / 1000.0 * if right { 1.0 } else { -1.0 };
    [mid[0] + lx * x[0] + ly * y[0] + lz * z[0], mid[1] + lx * x[1] + ly * y[1] + lz * z[1], mid[2] + lx * x[2] + ly * y[2] + lz * z[2]]
}

struct Markers {
    time: Vec<f64>,
    rate: f64,
    /// filled 3D trajectories (m) of the markers used, by name
    traj: Vec<(String, Vec<[f64; 3]>)>,
    filled: Vec<serde_json::Value>,
    /// landmarks whose labels were found without the file's subject prefix: (key, given, file label)
    spelt: Vec<(String, String, String)>,
}

fn load_markers(c: &C3d, map: &crate::marker_map::MarkerMap) -> Result<Markers> {
    let ms = c.to_marker_set().map_err(|e| err!("{e}"))?;
    // the model's markers (internal names: the Helen Hayes labels the code was written with)
    // and the file labels the study's landmark map gives them
    let mut map = map.clone();
    let spelt = map.spell_for(c)?;
    let mut traj = Vec::new();
    let mut filled = Vec::new();
    for (key, name, label, desc) in &map.entries {
        let (name, label, desc) = (name.as_str(), label.as_str(), desc.as_deref());
        let i = find_marker(c, label, desc).map_err(|e| err!("{e} (landmark '{key}' of the [markers] preset \"{}\"; give [markers] landmarks {key} = \"<label>\")", map.preset))?;
        let mut v = ms.positions[i].clone();
        let mut runs = Vec::new();
        for d in 0..3 {
            let x: Vec<f64> = v.iter().map(|p| p[d]).collect();
            if x.iter().all(|x| x.is_finite()) {
                continue;
            }
            let gf = myodyn_signal::fill_gaps_spline(&x, MAX_GAP_FRAMES).map_err(|e| err!("{}: marker '{label}' (index {}): {e}", c.source.display(), i + 1))?;
            for (k, p) in v.iter_mut().enumerate() {
                p[d] = gf.values[k];
            }
            runs = gf.filled.clone();
        }
        if !runs.is_empty() {
            filled.push(json!({"marker": name, "frames_filled": runs.iter().map(|(a, b)| [a + 1, b + 1]).collect::<Vec<_>>()}));
        }
        traj.push((name.to_string(), v));
    }
    Ok(Markers { time: ms.time.clone(), rate: ms.rate_hz, traj, filled, spelt })
}

impl Markers {
    fn get(&self, n: &str) -> &[[f64; 3]] {
        &self.traj.iter().find(|(k, _)| k == n).expect("marker picked in load_markers").1
    }
}

// ---------------------------------------------------------------------------------------------
// The pipeline
// ---------------------------------------------------------------------------------------------

/// Everything a jump analysis produced.
#[derive(Debug, Clone)]
pub struct JumpResult {
    /// The run as a planar result (model, loads, kinematics), for the leg's tables.
    pub planar: PlanarResult,
    /// Whole-body motion.
    pub body: BodyMotion,
    /// Frame states.
    pub states: Vec<FrameState>,
    /// Measured summed ground reaction at the frames (filtered like the markers): `[F_x, F_y]`, N.
    pub grf_measured: Vec<[f64; 2]>,
    /// Measured sagittal centre of pressure at the frames, m (NaN in flight).
    pub cop_measured: Vec<f64>,
    /// Computed ground reaction λ* at the frames: `[R_x, R_y]`, N (0 in flight).
    pub grf_computed: Vec<[f64; 2]>,
    /// Computed centre of pressure, m (NaN in flight).
    pub cop_computed: Vec<f64>,
    /// Phases from the plates.
    pub phases: Vec<Phase>,
    /// Take-off and landing, s.
    pub flight: (f64, f64),
    /// Body mass used, kg.
    pub body_mass_kg: f64,
    /// Summary (everything `summary.json` holds apart from the generic parts).
    pub summary: serde_json::Map<String, serde_json::Value>,
    /// The muscle stage (hybrid actuation), if the study asks for it.
    pub muscles: Option<MuscleRun>,
}

/// Pelvis angle and angular velocity of the muscle set from body12's lower trunk (segment 0):
/// `θ_lower_trunk − LOWER_TRUNK_AXIS_IN_PELVIS`, `ω_lower_trunk`.
pub fn pelvis_from_lower_trunk(kin: &[SegmentKinematics]) -> PelvisSeries {
    use myodyn_muscle::leg23::{pelvis_angle_from_lower_trunk, LOWER_TRUNK_AXIS_IN_PELVIS};
    PelvisSeries {
        angle: kin.iter().map(|k| pelvis_angle_from_lower_trunk(k.p[0][2])).collect(),
        omega: kin.iter().map(|k| k.pd[0][2]).collect(),
        info: json!({"source": "body12 lower_trunk", "axis_in_pelvis_rad": LOWER_TRUNK_AXIS_IN_PELVIS,
            "rule": "pelvis angle = θ_lower_trunk − atan2(0.18, 0.01): the hip → lumbar line is perpendicular to V.Sacral → mid-ASIS, which is (0.18, −0.01) m in gait2392's pelvis frame (R.ASIS/L.ASIS (0.02, 0.03, ±0.128), V.Sacral (−0.16, 0.04, 0), gait2392_Scale_MarkerSet.xml)"}),
    }
}

/// The muscle stage of a body12 run: every frame's hip, knee and ankle torques shared among the
/// bilateral `leg23` muscles (pelvis from the lower trunk), improved reactions.
///
/// # Errors
/// A model without thigh → shank → foot, invalid options, inconsistent data sizes.
pub fn run_jump_muscles(planar: &PlanarResult, opts: &MuscleOptions, body_mass: f64) -> Result<MuscleRun> {
    let mut stage = MuscleStage::with_sides(&planar.model, body_mass, opts, true)?;
    let pelvis = pelvis_from_lower_trunk(&planar.kin);
    let mut frames: Vec<MuscleFrame> = Vec::with_capacity(planar.time.len());
    let mut infeasible = 0;
    for f in 0..planar.time.len() {
        let mut out = MuscleFrame::default();
        stage.frame(&planar.kin[f], &planar.loads[f], pelvis.angle[f], pelvis.omega[f], &mut out).with_context(|| format!("[muscles]: frame {} (t = {:.4} s)", f + 1, planar.time[f]))?;
        if matches!(out.sharing.outcome, myodyn_muscle::Outcome::Infeasible { .. }) && out.geometry_error.is_none() {
            infeasible += 1;
        }
        frames.push(out);
    }
    let joints = stage.segments.iter().map(|&s| planar.model.segments[s].joint.clone()).collect();
    Ok(MuscleRun { options: opts.clone(), muscles: stage.set.muscles.iter().map(|m| m.name.clone()).collect(), joints, segments: stage.segments, time: planar.time.clone(), frames, pelvis, set: stage.set, infeasible, body_mass, bilateral: true })
}

/// Jump phase of a frame: `"push_off"` (support before take-off), `"flight"`, `"landing"`
/// (support after landing).
pub fn jump_phase(r: &JumpResult, f: usize) -> &'static str {
    match r.states[f] {
        FrameState::Flight => "flight",
        FrameState::Support(_) if r.planar.time[f] < r.flight.0 => "push_off",
        FrameState::Support(_) => "landing",
    }
}

/// Facts of the muscle stage for summary.json: the generic ones of [`MuscleRun::summary`] plus
/// per-phase solved frames, peak muscle forces and the knee/hip/ankle reaction peaks of the
/// torque model vs the muscle model.
pub fn jump_muscle_summary(r: &JumpResult, mr: &MuscleRun, plots: bool) -> serde_json::Value {
    let p = &r.planar;
    let mut v = mr.summary(p, plots);
    let mag = |a: [f64; 2]| a[0].hypot(a[1]);
    let mut phases = serde_json::Map::new();
    for ph in ["push_off", "flight", "landing"] {
        let fr: Vec<usize> = (0..p.time.len()).filter(|&f| jump_phase(r, f) == ph).collect();
        let solved: Vec<usize> = fr.iter().copied().filter(|&f| mr.frames[f].is_solved()).collect();
        let mut reac = serde_json::Map::new();
        for (i, jn) in mr.joints.iter().enumerate() {
            let s = mr.segments[i];
            let det = solved.iter().map(|&f| mag(p.loads[f].reaction[s])).fold(0.0f64, f64::max);
            let mus = solved.iter().map(|&f| mag(mr.frames[f].reactions[i])).fold(0.0f64, f64::max);
            reac.insert(jn.clone(), json!({"torque_model_peak_n": det, "muscle_model_peak_n": mus, "ratio": mus / det}));
        }
        let peak: serde_json::Map<String, serde_json::Value> = mr.muscles.iter().enumerate().map(|(j, n)| (n.clone(), json!(solved.iter().map(|&f| mr.frames[f].sharing.forces[j]).fold(0.0f64, f64::max)))).collect();
        phases.insert(ph.into(), json!({"frames": fr.len(), "solved": solved.len(), "peak_muscle_force_n": peak, "reaction_peaks_on_solved_frames": reac}));
    }
    let o = v.as_object_mut().expect("summary is an object");
    o.insert("by_phase".into(), json!(phases));
    o.insert("net_torques_kept".into(), json!({"toe": "no muscle of leg23 crosses the MTP joint", "upper_body": ["lumbar", "neck", "shoulder", "elbow", "wrist"]}));
    v
}

fn filt(x: &[f64], fs: f64, cfg: &JumpConfig, what: &str) -> Result<Vec<f64>> {
    myodyn_signal::lowpass_zero_lag(x, fs, cfg.cutoff_hz, cfg.order).map_err(|e| err!("filtering {what}: {e}"))
}

fn filt_force(x: &[f64], fs: f64, cfg: &JumpConfig, what: &str) -> Result<Vec<f64>> {
    myodyn_signal::lowpass_zero_lag(x, fs, cfg.force_cutoff_hz, cfg.order).map_err(|e| err!("filtering {what}: {e}"))
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).sqrt()
    }
}

/// Run the jump analysis of a configuration.
pub fn analyse_jump(cfg: &JumpConfig) -> Result<JumpResult> {
    let c = c3d::read(&cfg.file).map_err(|e| err!("{e}"))?;
    let src = cfg.file.display().to_string();
    let mk = load_markers(&c, &cfg.markers)?;
    let nf = mk.time.len();
    if nf < 40 {
        bail!("{src}: {nf} marker frames are too few for a jump analysis (need 40)");
    }
    let dt = 1.0 / mk.rate;
    // --- sagittal basis
    let up = [0.0, 0.0, 1.0];
    // forward = up × (mean left → right ASIS direction): the pelvis faces forward; the feet
    // may point outwards
    let (rasi, lasi) = (mk.get("RASI"), mk.get("LASI"));
    let mut lat = [0.0; 3];
    for f in 0..nf {
        for d in 0..3 {
            lat[d] += rasi[f][d] - lasi[f][d];
        }
    }
    let fwd = [up[1] * lat[2] - up[2] * lat[1], up[2] * lat[0] - up[0] * lat[2], up[0] * lat[1] - up[1] * lat[0]];
    let names: Vec<String> = mk.traj.iter().map(|(n, _)| n.clone()).collect();
    let mut pts3: Vec<Vec<[f64; 3]>> = mk.traj.iter().map(|(_, v)| v.clone()).collect();
    // hip joint centre (3D, before projecting)
    for right in [true, false] {
        pts3.push((0..nf).map(|f| harrington_hjc(mk.get("RASI")[f], mk.get("LASI")[f], mk.get("VSAC")[f], right)).collect());
    }
    let sp = myodyn_kinematics::sagittal_projection_with_basis(&pts3, fwd, up).map_err(|e| err!("{src}: sagittal projection: {e}"))?;
    // --- filter every projected trajectory
    let mut p2: Vec<Vec<[f64; 2]>> = Vec::with_capacity(sp.points.len());
    for (k, tr) in sp.points.iter().enumerate() {
        let what = if k < names.len() { names[k].clone() } else { "hip joint centre".into() };
        let x: Vec<f64> = tr.iter().map(|p| p[0]).collect();
        let y: Vec<f64> = tr.iter().map(|p| p[1]).collect();
        let (xf, yf) = (filt(&x, mk.rate, cfg, &what)?, filt(&y, mk.rate, cfg, &what)?);
        p2.push(xf.into_iter().zip(yf).map(|(a, b)| [a, b]).collect());
    }
    let idx = |n: &str| names.iter().position(|k| k == n).unwrap();
    let m2 = |n: &str| &p2[idx(n)];
    // --- side: body12's leg and arm come from one side's markers (the model's limbs stand for
    // both sides). `auto` checks that the foot markers can be on a foot.
    let foot_check = |right: bool| -> FootCheck {
        let (kn, an, to) = if right { ("RKNE", "RANK", "R.TO") } else { ("LKNE", "LANK", "L.TO") };
        let hip = &p2[names.len() + usize::from(!right)];
        let ang = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
        let rel = |x: f64| x.sin().atan2(x.cos());
        let range = |v: Vec<f64>| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max) - v.iter().cloned().fold(f64::INFINITY, f64::min);
        let (k, a, t) = (m2(kn), m2(an), m2(to));
        FootCheck {
            toe_min_height_m: mk.get(to).iter().map(|p| p[2]).fold(f64::INFINITY, f64::min),
            ankle_angle_range_rad: range((0..nf).map(|f| rel(ang(a[f], t[f]) - ang(k[f], a[f]))).collect()),
            knee_angle_range_rad: range((0..nf).map(|f| rel(ang(k[f], a[f]) - ang(hip[f], k[f]))).collect()),
        }
    };
    let (check_r, check_l) = (foot_check(true), foot_check(false));
    let right = match cfg.side {
        SidePick::Right => true,
        SidePick::Left => false,
        SidePick::Auto => check_r.plausible() || !check_l.plausible(),
    };
    let side_json = {
        let c = |x: &FootCheck| json!({"toe_min_height_m": x.toe_min_height_m, "ankle_angle_range_rad": x.ankle_angle_range_rad,
            "knee_angle_range_rad": x.knee_angle_range_rad, "plausible": x.plausible()});
        json!({"requested": format!("{:?}", cfg.side).to_lowercase(), "used": if right { "right" } else { "left" },
            "checks": {"right": c(&check_r), "left": c(&check_l)},
            "rule": format!("a side's foot markers are implausible if its toe marker goes below {} m (the floor is z = 0) or the knee moves by more than 0.5 rad while the shank–foot angle moves by less than {} rad; auto uses the right side unless its markers are implausible and the left side's are not",
                FootCheck::MIN_TOE_HEIGHT_M, FootCheck::MIN_ANKLE_RANGE_RAD)})
    };
    let sd = |n: &'static str| -> &'static str {
        if right {
            return n;
        }
        match n {
            "RKNE" => "LKNE",
            "RANK" => "LANK",
            "R.TO" => "L.TO",
            "RHEE" => "LHEE",
            "RSHO" => "LSHO",
            "RELB" => "LELB",
            "RWRI" => "LWRI",
            other => other,
        }
    };
    let hip = &p2[names.len() + usize::from(!right)];
    // --- stature: given, or from the measured hip–knee, knee–ankle and hip–neck lengths against
    // de Leva's thigh, shank and MIDH–CERV lengths
    let dist = |a: [f64; 2], b: [f64; 2]| ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt();
    let mean = |v: &dyn Fn(usize) -> f64| (0..nf).map(v).sum::<f64>() / nf as f64;
    let neck: Vec<[f64; 2]> = (0..nf).map(|f| [(m2("RSHO")[f][0] + m2("LSHO")[f][0]) / 2.0, (m2("RSHO")[f][1] + m2("LSHO")[f][1]) / 2.0]).collect();
    let l_thigh = mean(&|f| dist(hip[f], m2(sd("RKNE"))[f]));
    let l_shank = mean(&|f| dist(m2(sd("RKNE"))[f], m2(sd("RANK"))[f]));
    let l_trunk = mean(&|f| dist(hip[f], neck[f]));
    let dl = myodyn_model::anthropometry::de_leva_male::LENGTH_M;
    let (height, height_source) = match cfg.height_m {
        Some(h) => (h, "given".to_string()),
        None => {
            let h = myodyn_model::anthropometry::de_leva_male::STATURE_M * (l_thigh + l_shank + l_trunk) / (dl[7] + dl[8] + dl[1] + dl[2] + dl[3]);
            (h, "estimated: de Leva's stature × (hip–knee + knee–ankle + hip–neck) / (thigh + shank + MIDH–CERV) of de Leva's table".to_string())
        }
    };
    let lens = body12_lengths(height);
    let (l_lt, l_toes, l_hand) = (lens[0], lens[4], lens[9]);
    // --- landmarks in BODY12_LANDMARKS order
    let pel: Vec<[f64; 2]> = (0..nf)
        .map(|f| {
            let mid = [(m2("RASI")[f][0] + m2("LASI")[f][0]) / 2.0, (m2("RASI")[f][1] + m2("LASI")[f][1]) / 2.0];
            let d = [mid[0] - m2("VSAC")[f][0], mid[1] - m2("VSAC")[f][1]];
            let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
            [hip[f][0] - l_lt * d[1] / n, hip[f][1] + l_lt * d[0] / n]
        })
        .collect();
    let shoulder_marker = m2(sd("RSHO")).clone();
    let xi_sh = {
        let mut s = [0.0; 2];
        for f in 0..nf {
            let l = ground_to_local(pel[f], neck[f], shoulder_marker[f]);
            s[0] += l[0] / nf as f64;
            s[1] += l[1] / nf as f64;
        }
        s
    };
    let shoulder: Vec<[f64; 2]> = (0..nf).map(|f| local_to_ground(pel[f], neck[f], xi_sh)).collect();
    let sh_dev = rms((0..nf).map(|f| dist(shoulder[f], shoulder_marker[f])));
    let mtp = m2(sd("R.TO")).clone();
    let toe_tip: Vec<[f64; 2]> = mtp.iter().map(|p| [p[0] + l_toes, p[1]]).collect();
    let (elb, wri) = (m2(sd("RELB")).clone(), m2(sd("RWRI")).clone());
    let hand_end: Vec<[f64; 2]> = (0..nf)
        .map(|f| {
            let d = [wri[f][0] - elb[f][0], wri[f][1] - elb[f][1]];
            let n = (d[0] * d[0] + d[1] * d[1]).sqrt();
            [wri[f][0] + l_hand * d[0] / n, wri[f][1] + l_hand * d[1] / n]
        })
        .collect();
    let lm: Vec<Vec<[f64; 2]>> = vec![hip.clone(), pel, m2(sd("RKNE")).clone(), m2(sd("RANK")).clone(), mtp, toe_tip, neck, m2("THEA").clone(), shoulder, elb, wri, hand_end];
    debug_assert_eq!(lm.len(), BODY12_LANDMARKS.len());
    // --- spec with the data's lengths and the shoulder's place
    let mut spec: PlanarSpec = body12_spec();
    spec.segments[7].attach = Some(xi_sh);
    let names_l = spec.landmarks();
    let mut mean_len = Vec::new();
    for s in &spec.segments {
        let a = names_l.iter().position(|n| n == &s.proximal).unwrap();
        let b = names_l.iter().position(|n| n == &s.distal).unwrap();
        mean_len.push(mean(&|f| dist(lm[a][f], lm[b][f])));
    }
    // --- kinematics (unit-mass model first: the COM needs only the fractions)
    let unit_model = spec.resolve(1.0, &mean_len).map_err(|e| err!("{e}"))?;
    let (kin, pks) = segment_kinematics(&unit_model, &lm, dt);
    let body_unit = body_motion(&unit_model, &kin);
    // --- plates
    let pf = c.force_platforms().map_err(|e| err!("{e}"))?;
    if pf.is_empty() {
        bail!("{src}: no force platform in the FORCE_PLATFORM group");
    }
    let raw: Vec<_> = pf.iter().map(|p| p.data(&c, &PlatformOptions::default())).collect::<std::result::Result<_, _>>().map_err(|e| err!("{e}"))?;
    let ta = raw[0].time.clone();
    let sum_up = |d: &[myodyn_mocap::c3d::platform::PlatformData]| -> Vec<f64> { (0..ta.len()).map(|i| d.iter().map(|p| p.force[i][2]).sum()).collect() };
    let fz_raw = sum_up(&raw);
    let prov = detect_phases(&ta, &fz_raw, cfg.offset_detect_n);
    let prov_flight = main_flight(&prov).ok_or_else(|| err!("{src}: no flight phase (summed vertical force below {} N between two supports) to take the plate offset from", cfg.offset_detect_n))?;
    let win = (prov_flight.0 + 0.05, prov_flight.1 - 0.05);
    let mut offsets = Vec::new();
    let data: Vec<_> = if cfg.remove_flight_offset {
        if win.1 <= win.0 {
            bail!("{src}: the provisional flight {:.4}–{:.4} s is too short to measure the plate offset", prov_flight.0, prov_flight.1);
        }
        for (k, d) in raw.iter().enumerate() {
            let idx: Vec<usize> = (0..ta.len()).filter(|&i| ta[i] >= win.0 && ta[i] <= win.1).collect();
            let m = idx.iter().map(|&i| d.force[i][2]).sum::<f64>() / idx.len() as f64;
            offsets.push(json!({"platform": k + 1, "mean_vertical_force_in_flight_n": m}));
        }
        pf.iter()
            .map(|p| p.data(&c, &PlatformOptions { offset_window_s: Some(win), ..Default::default() }))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(|e| err!("{e}"))?
    } else {
        raw.clone()
    };
    let fz = sum_up(&data);
    let proj_f = |v: [f64; 3]| v[0] * sp.forward[0] + v[1] * sp.forward[1] + v[2] * sp.forward[2];
    let fx: Vec<f64> = (0..ta.len()).map(|i| data.iter().map(|p| proj_f(p.force[i])).sum()).collect();
    let cop_a: Vec<f64> = (0..ta.len())
        .map(|i| {
            let (mut s, mut w) = (0.0, 0.0);
            for p in &data {
                if p.cop[i][0].is_finite() && p.force[i][2] > 0.0 {
                    s += proj_f(p.cop[i]) * p.force[i][2];
                    w += p.force[i][2];
                }
            }
            if w > cfg.threshold_n {
                s / w
            } else {
                f64::NAN
            }
        })
        .collect();
    let ground_y = pf.iter().flat_map(|p| p.corners.iter().map(|c| c[2])).sum::<f64>() / (4 * pf.len()) as f64;
    let phases = detect_phases(&ta, &fz, cfg.threshold_n);
    let (take_off, landing) = main_flight(&phases).ok_or_else(|| err!("{src}: no flight between two support phases at the {} N threshold", cfg.threshold_n))?;
    // forces at the frames: filtered at the analog rate, then the sample at each frame time
    let fa = c.analog.rate_hz;
    let (fzf, fxf) = (filt_force(&fz, fa, cfg, "summed vertical force")?, filt_force(&fx, fa, cfg, "summed horizontal force")?);
    let at_frames = |v: &[f64]| -> Vec<f64> { mk.time.iter().map(|&t| interp(&ta, v, t)).collect() };
    let (fz_fr, fx_fr) = (at_frames(&fzf), at_frames(&fxf));
    let cop_fr: Vec<f64> = mk.time.iter().map(|&t| {
        let i = ta.partition_point(|&v| v < t - 1e-9).min(ta.len() - 1);
        cop_a[i]
    }).collect();
    // --- body mass
    let g = spec.gravity;
    let com_y: Vec<f64> = body_unit.com.iter().map(|p| p[1]).collect();
    let com_vy: Vec<f64> = body_unit.com_v.iter().map(|p| p[1]).collect();
    let com_ay: Vec<f64> = body_unit.com_a.iter().map(|p| p[1]).collect();
    let edge = (mk.rate / cfg.cutoff_hz).ceil() as usize;
    let est = estimate_mass(&MassInputs {
        t_analog: &ta,
        fz_analog: &fz,
        time: &mk.time,
        com_y: &com_y,
        com_vy: &com_vy,
        com_ay: &com_ay,
        fz_frames: &fz_fr,
        take_off,
        landing,
        g,
        cutoff_hz: cfg.cutoff_hz,
        edge_frames: edge,
    })?;
    let (body_mass, mass_source) = match cfg.mass_kg {
        Some(m) => (m, cfg.mass_source.clone().unwrap_or_else(|| "given in the study".to_string())),
        None => (est[0].mass_kg, format!("estimated from the data: {} route (see body_mass_estimates)", est[0].route)),
    };
    let model = spec.resolve(body_mass, &mean_len).map_err(|e| err!("{e}"))?;
    let body = body_motion(&model, &kin);
    // --- frame states
    let mut states = vec![FrameState::Flight; nf];
    let heel: Vec<f64> = m2(sd("RHEE")).iter().map(|p| p[1]).collect();
    for ph in phases.iter().filter(|p| p.kind == PhaseKind::Support) {
        // frames in [start, end), the last frame included when the phase runs to the end
        let fr: Vec<usize> = (0..nf).filter(|&f| mk.time[f] >= ph.start_s && (mk.time[f] < ph.end_s || (f == nf - 1 && ph.end_s >= mk.time[nf - 1]))).collect();
        if fr.is_empty() {
            continue;
        }
        let hmin = fr.iter().map(|&f| heel[f]).fold(f64::INFINITY, f64::min);
        for &f in &fr {
            states[f] = FrameState::Support(if heel[f] - hmin > cfg.heel_rise_m { ContactMode::Toes } else { ContactMode::FlatFoot });
        }
    }
    // --- inverse dynamics
    let loads = inverse_dynamics_frames(&model, cfg.formulation, &kin, &pks, &states, &mk.time)?;
    // natural vs projection on the same frames (data are not exactly rigid: report the difference)
    let other = match cfg.formulation {
        Formulation::Projection => Formulation::Natural,
        Formulation::Natural => Formulation::Projection,
    };
    let loads_other = inverse_dynamics_frames(&model, other, &kin, &pks, &states, &mk.time)?;
    let tau_scale = loads.iter().flat_map(|l| l.torque.iter()).fold(0.0f64, |a, b| a.max(b.abs()));
    let tau_diff = loads.iter().zip(&loads_other).flat_map(|(a, b)| a.torque.iter().zip(&b.torque).map(|(x, y)| (x - y).abs())).fold(0.0f64, f64::max);
    // --- computed vs measured ground reaction
    let mut grf_c = vec![[0.0; 2]; nf];
    let mut cop_c = vec![f64::NAN; nf];
    for f in 0..nf {
        if let FrameState::Support(m) = states[f] {
            let w = loads[f].contact[0];
            grf_c[f] = [w[0], w[1]];
            cop_c[f] = cop_from_wrench(w, contact_for(m, &kin[f]).point, ground_y);
        }
    }
    let grf_m: Vec<[f64; 2]> = (0..nf).map(|f| [fx_fr[f], fz_fr[f]]).collect();
    let push: Vec<usize> = (0..nf).filter(|&f| mk.time[f] < take_off && matches!(states[f], FrameState::Support(_))).collect();
    let land_fr: Vec<usize> = (0..nf).filter(|&f| mk.time[f] > landing && matches!(states[f], FrameState::Support(_))).collect();
    let grf_rms = rms(push.iter().map(|&f| grf_c[f][1] - grf_m[f][1]));
    let grf_peak = push.iter().map(|&f| grf_m[f][1]).fold(f64::NEG_INFINITY, f64::max);
    let grf_rms_x = rms(push.iter().map(|&f| grf_c[f][0] - grf_m[f][0]));
    let grf_rms_land = rms(land_fr.iter().map(|&f| grf_c[f][1] - grf_m[f][1]));
    let grf_rms_raw = rms(push.iter().map(|&f| grf_c[f][1] - interp(&ta, &fz, mk.time[f])));
    let cop_rms = rms(push.iter().filter(|&&f| cop_c[f].is_finite() && cop_fr[f].is_finite()).map(|&f| cop_c[f] - cop_fr[f]));
    // --- flight: COM parabola, angular momentum, residuals
    let fl: Vec<usize> = (0..nf).filter(|&f| mk.time[f] > take_off + 2.0 * dt && mk.time[f] < landing - 2.0 * dt).collect();
    let tfl: Vec<f64> = fl.iter().map(|&f| mk.time[f]).collect();
    let yfl: Vec<f64> = fl.iter().map(|&f| body.com[f][1]).collect();
    let xfl: Vec<f64> = fl.iter().map(|&f| body.com[f][0]).collect();
    let (cy, sy) = fit_parabola(&tfl, &yfl).ok_or_else(|| err!("{src}: {} flight frames are too few to fit the COM parabola", fl.len()))?;
    let (cx, _) = fit_parabola(&tfl, &xfl).unwrap();
    let g_fit = -2.0 * cy[2];
    let hfl: Vec<f64> = fl.iter().map(|&f| body.angular_momentum[f]).collect();
    let (hmin, hmax) = hfl.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| (a.min(h), b.max(h)));
    let h_mean = hfl.iter().sum::<f64>() / hfl.len() as f64;
    let res_rms: Vec<f64> = (0..3).map(|c| rms(fl.iter().map(|&f| loads[f].residual[c]))).collect();
    let res_max: Vec<f64> = (0..3).map(|c| fl.iter().map(|&f| loads[f].residual[c].abs()).fold(0.0, f64::max)).collect();
    // --- summary
    let ev = |n: &str| c.events.iter().find(|e| e.name() == n).map(|e| e.time_s);
    let bw = body_mass * g;
    let mut s = serde_json::Map::new();
    s.insert("body_mass_kg".into(), json!(body_mass));
    s.insert("body_mass_source".into(), json!(mass_source));
    s.insert("body_mass_estimates".into(), json!(est));
    s.insert("body_mass_routes_relative_difference".into(), json!((est[0].mass_kg - est[1].mass_kg).abs() / est[0].mass_kg));
    s.insert("body_weight_n".into(), json!(bw));
    s.insert("height_m".into(), json!(height));
    s.insert("height_source".into(), json!(height_source));
    s.insert("flight_gravity_mps2".into(), json!(g_fit));
    s.insert("flight_gravity_standard_error_mps2".into(), json!(2.0 * sy));
    s.insert("flight_com_horizontal_acceleration_mps2".into(), json!(2.0 * cx[2]));
    s.insert("flight_angular_momentum_drift".into(), json!(hmax - hmin));
    s.insert("flight_angular_momentum_mean".into(), json!(h_mean));
    s.insert("flight_angular_momentum_note".into(), json!("kg m²/s about the whole-body COM, CCW +; drift = max − min over the flight frames used for the parabola"));
    s.insert("flight_frames_used".into(), json!({"count": fl.len(), "from_s": tfl.first(), "to_s": tfl.last(), "rule": "frames more than 2 frame intervals after take-off and before landing"}));
    s.insert("flight_residuals".into(), json!({"rms": {"fx_n": res_rms[0], "fy_n": res_rms[1], "mz_nm": res_rms[2]}, "max_abs": {"fx_n": res_max[0], "fy_n": res_max[1], "mz_nm": res_max[2]},
        "rms_fy_over_body_weight": res_rms[1] / bw,
        "meaning": "seed 000 §5: the r = 3 uncontrolled-subspace equations (external force − rate of momentum, x and y; moment about the hip − rate of angular momentum); zero for exact data"}));
    s.insert("phases".into(), json!(phases));
    s.insert("take_off_s".into(), json!(take_off));
    s.insert("landing_s".into(), json!(landing));
    s.insert("flight_time_s".into(), json!(landing - take_off));
    s.insert("events_in_file".into(), json!({"take_off_s": ev("Take-Off"), "landing_s": ev("Landing"),
        "take_off_difference_s": ev("Take-Off").map(|t| take_off - t), "landing_difference_s": ev("Landing").map(|t| landing - t)}));
    s.insert("phase_threshold_n".into(), json!(cfg.threshold_n));
    s.insert("plate_offset".into(), json!({"removed": cfg.remove_flight_offset, "window_s": [win.0, win.1], "detect_below_n": cfg.offset_detect_n, "per_platform": offsets}));
    s.insert("grf_rms_error_n".into(), json!(grf_rms));
    s.insert("grf_push_off_peak_n".into(), json!(grf_peak));
    s.insert("grf_rms_error_fraction_of_peak".into(), json!(grf_rms / grf_peak));
    s.insert("grf_comparison".into(), json!({
        "push_off_frames": push.len(),
        "vertical_rms_n": grf_rms,
        "vertical_rms_vs_unfiltered_plates_n": grf_rms_raw,
        "horizontal_rms_n": grf_rms_x,
        "cop_rms_m": cop_rms,
        "landing_vertical_rms_n": grf_rms_land,
        "landing_frames": land_fr.len(),
        "rule": "computed λ* (contact constraints of seed 000 eq. 11, no plate data used) against the summed plates low-passed like the markers; push-off = the support phase before take-off (the trial starts in the countermovement)",
    }));
    let n_toes = states.iter().filter(|s| **s == FrameState::Support(ContactMode::Toes)).count();
    let n_flat = states.iter().filter(|s| **s == FrameState::Support(ContactMode::FlatFoot)).count();
    s.insert("contact_modes".into(), json!({"flat_foot_frames": n_flat, "toes_frames": n_toes, "heel_rise_m": cfg.heel_rise_m,
        "rule": "support frames with the heel marker (RHEE, or LHEE for the left side) more than heel_rise_m above its lowest height in that support phase are 'on the toes' (contact on the toes about the toe joint), the others 'flat foot' (contact on the foot about the ankle)"}));
    s.insert("formulations".into(), json!({"used": cfg.formulation.name(), "max_abs_torque_difference_to_the_other_nm": tau_diff, "relative": tau_diff / tau_scale,
        "note": "the marker landmarks are not an exactly rigid motion, so the natural (point accelerations) and projection (segment accelerations) formulations differ by the data's non-rigidity; on rigid motions they agree to 1e-9 (tests)"}));
    s.insert("side".into(), side_json);
    s.insert("landmark_rules".into(), json!(LANDMARK_RULES.iter().map(|(k, v)| (k.to_string(), json!(v))).collect::<serde_json::Map<_, _>>()));
    s.insert("markers_filled".into(), json!(mk.filled));
    // the landmark map, when it is not the default Helen Hayes one (the default is documented)
    if !cfg.markers.is_default(crate::marker_map::BODY12_KEYS) || !mk.spelt.is_empty() {
        let mut m = cfg.markers.describe();
        m["labels_without_subject_prefix"] = json!(mk.spelt.iter().map(|(k, g, f)| json!({"landmark": k, "given": g, "file_label": f})).collect::<Vec<_>>());
        s.insert("marker_map".into(), m);
    }
    s.insert("shoulder_attach".into(), json!({"xi_eta": xi_sh, "rsho_rms_distance_m": sh_dev}));
    s.insert("sagittal_basis".into(), json!({"forward": sp.forward, "up": sp.up, "rule": "up = lab +Z; forward = up × (mean LASI → RASI direction), so that lateral = forward × up points to the subject's right"}));
    s.insert("filter".into(), json!({"cutoff_hz": cfg.cutoff_hz, "forces_cutoff_hz": cfg.force_cutoff_hz, "order": cfg.order, "applied_to": "projected markers (120 Hz) and plate forces (600 Hz), zero-lag Butterworth (filtfilt); the same cut-off (the default) keeps computed and measured forces comparable (Kristianslund et al. 2012, J Biomech 45:666)"}));
    s.insert("ground_height_m".into(), json!(ground_y));
    let time = mk.time.clone();
    let contact: Vec<bool> = states.iter().map(|s| matches!(s, FrameState::Support(_))).collect();
    let planar = PlanarResult { model, formulation: cfg.formulation, time, loads, kin, contact, facts: serde_json::Map::new() };
    let muscles = match &cfg.muscles {
        None => {
            s.insert("actuation".into(), json!("net joint torques at the 9 joints (the deterministic variant of seed 000); add [muscles] set = \"leg23\" for the hybrid of 23 muscle forces at hip, knee and ankle"));
            None
        }
        Some(o) => {
            let mr = run_jump_muscles(&planar, o, body_mass)?;
            s.insert("actuation".into(), json!(format!("hybrid (seed 000 §2): hip, knee and ankle torques shared among the 23 muscle forces of leg23 (bilateral elements, criterion {}); net torques at the toe joint (no muscle crosses the MTP joint) and the 5 upper-body joints", o.criterion_name)));
            Some(mr)
        }
    };
    Ok(JumpResult { planar, body, states, grf_measured: grf_m, cop_measured: cop_fr, grf_computed: grf_c, cop_computed: cop_c, phases, flight: (take_off, landing), body_mass_kg: body_mass, summary: s, muscles })
}

/// Segment kinematics (projection: `p` from each segment's two landmarks, 3-point central
/// differences) and point kinematics (natural: differences of the landmarks) of landmark
/// trajectories `lm[point][frame]` sampled every `dt` s.
pub fn segment_kinematics(model: &PlanarModel, lm: &[Vec<[f64; 2]>], dt: f64) -> (Vec<SegmentKinematics>, Vec<PointKinematics>) {
    let nf = lm[0].len();
    let mut kin: Vec<SegmentKinematics> = (0..nf).map(|_| SegmentKinematics::zeros(model.n_segments())).collect();
    for (i, s) in model.segments.iter().enumerate() {
        let (a, b) = (&lm[s.prox], &lm[s.dist]);
        let mut ser = [Vec::with_capacity(nf), Vec::with_capacity(nf), Vec::with_capacity(nf)];
        for f in 0..nf {
            let cpos = s.com_position(a[f], b[f]);
            ser[0].push(cpos[0]);
            ser[1].push(cpos[1]);
            ser[2].push((b[f][1] - a[f][1]).atan2(b[f][0] - a[f][0]));
        }
        crate::planar::unwrap(&mut ser[2]);
        for (c, v) in ser.iter().enumerate() {
            let d1 = myodyn_signal::derivative(v, dt, DiffScheme::Central3);
            let d2 = myodyn_signal::second_derivative(v, dt, DiffScheme::Central3);
            for f in 0..nf {
                kin[f].p[i][c] = v[f];
                kin[f].pd[i][c] = d1[f];
                kin[f].pdd[i][c] = d2[f];
            }
        }
        for f in 0..nf {
            kin[f].prox[i] = a[f];
            kin[f].dist[i] = b[f];
        }
    }
    let np = model.points.len();
    let mut pks: Vec<PointKinematics> = (0..nf).map(|_| PointKinematics::zeros(np)).collect();
    for k in 0..np {
        for c in 0..2 {
            let v: Vec<f64> = lm[k].iter().map(|p| p[c]).collect();
            let d1 = myodyn_signal::derivative(&v, dt, DiffScheme::Central3);
            let d2 = myodyn_signal::second_derivative(&v, dt, DiffScheme::Central3);
            for f in 0..nf {
                pks[f].r[k][c] = v[f];
                pks[f].v[k][c] = d1[f];
                pks[f].a[k][c] = d2[f];
            }
        }
    }
    (kin, pks)
}

// ---------------------------------------------------------------------------------------------
// Outputs
// ---------------------------------------------------------------------------------------------

/// `(jump result) => (its tables, plots and summary.json staged in out)`.
pub fn stage_jump(r: &JumpResult, out: &mut OutputSet, plots: bool, study: &Path) -> Result<()> {
    let p = &r.planar;
    let t = output::tables(p);
    let nf = p.time.len();
    out.write_csv("joint_moments.csv", &t.moments)?;
    out.write_csv("joint_reactions.csv", &t.reactions)?;
    out.write_csv("kinematics.csv", &t.kinematics)?;
    out.write_csv("joint_powers.csv", &t.powers)?;
    let bm = r.body_mass_kg;
    let bw = bm * p.model.gravity;
    let mut norm = Table::new("joint_moments_per_kg", p.time.clone());
    for (n, v) in t.moments.columns.iter().filter(|(n, _)| n.ends_with("_moment")) {
        norm.push(format!("{n}_per_kg"), v.iter().map(|x| x / bm).collect());
    }
    out.write_csv("joint_moments_per_kg.csv", &norm)?;
    let mode = |s: &FrameState| match s {
        FrameState::Flight => 0.0,
        FrameState::Support(ContactMode::FlatFoot) => 1.0,
        FrameState::Support(ContactMode::Toes) => 2.0,
    };
    let mut grf = Table::new("ground_reaction", p.time.clone());
    grf.push("contact_mode", r.states.iter().map(mode).collect());
    grf.push("measured_fx_n", r.grf_measured.iter().map(|v| v[0]).collect());
    grf.push("measured_fy_n", r.grf_measured.iter().map(|v| v[1]).collect());
    grf.push("computed_fx_n", r.grf_computed.iter().map(|v| v[0]).collect());
    grf.push("computed_fy_n", r.grf_computed.iter().map(|v| v[1]).collect());
    grf.push("measured_cop_x_m", r.cop_measured.clone());
    grf.push("computed_cop_x_m", r.cop_computed.clone());
    grf.push("measured_fy_bw", r.grf_measured.iter().map(|v| v[1] / bw).collect());
    grf.push("computed_fy_bw", r.grf_computed.iter().map(|v| v[1] / bw).collect());
    out.write_csv("ground_reaction.csv", &grf)?;
    let mut com = Table::new("com", p.time.clone());
    for (c, ax) in ["x", "y"].iter().enumerate() {
        com.push(format!("com_{ax}_m"), r.body.com.iter().map(|v| v[c]).collect());
        com.push(format!("com_v{ax}_mps"), r.body.com_v.iter().map(|v| v[c]).collect());
        com.push(format!("com_a{ax}_mps2"), r.body.com_a.iter().map(|v| v[c]).collect());
    }
    com.push("angular_momentum_kgm2ps", r.body.angular_momentum.clone());
    out.write_csv("com.csv", &com)?;
    let fl: Vec<usize> = (0..nf).filter(|&f| r.states[f] == FrameState::Flight && p.time[f] > r.flight.0 && p.time[f] < r.flight.1).collect();
    let mut res = Table::new("flight_residuals", fl.iter().map(|&f| p.time[f]).collect());
    for (c, n) in ["residual_fx_n", "residual_fy_n", "residual_mz_nm"].iter().enumerate() {
        res.push(*n, fl.iter().map(|&f| p.loads[f].residual[c]).collect());
    }
    res.push("residual_fy_bw", fl.iter().map(|&f| p.loads[f].residual[1] / bw).collect());
    out.write_csv("flight_residuals.csv", &res)?;
    let support: Vec<(f64, f64)> = r.phases.iter().filter(|ph| ph.kind == PhaseKind::Support).map(|ph| (ph.start_s, ph.end_s)).collect();
    if plots {
        let time = &p.time;
        let mk = |tab: &Table, f: &dyn Fn(&str) -> bool| -> Vec<(String, Vec<f64>)> { tab.columns.iter().filter(|(n, _)| f(n)).map(|(n, v)| (n.clone(), v.clone())).collect() };
        let ser = |v: &[(String, Vec<f64>)], x: &[f64]| -> Vec<(String, Vec<f64>, Vec<f64>)> { v.iter().map(|(n, y)| (n.clone(), x.to_vec(), y.clone())).collect() };
        let mom = mk(&norm, &|_| true);
        let owned = ser(&mom, time);
        let series: Vec<Series> = owned.iter().map(|(n, x, y)| Series { label: n.clone(), x, y, dashed: false }).collect();
        figure(&out.staged_path("joint_moments_per_kg.svg"), "body12 net joint moments per body mass", "time (s)", &[Panel { title: "moment of the proximal segment on the distal one, CCW +, per kg".into(), y_label: "moment (N·m/kg)".into(), series }], &support)?;
        let g_m: Vec<f64> = r.grf_measured.iter().map(|v| v[1] / bw).collect();
        let g_c: Vec<f64> = r.grf_computed.iter().map(|v| v[1] / bw).collect();
        let gx_m: Vec<f64> = r.grf_measured.iter().map(|v| v[0] / bw).collect();
        let gx_c: Vec<f64> = r.grf_computed.iter().map(|v| v[0] / bw).collect();
        figure(
            &out.staged_path("ground_reaction.svg"),
            "Ground reaction: computed λ* (model) vs measured (plates summed)",
            "time (s)",
            &[
                Panel { title: "vertical".into(), y_label: "force (BW)".into(), series: vec![Series { label: "measured".into(), x: time, y: &g_m, dashed: false }, Series { label: "computed λ*".into(), x: time, y: &g_c, dashed: true }] },
                Panel { title: "horizontal".into(), y_label: "force (BW)".into(), series: vec![Series { label: "measured".into(), x: time, y: &gx_m, dashed: false }, Series { label: "computed λ*".into(), x: time, y: &gx_c, dashed: true }] },
            ],
            &support,
        )?;
        let cy: Vec<f64> = r.body.com.iter().map(|v| v[1]).collect();
        let h = r.body.angular_momentum.clone();
        figure(
            &out.staged_path("com_and_angular_momentum.svg"),
            "Whole-body centre of mass and angular momentum",
            "time (s)",
            &[
                Panel { title: "COM height".into(), y_label: "y (m)".into(), series: vec![Series { label: "COM".into(), x: time, y: &cy, dashed: false }] },
                Panel { title: "angular momentum about the COM".into(), y_label: "H (kg m²/s)".into(), series: vec![Series { label: "H".into(), x: time, y: &h, dashed: false }] },
            ],
            &support,
        )?;
        let rt = res.time.clone();
        let cols: Vec<(String, Vec<f64>)> = res.columns.iter().filter(|(n, _)| !n.ends_with("_bw")).cloned().collect();
        let series: Vec<Series> = cols.iter().map(|(n, y)| Series { label: n.clone(), x: &rt, y, dashed: false }).collect();
        figure(&out.staged_path("flight_residuals.svg"), "Flight residuals (seed 000 §5)", "time (s)", &[Panel { title: "uncontrolled-subspace equations".into(), y_label: "N or N·m".into(), series }], &[])?;
    }
    let mut summary = json!({
        "myodyn_version": env!("CARGO_PKG_VERSION"),
        "study": study.display().to_string(),
        "model": p.model.name,
        "formulation": p.formulation.name(),
        "frames": nf,
        "time_range_s": [p.time[0], p.time[nf - 1]],
        "segments": p.model.segments.iter().map(|s| json!({"name": s.name, "joint": s.joint, "mass_kg": s.mass, "com_fraction": s.com[0], "inertia_kg_m2": s.inertia, "length_m": s.length,
            "proximal": p.model.points[s.prox], "distal": p.model.points[s.dist]})).collect::<Vec<_>>(),
        "conventions": {
            "joint_moments": "N·m; moment of the proximal segment ON the distal one, CCW +, x forward, y up; each limb joint carries both sides",
            "joint_moments_per_kg": "N·m/kg of body mass",
            "ground_reaction": "N on the body (plates summed), CoP along x (m); *_bw in body weights; contact_mode 0 flight, 1 flat foot, 2 toes",
        },
    });
    if let Some(mr) = &r.muscles {
        mr.stage(out, p, None, plots)?;
    }
    let obj = summary.as_object_mut().unwrap();
    if let Some(mr) = &r.muscles {
        obj.insert("muscles".into(), jump_muscle_summary(r, mr, plots));
    }
    for (k, v) in &r.summary {
        obj.insert(k.clone(), v.clone());
    }
    let mut files: Vec<serde_json::Value> = out.files().iter().map(|f| json!(f)).collect();
    files.push(json!("summary.json"));
    obj.insert("files".into(), json!(files));
    out.write_json("summary.json", &summary)?;
    Ok(())
}

/// The trial stage of a jump: the body mass and the phases, found once per trial from the
/// trial's own data, whatever model is analysed.
#[derive(Debug, Clone)]
pub struct TrialJump {
    /// Support and flight phases from the summed plates (offset removed, `threshold_n`).
    pub phases: Vec<Phase>,
    /// Take-off and landing, s.
    pub flight: (f64, f64),
    /// The two independent estimates (impulse–momentum, support least squares).
    pub estimates: Vec<MassEstimate>,
    /// The body mass used (kg): the study's `[subject] mass_kg`, else the impulse–momentum route.
    pub body_mass_kg: f64,
    /// Where it came from.
    pub body_mass_source: String,
    /// The window (s) over which each plate's offset was measured, if removed.
    pub offset_window_s: Option<(f64, f64)>,
}

impl TrialJump {
    /// A warning when the study's `[subject] mass_kg` disagrees with the plates: more than 5 %
    /// and more than three times the estimate's uncertainty from the impulse–momentum route
    /// (the given mass is still used; a wrong one scales every segment's inertia and every
    /// moment per kg).
    pub fn mass_warning(&self, study: &crate::study::Study) -> Option<String> {
        let m = study.subject.mass_kg?;
        let e = self.estimates.first()?;
        let d = (m - e.mass_kg).abs();
        (d > 0.05 * e.mass_kg && d > 3.0 * e.uncertainty_kg).then(|| {
            format!("body mass: [subject] mass_kg = {m} kg, but the plates and the markers' centre of mass give {:.2} ± {:.2} kg ({} route; summary.json → body_mass_estimates): the given mass is used; check it (kg, not lb) and the plate calibration", e.mass_kg, e.uncertainty_kg, e.route)
        })
    }
}

/// `(jump C3D, [subject], [forces] threshold and offset settings) => (phases, body mass with
/// its two-route uncertainty)`. The centre of mass it needs comes from the markers through the
/// de Leva (1996) segment fractions of the 10-segment planar body, with the foot side chosen by
/// the foot-marker check (`auto`) and a fixed [`TRIAL_COM_CUTOFF_HZ`] low-pass: it depends
/// neither on the model analysed nor on the study's cut-off.
pub fn trial_jump(study: &crate::study::Study, path: &Path) -> Result<TrialJump> {
    let mut cfg = JumpConfig::from_study(study, path)?;
    cfg.cutoff_hz = TRIAL_COM_CUTOFF_HZ;
    cfg.force_cutoff_hz = TRIAL_COM_CUTOFF_HZ;
    cfg.order = 2;
    cfg.side = SidePick::Auto;
    cfg.muscles = None;
    cfg.formulation = Formulation::Projection;
    cfg.mass_kg = None;
    let r = analyse_jump(&cfg).with_context(|| format!("trial stage (body mass and phases) of {}", path.display()))?;
    let estimates: Vec<MassEstimate> = r.summary.get("body_mass_estimates").and_then(|v| v.as_array()).map(|a| a.iter().filter_map(|e| Some(MassEstimate {
        route: e.get("route")?.as_str()?.to_string(),
        mass_kg: e.get("mass_kg")?.as_f64()?,
        uncertainty_kg: e.get("uncertainty_kg")?.as_f64()?,
        description: e.get("description")?.as_str()?.to_string(),
    })).collect()).unwrap_or_default();
    let (body_mass_kg, body_mass_source) = match study.subject.mass_kg {
        Some(m) => (m, "study ([subject] mass_kg)".to_string()),
        None => (r.body_mass_kg, format!("estimated from the plates and the markers' centre of mass: {} route (summary.json → body_mass_estimates)", estimates.first().map_or("impulse_momentum", |e| e.route.as_str()))),
    };
    let offset_window_s = r.summary.get("plate_offset").and_then(|p| p.get("window_s")).and_then(|w| Some((w.get(0)?.as_f64()?, w.get(1)?.as_f64()?))).filter(|_| cfg.remove_flight_offset);
    Ok(TrialJump { phases: r.phases, flight: r.flight, estimates, body_mass_kg, body_mass_source, offset_window_s })
}

impl TrialJump {
    /// The phases as summary rows.
    pub fn phase_rows(&self) -> Vec<crate::runner::PhaseRow> {
        self.phases.iter().map(|p| crate::runner::PhaseRow { kind: if p.kind == PhaseKind::Support { "support".into() } else { "flight".into() }, side: None, start_s: p.start_s, end_s: p.end_s }).collect()
    }
}

/// summary.json → gait → why, for the jumps (body12, body44).
pub const JUMP_NO_GAIT: &str = "a jump has no gait cycles (no foot strike to foot strike of one side): no events.csv, gait_cycles.csv, gait_cycles_mean.csv or spatiotemporal.csv; the phases are support and flight";

/// `(body12 study) => (its files staged in out)`: the trial stage, then body12's analysis with
/// that body mass and those phases.
pub fn run_body12(study: &crate::study::Study, path: &Path, out: &mut OutputSet) -> Result<crate::runner::Staged> {
    let trial = trial_jump(study, path)?;
    let mut cfg = JumpConfig::from_study(study, path)?;
    cfg.mass_kg = Some(trial.body_mass_kg);
    cfg.mass_source = Some(trial.body_mass_source.clone());
    let mut r = analyse_jump(&cfg).with_context(|| format!("jump study {}", path.display()))?;
    r.summary.insert("body_mass_estimates".into(), json!(trial.estimates));
    if trial.estimates.len() == 2 {
        r.summary.insert("body_mass_routes_relative_difference".into(), json!((trial.estimates[0].mass_kg - trial.estimates[1].mass_kg).abs() / trial.estimates[0].mass_kg));
    }
    let mut warnings: Vec<String> = trial.mass_warning(study).into_iter().collect();
    if let Some(side) = r.summary.get("side") {
        let used = side["used"].as_str().unwrap_or("right").to_string();
        if side["checks"][&used]["plausible"].as_bool() == Some(false) {
            warnings.push(format!("foot markers: {}: the {used} foot markers fail the plausibility checks (summary.json → side); the ankle and toe results are not trustworthy", cfg.file.display()));
        }
        for other in ["right", "left"] {
            if other != used && side["checks"][other]["plausible"].as_bool() == Some(false) {
                warnings.push(format!("foot markers: {}: the {other} foot markers fail the plausibility checks (toe below the floor, or the ankle angle fixed while the knee flexes); the {used} side is used", cfg.file.display()));
            }
        }
    }
    if let Some(mr) = &r.muscles {
        let failed = mr.frames.iter().filter(|f| !f.is_solved()).count();
        if failed > 0 {
            warnings.push(format!("muscles: load sharing did not solve {failed} of {} frames (muscle_status.csv); their muscle forces are NaN", mr.frames.len()));
        }
    }
    stage_jump(&r, out, cfg.plots, path)?;
    // the stick figure: body12's segments, the measured ground reaction at its CoP on the floor
    // in the support frames
    let floor = r.summary.get("ground_height_m").and_then(|v| v.as_f64()).unwrap_or(0.0);
    let grf = (0..r.planar.time.len())
        .map(|f| {
            let (g, c) = (r.grf_measured[f], r.cop_measured[f]);
            if r.planar.contact[f] && g[0].is_finite() && g[1].is_finite() && c.is_finite() {
                vec![myodyn_report::html::GrfVector { cop: [c, floor, 0.0], force: [g[0], g[1], 0.0] }]
            } else {
                Vec::new()
            }
        })
        .collect();
    let stick = crate::run::planar_stick(&r.planar, grf);
    let s = &r.summary;
    let report = format!(
        "body12 on {}: body mass {:.2} kg ({}), take-off {:.4} s, landing {:.4} s\n  flight g = {:.3} m/s², angular-momentum drift {:.3} kg m²/s, GRF RMS {:.1} N ({:.1} % of the push-off peak)\n",
        cfg.file.display(),
        r.body_mass_kg,
        trial.body_mass_source,
        r.flight.0,
        r.flight.1,
        s["flight_gravity_mps2"].as_f64().unwrap_or(f64::NAN),
        s["flight_angular_momentum_drift"].as_f64().unwrap_or(f64::NAN),
        s["grf_rms_error_n"].as_f64().unwrap_or(f64::NAN),
        100.0 * s["grf_rms_error_fraction_of_peak"].as_f64().unwrap_or(f64::NAN),
    );
    Ok(crate::runner::Staged {
        report,
        warnings,
        body_mass: Some((trial.body_mass_kg, trial.body_mass_source.clone())),
        phases: trial.phase_rows(),
        nan_tables: vec!["ground_reaction.csv", "muscle_forces.csv", "muscle_activations.csv", "joint_reactions_muscles.csv", "muscle_geometry.csv", "muscle_status.csv"],
        gait: None,
        no_gait: Some(JUMP_NO_GAIT.into()),
        stick: Some(stick),
    })
}
