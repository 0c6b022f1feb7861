//! The muscle stage of a planar run (issue 4): `[muscles] set = "leg9"` (or `"leg23"`) makes the
//! leg muscle-driven after inverse dynamics. The same stage drives the lower limb of the body12
//! jump (issue 6, `crate::jump`, set `"leg23"`, bilateral elements, pelvis from the lower trunk).
//!
//! Per frame (seed 001, "Indeterminate inverse dynamics problem" and "Improved determination of
//! joint reactions"):
//! 1. **Body poses** of the [`leg9`](myodyn_muscle::leg9) or [`leg23`](myodyn_muscle::leg23) set
//!    (both with bodies pelvis, thigh, shank, foot) from the landmarks the inverse
//!    dynamics used: thigh / shank / foot frames have their origin at the segment's proximal
//!    landmark and their x-axis along proximal → distal landmark (the ID's segment angle); the
//!    pelvis (seed 001's moving platform, origin at the hip landmark) is oriented from a marker
//!    pair (`pelvis = { from = "hip", to = "rib" }`: the from → to line is the pelvis y-axis,
//!    [`pelvis_angle_from_landmarks`]) or held at a fixed documented angle (default 0 rad = the
//!    OpenSim model's pelvis at its default, upright orientation).
//! 2. **Geometry**: muscle–tendon lengths ℓ (m), lengthening velocities ℓ̇ (m/s) and the moment-arm
//!    matrix R (m, `k = 3` joints × `m = 9` or `23` muscles, `r = −∂ℓ/∂φ`, positive when tension turns the
//!    distal side counter-clockwise).
//! 3. **Joint equations**: `R F + τ_reserve = τ`, with `τ` the net joint torques of inverse
//!    dynamics (N·m, moment of the proximal segment on the distal one, CCW positive). This is the
//!    same system as seed 001 eq. 11, `Dᵀ B_s F = Dᵀ (M p̈ − f − A λ_r) = h`, written per joint
//!    (virtual power: `Dᵀ B_s = Dᵀ B_τ R`); tests/muscles.rs checks both forms on every frame.
//! 4. **Load sharing** with the study's criterion ([`LoadSharing`]); each frame's outcome is
//!    reported (solved / infeasible with the residual torque / iteration limit / pseudo-inverse
//!    failure / geometry error); frames that are not solved get NaN forces and reactions.
//! 5. **Improved joint reactions** (seed 001 eq. 13), in the project convention (force ON the
//!    distal segment at its proximal joint, ground axes, N):
//!    `λⁿ = Eᵀ (M p̈ − f − A λ_r − B_s F) = λᵈ − Σ_{bodies below the joint} (muscle forces)`,
//!    where `λᵈ = Eᵀ (M p̈ − f − A λ_r)` are the deterministic reactions of `joint_reactions.csv`.
//!    Muscles with both ends below the joint contribute nothing (their forces cancel); muscles
//!    crossing the joint pull the distal segment toward the proximal one, so the joint must push
//!    back: the compressive reaction grows.
//!
//! Nothing is allocated per frame by [`MuscleStage::frame`] (after the first frame) except the
//! residual vector of a frame that fails.

use crate::planar::{phases, unwrap, GroundReaction, PlanarResult, Processing};
use crate::study::{MusclesSection, Study};
use crate::{Context, Result};
use myodyn_dynamics::planar::{JointLoads, SegmentKinematics};
use myodyn_model::PlanarModel;
use myodyn_muscle::leg9::{FOOT, PELVIS, SHANK, THIGH};
use myodyn_muscle::sharing::{FrameResult, LoadSharing, Reserves};
use myodyn_muscle::{leg23, leg9, pelvis_angle_from_landmarks, BodyPose, BodyVel, Criterion, ForceScaling, Leg23Scale, Leg9Scale, MuscleError, MuscleSet, Outcome, SharingOptions, DEFAULT_SPECIFIC_TENSION};
use myodyn_report::plot::{figure, Panel, Series};
use myodyn_report::{OutputSet, Table};
use serde_json::json;
use std::path::Path;

/// Names of the built-in muscle sets.
pub const MUSCLE_SETS: &[&str] = &["leg9", "leg23"];

/// Source model mass (kg, the reference of force scaling) and a description of a built-in set.
/// Both sets come from models of mass 75.1646 kg (tests/leg23.rs checks they share the skeleton).
pub fn set_source(set: &str) -> (f64, &'static str) {
    match set {
        "leg23" => (myodyn_muscle::leg23::MODEL_MASS, "Delp et al. 1990 lower-limb data as in OpenSim gait2392_millard2012muscle.osim (opensim-models @84b487c4, CC BY 3.0), 23 right-leg muscles, scaled to the subject (crates/muscle/src/leg23.rs)"),
        _ => (myodyn_muscle::leg9::MODEL_MASS, "Delp et al. 1990 lower-limb data as in OpenSim gait10dof18musc.osim (CC BY 3.0), 9 right-leg muscles, scaled to the subject (crates/muscle/src/leg9.rs)"),
    }
}
/// Criterion names accepted by `[muscles] criterion` for built-in models.
pub const CRITERIA: &[&str] = &["cubic-stress", "activation", "pseudo-inverse", "min-max"];

/// Where the pelvis (moving platform) orientation comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum PelvisSource {
    /// From the marker pair `from → to` (labels in the marker file): pelvis angle =
    /// `atan2(to − from) − π/2 + offset` (rad).
    Landmarks {
        /// Marker label of the lower point (e.g. Winter's greater trochanter `hip`).
        from: String,
        /// Marker label of the upper point (e.g. Winter's lower rib `rib`).
        to: String,
        /// Offset added to the angle (rad).
        offset: f64,
    },
    /// A fixed pelvis angle (rad, CCW from the OpenSim pelvis default orientation, in which the
    /// trunk is upright).
    Fixed {
        /// Angle (rad).
        angle: f64,
    },
}

/// Resolved `[muscles]` options of a built-in-model study.
#[derive(Debug, Clone, PartialEq)]
pub struct MuscleOptions {
    /// Muscle set name (`"leg9"` or `"leg23"`).
    pub set: String,
    /// Study name of the criterion (`"cubic-stress"`, …).
    pub criterion_name: String,
    /// Criterion.
    pub criterion: Criterion,
    /// Reserve actuators (None = off).
    pub reserves: Option<Reserves>,
    /// Pelvis orientation source.
    pub pelvis: PelvisSource,
    /// Specific tension (Pa) for PCSA = F_max / specific tension.
    pub specific_tension: f64,
}

impl MuscleOptions {
    /// Resolve a `[muscles]` section (built-in model). `path` names the study in errors.
    ///
    /// # Errors
    /// An unknown set or criterion, an exponent ≤ 1, `hill` with a criterion other than
    /// cubic-stress, a malformed `pelvis`, non-positive reserve parameters or specific tension.
    pub fn from_section(m: &MusclesSection, path: &Path) -> Result<Self> {
        let p = path.display();
        let set = m.set.clone().ok_or_else(|| err!("{p}: [muscles] with a built-in model needs set = \"<name>\"; built-in muscle sets: {}", MUSCLE_SETS.join(", ")))?;
        if !MUSCLE_SETS.contains(&set.as_str()) {
            bail!("{p}: [muscles] set = \"{set}\": unknown muscle set; built-in muscle sets: {}", MUSCLE_SETS.join(", "));
        }
        if m.actuators.is_some() {
            bail!("{p}: [muscles] actuators (an OpenSim actuator file) is only used with [model] osim; use reserves = true with built-in models");
        }
        let hill = m.hill.unwrap_or(false);
        if !(m.exponent > 1.0 && m.exponent.is_finite()) {
            bail!("{p}: [muscles] exponent = {}: expected a number > 1", m.exponent);
        }
        let criterion = match m.criterion.as_str() {
            "cubic-stress" => Criterion::CubicStress { hill },
            "activation" => Criterion::Activation { exponent: m.exponent },
            "pseudo-inverse" => Criterion::PseudoInverse,
            "min-max" => Criterion::MinMax,
            c => bail!("{p}: [muscles] criterion = \"{c}\": expected one of {}", CRITERIA.join(", ")),
        };
        if m.exponent != crate::study::DEFAULT_EXPONENT && m.criterion != "activation" {
            bail!("{p}: [muscles] exponent = {} applies to criterion = \"activation\" only (\"{}\" has none: cubic-stress is Σ (F/A)³); remove it", m.exponent, m.criterion);
        }
        if m.hill.is_some() && m.criterion != "cubic-stress" {
            bail!("{p}: [muscles] hill applies to criterion = \"cubic-stress\" only (\"activation\" always uses the Hill model; \"pseudo-inverse\" and \"min-max\" never do)");
        }
        let reserves = if m.reserves.unwrap_or(false) {
            let d = Reserves::default();
            let r = Reserves { optimal_torque: m.reserve_torque.unwrap_or(d.optimal_torque), weight: m.reserve_weight.unwrap_or(d.weight) };
            for (k, v) in [("reserve_torque", r.optimal_torque), ("reserve_weight", r.weight)] {
                if !(v > 0.0 && v.is_finite()) {
                    bail!("{p}: [muscles] {k} = {v}: expected a positive number");
                }
            }
            Some(r)
        } else {
            if m.reserve_torque.is_some() || m.reserve_weight.is_some() {
                bail!("{p}: [muscles] reserve_torque / reserve_weight need reserves = true");
            }
            None
        };
        let pelvis = match &m.pelvis {
            None => PelvisSource::Fixed { angle: 0.0 },
            Some(ps) => match (&ps.from, &ps.to, ps.angle_deg) {
                (Some(f), Some(t), None) => PelvisSource::Landmarks { from: f.clone(), to: t.clone(), offset: ps.offset_deg.unwrap_or(0.0).to_radians() },
                (None, None, Some(a)) if ps.offset_deg.is_none() => {
                    if !a.is_finite() {
                        bail!("{p}: [muscles] pelvis angle_deg = {a}: expected a finite angle in degrees");
                    }
                    PelvisSource::Fixed { angle: a.to_radians() }
                }
                _ => bail!("{p}: [muscles] pelvis: expected either {{ from = \"<marker>\", to = \"<marker>\" }} (optional offset_deg) or {{ angle_deg = <fixed angle> }}"),
            },
        };
        if let PelvisSource::Landmarks { offset, .. } = &pelvis {
            if !offset.is_finite() {
                bail!("{p}: [muscles] pelvis offset_deg is not finite");
            }
        }
        let specific_tension = match m.specific_tension {
            None => DEFAULT_SPECIFIC_TENSION,
            Some(v) if v > 0.0 && v.is_finite() => v * 1e4,
            Some(v) => bail!("{p}: [muscles] specific_tension = {v}: expected a positive number in N/cm²"),
        };
        Ok(Self { set, criterion_name: m.criterion.clone(), criterion, reserves, pelvis, specific_tension })
    }
}

/// One frame of the muscle stage (buffers reused between frames).
#[derive(Debug, Clone, Default)]
pub struct MuscleFrame {
    /// Muscle–tendon lengths (m), one per muscle.
    pub lengths: Vec<f64>,
    /// Lengthening velocities (m/s).
    pub velocities: Vec<f64>,
    /// Moment arms (m), joint-major `3 × m` (hip, knee, ankle).
    pub arms: Vec<f64>,
    /// Net joint torques of inverse dynamics (N·m): hip, knee, ankle.
    pub torques: [f64; 3],
    /// Load-sharing result (forces N, activations, reserve torques N·m, outcome).
    pub sharing: FrameResult,
    /// `max_i |Σ_j R_ij F_j + τ_reserve,i − τ_i|` (N·m) at the returned forces.
    pub equation_residual: f64,
    /// Improved reactions (N, force on the distal segment, ground axes): hip, knee, ankle.
    pub reactions: [[f64; 2]; 3],
    /// Geometry error of this frame (then nothing else is valid).
    pub geometry_error: Option<String>,
}

impl MuscleFrame {
    /// Whether the frame was solved (geometry valid and load sharing solved).
    pub fn is_solved(&self) -> bool {
        self.geometry_error.is_none() && self.sharing.outcome.is_solved()
    }
}

/// Per-frame muscle stage for a planar model with segments `thigh`, `shank`, `foot`.
#[derive(Debug, Clone)]
pub struct MuscleStage {
    /// The scaled muscle set (bodies pelvis, thigh, shank, foot).
    pub set: MuscleSet,
    /// Load-sharing engine.
    pub sharing: LoadSharing,
    /// Model segment indices of thigh, shank and foot.
    pub segments: [usize; 3],
    poses: [BodyPose; 4],
    vels: [BodyVel; 4],
    coms: [[f64; 2]; 4],
    bcol: [f64; 12],
}

/// Indices of `thigh`, `shank`, `foot` in `model`, checked to form a chain.
fn leg_segments(model: &PlanarModel, set: &str) -> Result<[usize; 3]> {
    let find = |n: &str| model.segments.iter().position(|s| s.name == n).ok_or_else(|| err!("[muscles] set = \"{set}\" needs segments named thigh, shank and foot; model '{}' has {}", model.name, model.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")));
    let (t, s, f) = (find("thigh")?, find("shank")?, find("foot")?);
    if model.segments[s].parent != Some(t) || model.segments[f].parent != Some(s) {
        bail!("[muscles] set = \"{set}\": model '{}' must chain thigh → shank → foot (shank's parent thigh, foot's parent shank)", model.name);
    }
    if !model.jointed_segments().any(|i| i == t) {
        bail!("[muscles] set = \"{set}\": model '{}' has no hip torque on the thigh (free root); the muscle stage needs the hip, knee and ankle torques", model.name);
    }
    Ok([t, s, f])
}

impl MuscleStage {
    /// Build the stage: the muscle set `opts.set` scaled to the model's segment lengths (m) and
    /// the subject's whole-body mass `body_mass` (kg; forces × (body_mass / 75.16 kg)^(2/3),
    /// [`ForceScaling::MassTwoThirds`]; 75.16 kg is the source model's mass), one leg.
    ///
    /// # Errors
    /// A model without a thigh → shank → foot chain, or invalid options.
    pub fn new(model: &PlanarModel, body_mass: f64, opts: &MuscleOptions) -> Result<Self> {
        Self::with_sides(model, body_mass, opts, false)
    }

    /// As [`MuscleStage::new`]; with `bilateral` each muscle stands for the left + right pair
    /// (maximal force and PCSA doubled), for models whose leg segments carry both legs (body12).
    /// `leg9` has no bilateral variant.
    ///
    /// # Errors
    /// As [`MuscleStage::new`]; `bilateral` with `leg9`.
    pub fn with_sides(model: &PlanarModel, body_mass: f64, opts: &MuscleOptions, bilateral: bool) -> Result<Self> {
        let segments = leg_segments(model, &opts.set)?;
        if !(body_mass > 0.0 && body_mass.is_finite()) {
            bail!("[muscles]: body mass {body_mass} kg is not a positive mass");
        }
        let (model_mass, _) = set_source(&opts.set);
        let [thigh, shank, foot] = [0, 1, 2].map(|i| model.segments[segments[i]].length);
        let set = match opts.set.as_str() {
            "leg9" if bilateral => bail!("[muscles] set = \"leg9\" has no bilateral variant; use set = \"leg23\" for a model whose leg stands for both legs"),
            "leg9" => leg9(Leg9Scale { thigh, shank, foot, mass_ratio: body_mass / model_mass, force_scaling: ForceScaling::MassTwoThirds, specific_tension: opts.specific_tension }),
            "leg23" => leg23(Leg23Scale { thigh, shank, foot, mass_ratio: body_mass / model_mass, force_scaling: ForceScaling::MassTwoThirds, specific_tension: opts.specific_tension, bilateral }),
            other => bail!("[muscles] set = \"{other}\": unknown muscle set; built-in muscle sets: {}", MUSCLE_SETS.join(", ")),
        }
        .map_err(|e| err!("[muscles] set = \"{}\": {e}", opts.set))?;
        let sharing = LoadSharing::new(opts.criterion, SharingOptions::default(), opts.reserves).map_err(|e| err!("[muscles]: {e}"))?;
        Ok(Self { set, sharing, segments, poses: [BodyPose::default(); 4], vels: [BodyVel::default(); 4], coms: [[0.0; 2]; 4], bcol: [0.0; 12] })
    }

    /// Poses of `[pelvis, thigh, shank, foot]` for a frame (origin at the proximal landmark,
    /// angle = the ID's segment angle; pelvis at the thigh's origin with `pelvis_angle`, rad).
    pub fn poses(&self, sk: &SegmentKinematics, pelvis_angle: f64) -> [BodyPose; 4] {
        let mut p = [BodyPose::default(); 4];
        for (b, &s) in [THIGH, SHANK, FOOT].iter().zip(&self.segments) {
            p[*b] = BodyPose { origin: sk.prox[s], angle: sk.p[s][2] };
        }
        p[PELVIS] = BodyPose { origin: sk.prox[self.segments[0]], angle: pelvis_angle };
        p
    }

    fn fill_state(&mut self, sk: &SegmentKinematics, pelvis_angle: f64, pelvis_omega: f64) {
        self.poses = self.poses(sk, pelvis_angle);
        for (b, &s) in [THIGH, SHANK, FOOT].iter().zip(&self.segments) {
            let c = [sk.p[s][0], sk.p[s][1]];
            let w = sk.pd[s][2];
            let o = self.poses[*b].origin;
            self.vels[*b] = BodyVel { origin: [sk.pd[s][0] - w * (o[1] - c[1]), sk.pd[s][1] + w * (o[0] - c[0])], omega: w };
            self.coms[*b] = c;
        }
        self.vels[PELVIS] = BodyVel { origin: self.vels[THIGH].origin, omega: pelvis_omega };
        self.coms[PELVIS] = self.poses[PELVIS].origin;
    }

    /// Run one frame: geometry, load sharing of the ID torques `loads.torque[thigh, shank, foot]`,
    /// improved reactions from `loads.reaction`. A geometry failure is recorded in
    /// `out.geometry_error` (not an `Err`); `Err` only for inconsistent data sizes.
    ///
    /// # Errors
    /// [`MuscleError::Problem`] for non-finite torques or inconsistent sizes.
    pub fn frame(&mut self, sk: &SegmentKinematics, loads: &JointLoads, pelvis_angle: f64, pelvis_omega: f64, out: &mut MuscleFrame) -> Result<(), MuscleError> {
        let m = self.set.len();
        out.lengths.resize(m, 0.0);
        out.velocities.resize(m, 0.0);
        out.arms.resize(3 * m, 0.0);
        out.geometry_error = None;
        for (i, &s) in self.segments.iter().enumerate() {
            out.torques[i] = loads.torque[s];
        }
        self.fill_state(sk, pelvis_angle, pelvis_omega);
        let geom = (|| -> Result<(), MuscleError> {
            for (j, mu) in self.set.muscles.iter().enumerate() {
                let k = mu.path.kinematics(&self.poses, &self.vels).map_err(|e| e.in_muscle(&mu.name))?;
                out.lengths[j] = k.length;
                out.velocities[j] = k.velocity;
            }
            self.set.moment_arms(&self.poses, &mut out.arms)
        })();
        if let Err(e) = geom {
            out.geometry_error = Some(e.to_string());
            self.mark_unsolved(out);
            return Ok(());
        }
        self.sharing.solve_frame(&self.set, &out.arms, &out.lengths, &out.velocities, &out.torques, &mut out.sharing)?;
        let f = &out.sharing.forces;
        let mut res: f64 = 0.0;
        for i in 0..3 {
            let s: f64 = out.sharing.reserve_torques[i] - out.torques[i] + out.arms[i * m..(i + 1) * m].iter().zip(f).map(|(r, fj)| r * fj).sum::<f64>();
            res = res.max(s.abs());
        }
        out.equation_residual = res;
        if !out.sharing.outcome.is_solved() {
            self.mark_unsolved(out);
            return Ok(());
        }
        // Improved reactions (seed 001 eq. 13): λⁿ = λᵈ − Σ_{bodies below} B_s F (force rows).
        for (i, &s) in self.segments.iter().enumerate() {
            out.reactions[i] = loads.reaction[s];
        }
        for (j, mu) in self.set.muscles.iter().enumerate() {
            if let Err(e) = mu.path.b_column(&self.poses, &self.coms, &mut self.bcol) {
                out.geometry_error = Some(e.in_muscle(&mu.name).to_string());
                self.mark_unsolved(out);
                return Ok(());
            }
            // joint i (0 hip, 1 knee, 2 ankle) has the bodies THIGH + i .. = FOOT below it
            for (i, r) in out.reactions.iter_mut().enumerate() {
                for b in (THIGH + i)..=FOOT {
                    r[0] -= f[j] * self.bcol[3 * b];
                    r[1] -= f[j] * self.bcol[3 * b + 1];
                }
            }
        }
        Ok(())
    }

    fn mark_unsolved(&self, out: &mut MuscleFrame) {
        out.reactions = [[f64::NAN; 2]; 3];
        if out.geometry_error.is_some() {
            out.equation_residual = f64::NAN;
            out.sharing.forces.resize(self.set.len(), 0.0);
            out.sharing.activations.resize(self.set.len(), 0.0);
            out.sharing.reserve_torques.resize(3, 0.0);
        }
    }
}

/// Pelvis angle (rad) and angular velocity (rad/s) per frame.
#[derive(Debug, Clone)]
pub struct PelvisSeries {
    /// Angle per frame (rad).
    pub angle: Vec<f64>,
    /// Angular velocity per frame (rad/s).
    pub omega: Vec<f64>,
    /// Description for summary.json.
    pub info: serde_json::Value,
}

/// Read the pelvis marker pair from the study's marker file over the frames of `time`, in the
/// study's plane, gap-filled and low-passed like the landmarks (`proc_`).
fn pelvis_markers(study: &Study, from: &str, to: &str, time: &[f64], proc_: &Processing, plane: &serde_json::Value) -> Result<[Vec<[f64; 2]>; 2]> {
    let path = &study.markers.file;
    let is_c3d = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    let ms = if let Some(cols) = &study.markers.columns {
        let rate = study.markers.rate_hz.ok_or_else(|| err!("[markers] columns given: rate_hz (Hz) is needed too"))?;
        myodyn_mocap::columns::read_markers(path, cols, rate).map_err(|e| err!("{e}"))?
    } else if is_c3d {
        myodyn_mocap::c3d::read(path).and_then(|c| c.to_marker_set()).map_err(|e| err!("{e}"))?
    } else {
        myodyn_mocap::trc::read(path).map_err(|e| err!("{e}"))?
    };
    // the frames of the trial: those whose time matches (the study's [time] window)
    let mut frames = Vec::with_capacity(time.len());
    let mut f0 = 0;
    for &t in time {
        while f0 < ms.n_frames() && ms.time[f0] < t - 1e-9 {
            f0 += 1;
        }
        if f0 >= ms.n_frames() || (ms.time[f0] - t).abs() > 1e-9 {
            bail!("{}: no marker frame at t = {t} s for the pelvis markers", path.display());
        }
        frames.push(f0);
    }
    let (fwd, up) = match plane.get("forward").zip(plane.get("up")) {
        Some((f, u)) => {
            let v = |x: &serde_json::Value| -> Result<[f64; 3]> {
                let a: Vec<f64> = serde_json::from_value(x.clone()).map_err(|e| err!("internal: sagittal basis: {e}"))?;
                a.try_into().map_err(|_| err!("internal: sagittal basis is not a 3-vector"))
            };
            (v(f)?, v(u)?)
        }
        None if study.planar_plane() == "xz" => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        None => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
    };
    let mut out: [Vec<[f64; 2]>; 2] = [Vec::new(), Vec::new()];
    for (o, label) in out.iter_mut().zip([from, to]) {
        let traj = ms.marker(label).map_err(|e| err!("[muscles] pelvis marker '{label}': {e}"))?;
        let mut v: Vec<[f64; 3]> = frames.iter().map(|&f| traj[f]).collect();
        if let Some(max_gap) = study.markers.max_gap {
            for c in 0..3 {
                let x: Vec<f64> = v.iter().map(|p| p[c]).collect();
                if x.iter().any(|a| a.is_nan()) {
                    let g = myodyn_signal::fill_gaps_spline(&x, max_gap).map_err(|e| err!("{}: marker '{label}' ([muscles] pelvis): {e}", path.display()))?;
                    for (p, val) in v.iter_mut().zip(g.values) {
                        p[c] = val;
                    }
                }
            }
        }
        let mut xs = Vec::with_capacity(v.len());
        let mut ys = Vec::with_capacity(v.len());
        for (i, p) in v.iter().enumerate() {
            let (x, y) = (p[0] * fwd[0] + p[1] * fwd[1] + p[2] * fwd[2], p[0] * up[0] + p[1] * up[1] + p[2] * up[2]);
            if !(x.is_finite() && y.is_finite()) {
                bail!("{}: marker '{label}' ([muscles] pelvis) is missing at frame {} (t = {} s); fill the gap first (e.g. [markers] max_gap)", path.display(), ms.frame_numbers[frames[i]], ms.time[frames[i]]);
            }
            xs.push(x);
            ys.push(y);
        }
        if let Some(fc) = proc_.marker_cutoff_hz {
            xs = myodyn_signal::lowpass_zero_lag(&xs, ms.rate_hz, fc, proc_.order).map_err(|e| err!("filtering pelvis marker '{label}': {e}"))?;
            ys = myodyn_signal::lowpass_zero_lag(&ys, ms.rate_hz, fc, proc_.order).map_err(|e| err!("filtering pelvis marker '{label}': {e}"))?;
        }
        *o = xs.into_iter().zip(ys).map(|(a, b)| [a, b]).collect();
    }
    Ok(out)
}

/// Pelvis angle and angular velocity per frame for `opts.pelvis`.
///
/// # Errors
/// Missing markers, unreadable marker file.
pub fn pelvis_series(study: &Study, opts: &MuscleOptions, time: &[f64], proc_: &Processing, plane: &serde_json::Value) -> Result<PelvisSeries> {
    let nf = time.len();
    match &opts.pelvis {
        PelvisSource::Fixed { angle } => Ok(PelvisSeries {
            angle: vec![*angle; nf],
            omega: vec![0.0; nf],
            info: json!({"source": "fixed", "angle_rad": angle, "note": "pelvis frame held at this angle from the OpenSim gait10dof18musc pelvis default orientation (0 = upright trunk); set [muscles] pelvis = { from = \"<marker>\", to = \"<marker>\" } to follow the data"}),
        }),
        PelvisSource::Landmarks { from, to, offset } => {
            let [a, b] = pelvis_markers(study, from, to, time, proc_, plane)?;
            let mut angle: Vec<f64> = (0..nf).map(|f| pelvis_angle_from_landmarks(a[f], b[f], *offset)).collect();
            unwrap(&mut angle);
            let dt = if nf > 1 { (time[nf - 1] - time[0]) / (nf - 1) as f64 } else { 1.0 };
            let omega = myodyn_signal::derivative(&angle, dt, proc_.scheme);
            let (lo, hi) = angle.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
            Ok(PelvisSeries {
                info: json!({"source": "landmarks", "from": from, "to": to, "offset_rad": offset, "rule": "pelvis angle = atan2(to − from) − π/2 + offset: the from→to line is the pelvis y-axis (OpenSim pelvis frame)", "filter": "as the landmarks", "angle_range_rad": [lo, hi]}),
                angle,
                omega,
            })
        }
    }
}

/// The muscle stage of a whole trial.
#[derive(Debug, Clone)]
pub struct MuscleRun {
    /// Options used.
    pub options: MuscleOptions,
    /// Muscle names (columns).
    pub muscles: Vec<String>,
    /// Joint names: hip, knee, ankle (the model's joint names of thigh, shank, foot).
    pub joints: Vec<String>,
    /// Model segment indices of thigh, shank, foot.
    pub segments: [usize; 3],
    /// Time (s).
    pub time: Vec<f64>,
    /// Per-frame results.
    pub frames: Vec<MuscleFrame>,
    /// Pelvis angle series.
    pub pelvis: PelvisSeries,
    /// The muscle set used (scaled).
    pub set: MuscleSet,
    /// Frames decided infeasible by the independent LP.
    pub infeasible: usize,
    /// Subject body mass used for force scaling (kg).
    pub body_mass: f64,
    /// Each muscle stands for the left + right pair (body12).
    pub bilateral: bool,
}

/// Status word of a frame.
pub fn status_word(f: &MuscleFrame) -> &'static str {
    if f.geometry_error.is_some() {
        return "geometry_error";
    }
    match f.sharing.outcome {
        Outcome::Solved { .. } => "solved",
        Outcome::Infeasible { .. } => "infeasible",
        Outcome::MaxIterations => "max_iterations",
        Outcome::PseudoInverseFailed { .. } => "pseudo_inverse_failed",
    }
}

/// Run the muscle stage over a planar result.
///
/// # Errors
/// Option errors, a model the set does not fit, missing pelvis markers, inconsistent data.
pub fn run_muscles(section: &MusclesSection, study: &Study, study_path: &Path, r: &PlanarResult, proc_: &Processing, plane: &serde_json::Value) -> Result<MuscleRun> {
    let options = MuscleOptions::from_section(section, study_path)?;
    let body_mass = study.subject.mass_kg.ok_or_else(|| err!(Study, "[muscles]: [subject] mass_kg is needed"))?;
    let mut stage = MuscleStage::new(&r.model, body_mass, &options)?;
    let pelvis = pelvis_series(study, &options, &r.time, proc_, plane)?;
    let mut frames: Vec<MuscleFrame> = Vec::with_capacity(r.time.len());
    let mut infeasible = 0;
    for f in 0..r.time.len() {
        let mut out = MuscleFrame::default();
        stage.frame(&r.kin[f], &r.loads[f], pelvis.angle[f], pelvis.omega[f], &mut out).with_context(|| format!("[muscles]: frame {} (t = {:.4} s)", f + 1, r.time[f]))?;
        if matches!(out.sharing.outcome, Outcome::Infeasible { .. }) && out.geometry_error.is_none() {
            infeasible += 1;
        }
        frames.push(out);
    }
    let joints = stage.segments.iter().map(|&s| r.model.segments[s].joint.clone()).collect();
    Ok(MuscleRun { options, muscles: stage.set.muscles.iter().map(|m| m.name.clone()).collect(), joints, segments: stage.segments, time: r.time.clone(), frames, pelvis, set: stage.set, infeasible, body_mass, bilateral: false })
}

fn criterion_json(c: &Criterion) -> serde_json::Value {
    match c {
        Criterion::PseudoInverse => json!({"name": "pseudo-inverse", "rule": "seed 000 eq. 12: F = H⁺τ, negative forces removed and the solve repeated; F ≥ 0, no upper bound; a heuristic"}),
        Criterion::CubicStress { hill } => json!({"name": "cubic-stress", "hill": hill, "rule": if *hill { "seed 003 eq. 3: minimise Σ (a F_active/PCSA)³ over activations a ∈ [0, 1], F = a F_active(ℓ, ℓ̇) + F_passive(ℓ) (rigid tendon)" } else { "seed 001 eqs. 11–12 (Crowninshield & Brand 1981): minimise Σ σ³, σ = F/PCSA, σ_min ≤ σ ≤ σ_max" }}),
        Criterion::Activation { exponent } => json!({"name": "activation", "exponent": exponent, "rule": "OpenSim Static Optimization: minimise Σ aᵖ, a ∈ [0, 1], F = a F_active(ℓ, ℓ̇) + F_passive(ℓ) (rigid tendon)"}),
        Criterion::MinMax => json!({"name": "min-max", "rule": "AnyBody min/max: minimise max F/F_max, 0 ≤ F ≤ F_max, ties broken by the least Σ (F/F_max)²"}),
    }
}

/// Peaks and the stance comparison of deterministic vs muscle reactions for one joint.
fn compare(r: &PlanarResult, mr: &MuscleRun, i: usize) -> serde_json::Value {
    let s = mr.segments[i];
    let stance: Vec<usize> = (0..mr.time.len()).filter(|&f| r.contact[f]).collect();
    let mag = |v: [f64; 2]| v[0].hypot(v[1]);
    let peak = |it: &mut dyn Iterator<Item = [f64; 2]>| it.filter(|v| v[0].is_finite()).map(mag).fold(0.0f64, f64::max);
    let det = peak(&mut stance.iter().map(|&f| r.loads[f].reaction[s]));
    let mus = peak(&mut stance.iter().map(|&f| mr.frames[f].reactions[i]));
    let mean = |it: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = it.filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().sum::<f64>() / v.len() as f64
        }
    };
    let solved: Vec<usize> = stance.iter().copied().filter(|&f| mr.frames[f].is_solved()).collect();
    json!({
        "stance_frames": stance.len(), "stance_frames_solved": solved.len(),
        "peak_stance_magnitude_n": {"deterministic": det, "muscles": mus, "ratio": mus / det},
        "mean_stance_fx_n": {"deterministic": mean(&mut solved.iter().map(|&f| r.loads[f].reaction[s][0])), "muscles": mean(&mut solved.iter().map(|&f| mr.frames[f].reactions[i][0]))},
        "mean_stance_fy_n": {"deterministic": mean(&mut solved.iter().map(|&f| r.loads[f].reaction[s][1])), "muscles": mean(&mut solved.iter().map(|&f| mr.frames[f].reactions[i][1]))},
    })
}

/// Output file names of the muscle stage.
pub fn file_names(joints: &[String], plots: bool) -> Vec<String> {
    let mut v: Vec<String> = ["muscle_forces.csv", "muscle_activations.csv", "joint_reactions_muscles.csv", "muscle_status.csv", "muscle_geometry.csv"].iter().map(|s| s.to_string()).collect();
    if plots {
        v.push("muscle_forces.svg".into());
        for j in joints {
            v.push(format!("joint_reactions_muscles_{j}.svg"));
        }
    }
    v
}

impl MuscleRun {
    /// Facts for summary.json (`"muscles"`).
    pub fn summary(&self, r: &PlanarResult, plots: bool) -> serde_json::Value {
        let study_mass = self.body_mass;
        let count = |w: &str| self.frames.iter().filter(|f| status_word(f) == w).count();
        let solved_res = self.frames.iter().filter(|f| f.is_solved()).map(|f| f.equation_residual).fold(0.0f64, f64::max);
        let reserve_max: Vec<f64> = (0..3).map(|i| self.frames.iter().filter(|f| f.is_solved()).map(|f| f.sharing.reserve_torques[i].abs()).fold(0.0f64, f64::max)).collect();
        let o = &self.options;
        json!({
            "set": o.set,
            "muscles": self.muscles,
            "source": set_source(&o.set).1,
            "bilateral": if self.bilateral { json!("each muscle stands for the left + right pair: the right side's geometry, max isometric force and PCSA × 2") } else { json!(false) },
            "scaling": {"segment_lengths_m": self.segments.iter().map(|&s| r.model.segments[s].length).collect::<Vec<_>>(), "max_isometric_force": format!("× (body mass / {} kg)^(2/3){}", set_source(&o.set).0, if self.bilateral { " × 2 (both sides)" } else { "" }), "body_mass_kg": study_mass, "specific_tension_pa": o.specific_tension,
                "max_isometric_force_n": self.set.muscles.iter().map(|m| (m.name.clone(), json!(m.hill.max_isometric_force))).collect::<serde_json::Map<_, _>>()},
            "criterion": criterion_json(&o.criterion),
            "reserves": o.reserves.map(|r| json!({"optimal_torque_nm": r.optimal_torque, "weight": r.weight, "max_abs_used_nm": reserve_max})),
            "pelvis": self.pelvis.info,
            "frames": {"total": self.frames.len(), "solved": count("solved"), "infeasible": count("infeasible"), "max_iterations": count("max_iterations"), "pseudo_inverse_failed": count("pseudo_inverse_failed"), "geometry_error": count("geometry_error")},
            "max_equation_residual_nm_solved_frames": solved_res,
            "unsolved_frames": "NaN forces, activations and reactions; muscle_status.csv says why (with the residual torque for infeasible frames, decided by an independent Clarabel LP)",
            "reactions_compared": self.joints.iter().enumerate().map(|(i, j)| (j.clone(), compare(r, self, i))).collect::<serde_json::Map<_, _>>(),
            "conventions": {
                "muscle_forces": "N, tendon tension (≥ 0)",
                "muscle_activations": "activation in [0, 1] for the Hill criteria (activation, cubic-stress with hill); F/F_max otherwise",
                "joint_reactions_muscles": "N; force ON the distal segment at its proximal joint, ground axes, with the muscle forces included (seed 001 eq. 13); joint_reactions.csv are the deterministic ones",
                "moment_arms": "m; −∂ℓ/∂φ, positive when tension turns the distal side counter-clockwise",
            },
            "files": file_names(&self.joints, plots),
        })
    }

    /// Tables: forces, activations, improved reactions, geometry.
    pub fn tables(&self) -> [Table; 4] {
        let nf = self.time.len();
        let nan_unless = |f: &MuscleFrame, v: f64| if f.is_solved() { v } else { f64::NAN };
        let mut forces = Table::new("muscle_forces", self.time.clone());
        let mut acts = Table::new("muscle_activations", self.time.clone());
        for (j, n) in self.muscles.iter().enumerate() {
            forces.push(n.clone(), self.frames.iter().map(|f| nan_unless(f, f.sharing.forces[j])).collect());
            acts.push(n.clone(), self.frames.iter().map(|f| nan_unless(f, f.sharing.activations[j])).collect());
        }
        if self.options.reserves.is_some() {
            for (i, jn) in self.joints.iter().enumerate() {
                forces.push(format!("reserve_{jn}_nm"), self.frames.iter().map(|f| nan_unless(f, f.sharing.reserve_torques[i])).collect());
            }
        }
        let mut reac = Table::new("joint_reactions_muscles", self.time.clone());
        for (i, jn) in self.joints.iter().enumerate() {
            reac.push(format!("{jn}_fx"), self.frames.iter().map(|f| f.reactions[i][0]).collect());
            reac.push(format!("{jn}_fy"), self.frames.iter().map(|f| f.reactions[i][1]).collect());
        }
        let mut geo = Table::new("muscle_geometry", self.time.clone());
        let m = self.muscles.len();
        geo.push("pelvis_angle", self.pelvis.angle.clone());
        for (j, n) in self.muscles.iter().enumerate() {
            let ok = |f: &MuscleFrame, v: f64| if f.geometry_error.is_none() { v } else { f64::NAN };
            geo.push(format!("{n}_length"), self.frames.iter().map(|f| ok(f, f.lengths[j])).collect());
            geo.push(format!("{n}_velocity"), self.frames.iter().map(|f| ok(f, f.velocities[j])).collect());
            for (i, jn) in self.joints.iter().enumerate() {
                if self.set.muscles[j].crosses(&self.set.joints[i]) {
                    geo.push(format!("{n}_arm_{jn}"), self.frames.iter().map(|f| ok(f, f.arms[i * m + j])).collect());
                }
            }
        }
        debug_assert!(forces.time.len() == nf);
        [forces, acts, reac, geo]
    }

    /// `muscle_status.csv`: `time,status,iterations,equation_residual_nm,residual_<joint>_nm…,cost,message`.
    pub fn status_csv(&self) -> String {
        let mut s = String::from("time,status,iterations,equation_residual_nm");
        for j in &self.joints {
            s.push_str(&format!(",residual_{j}_nm"));
        }
        s.push_str(",cost,message\n");
        for (t, f) in self.time.iter().zip(&self.frames) {
            let (it, resid): (String, Vec<f64>) = match &f.sharing.outcome {
                _ if f.geometry_error.is_some() => (String::new(), vec![f64::NAN; 3]),
                Outcome::Solved { iterations } => (iterations.to_string(), vec![0.0; 3]),
                Outcome::Infeasible { residual_torque } | Outcome::PseudoInverseFailed { residual_torque } => (String::new(), residual_torque.clone()),
                Outcome::MaxIterations => (String::new(), vec![f64::NAN; 3]),
            };
            s.push_str(&format!("{t},{},{it},{}", status_word(f), f.equation_residual));
            for v in resid.iter().take(3) {
                s.push_str(&format!(",{v}"));
            }
            let msg = f.geometry_error.clone().unwrap_or_default().replace([',', '\n'], ";");
            s.push_str(&format!(",{},{msg}\n", f.sharing.cost));
        }
        s
    }

    /// Stage the files into `out`.
    pub fn stage(&self, out: &mut OutputSet, r: &PlanarResult, ground: Option<&GroundReaction>, plots: bool) -> Result<()> {
        let [forces, acts, reac, geo] = self.tables();
        out.write_csv("muscle_forces.csv", &forces)?;
        out.write_csv("muscle_activations.csv", &acts)?;
        out.write_csv("joint_reactions_muscles.csv", &reac)?;
        out.write_csv("muscle_geometry.csv", &geo)?;
        out.write_text("muscle_status.csv", &self.status_csv())?;
        if plots {
            let support = phases(&self.time, &r.contact);
            // panels of ≤ 8 lines (one colour per line): for a small set, muscles not crossing the
            // ankle and those that do; for a larger one, hip only / hip and knee / knee only
            // (not the ankle) / ankle
            let [hip, knee, ankle] = [&self.set.joints[0], &self.set.joints[1], &self.set.joints[2]];
            type Pick<'a> = Box<dyn Fn(&myodyn_muscle::Muscle) -> bool + 'a>;
            let groups: Vec<(&str, Pick)> = if self.muscles.len() <= 16 {
                vec![("hip and knee muscles: tendon tension", Box::new(|mu| !mu.crosses(ankle))), ("ankle muscles: tendon tension", Box::new(|mu| mu.crosses(ankle)))]
            } else {
                vec![
                    ("hip muscles (one-joint): tendon tension", Box::new(|mu| mu.crosses(hip) && !mu.crosses(knee))),
                    ("hip and knee muscles (two-joint): tendon tension", Box::new(|mu| mu.crosses(hip) && mu.crosses(knee))),
                    ("knee muscles (one-joint): tendon tension", Box::new(|mu| !mu.crosses(hip) && mu.crosses(knee) && !mu.crosses(ankle))),
                    ("ankle muscles (incl. gastrocnemii): tendon tension", Box::new(|mu| mu.crosses(ankle))),
                ]
            };
            let panels: Vec<Panel> = groups
                .iter()
                .map(|(title, pick)| Panel {
                    title: title.to_string(),
                    y_label: "force (N)".into(),
                    series: forces.columns.iter().zip(&self.set.muscles).filter(|(_, mu)| pick(mu)).map(|((n, y), _)| Series { label: n.clone(), x: &self.time, y, dashed: false }).collect(),
                })
                .collect();
            let p = out.staged_path("muscle_forces.svg");
            figure(&p, &format!("Muscle forces — {} ({})", self.options.set, self.options.criterion_name), "time (s)", &panels, &support)?;
            let grf: Option<[Vec<f64>; 2]> = ground.map(|g| [0, 1].map(|c| (0..self.time.len()).map(|f| if g.contact[f] { g.force[f][c] } else { f64::NAN }).collect()));
            for (i, jn) in self.joints.iter().enumerate() {
                let s = self.segments[i];
                let det: [Vec<f64>; 2] = [0, 1].map(|c| r.loads.iter().map(|l| l.reaction[s][c]).collect());
                let mus: [Vec<f64>; 2] = [0, 1].map(|c| self.frames.iter().map(|f| f.reactions[i][c]).collect());
                let panel = |c: usize, axis: &str| {
                    let mut series = vec![
                        Series { label: "deterministic (net torques)".into(), x: &self.time, y: &det[c], dashed: true },
                        Series { label: format!("with muscles ({})", self.options.criterion_name), x: &self.time, y: &mus[c], dashed: false },
                    ];
                    if let Some(g) = &grf {
                        series.push(Series { label: "ground reaction".into(), x: &self.time, y: &g[c], dashed: true });
                    }
                    Panel { title: format!("{jn} reaction {axis}, on the distal segment"), y_label: format!("force {axis} (N)"), series }
                };
                let p = out.staged_path(&format!("joint_reactions_muscles_{jn}.svg"));
                figure(&p, &format!("{jn} reaction: deterministic vs muscle-driven (seed 001 Fig. 5)"), "time (s)", &[panel(0, "x"), panel(1, "y")], &support)?;
            }
        }
        Ok(())
    }
}
