//! A lab's own C3D trial for the planar leg: lab frame, plates to feet, body mass from the file.
//!
//! Stages, in order (crate `myodyn-lab` does the work):
//! 1. `(C3D) => (markers, plates)`: points in metres, plates from FORCE_PLATFORM (calibration,
//!    origin, corners).
//! 2. `(markers, plates, [lab]) => (lab frame)`: up from the plates' normal and the markers,
//!    forward from the direction of progression, snapped to the lab's axes within 2°; markers
//!    and plates rotated together into X forward, Y up, Z right.
//! 3. `(markers, plates, lab frame, events) => (each plate contact assigned to a foot)`: the foot
//!    whose markers are over the centre of pressure, the C3D's foot-strike events as a
//!    cross-check; a plate struck by both feet or by the other foot only is reported, not used.
//! 4. `([subject] mass_kg | PROCESSING:Bodymass | a normalised GRF point) => (body mass)`.
//! 5. `(the analysed foot's reaction) => (a ground-reaction table: ground_force_vx/vy,
//!    ground_force_px/py, ground_torque_z in the analysis frame)`, given to the planar leg as any
//!    OpenSim GRF table would be.

use crate::study::{Cutoff, ForcesSection, LabSection, Study};
use crate::Result;
use myodyn_lab::feet::{assign_plates, FeetOptions, FeetResult, FootReaction};
use myodyn_lab::frame::{resolve_lab_frame, AxisSpec, FrameOptions, LabFrame};
use myodyn_lab::mass::body_mass_from_file;
use myodyn_lab::plates::plates_from_c3d;
use myodyn_lab::presets::{best_preset, FootMarkers, Side};
use myodyn_mocap::c3d::platform::PlatformOptions;
use myodyn_mocap::{MarkerSet, Storage};
use serde_json::json;
use std::path::Path;

/// What the C3D stages hand to the planar leg.
pub struct LegInputs {
    /// The study as the planar leg reads it: `[lab]` = the analysis frame (+y up, +x forward),
    /// `[forces]` naming the columns of `forces`, `[subject] mass_kg` set.
    pub study: Study,
    /// Markers in the analysis frame.
    pub markers: MarkerSet,
    /// The analysed foot's ground reaction (analysis frame), if the study has `[forces]`.
    pub forces: Option<Storage>,
    /// Body mass and its source.
    pub body_mass: (f64, String),
    /// Warnings of the stages.
    pub warnings: Vec<String>,
    /// Facts for summary.json (`lab_frame`, `plates_to_feet`).
    pub facts: serde_json::Value,
    /// What the gait stage needs besides the leg's results.
    pub gait: GaitContext,
}

/// The event inputs of a trial for the gait stage (analysis frame: x forward, y up, z right).
#[derive(Debug, Clone, Default)]
pub struct GaitContext {
    /// The C3D's labelled events `(label, context, time)`.
    pub c3d_events: Option<Vec<(String, String, f64)>>,
    /// Per-foot vertical plate force (the plates-to-feet assignment's, at the analog rate).
    pub plates: Vec<crate::gait_stage::FootPlate>,
    /// Markers in the analysis frame.
    pub markers: Option<MarkerSet>,
    /// Markers averaged into the pelvis (sacrum) point of the kinematic route.
    pub pelvis: Vec<String>,
    /// `(side, heel, toe)` marker labels of each foot.
    pub feet: Vec<(myodyn_gait::Side, Option<String>, Option<String>)>,
}

/// `(marker labels, preset, [events]) => (pelvis markers, feet markers)` for the kinematic
/// route: the study's `[events] pelvis / heel / toe` where given (heel and toe for the
/// analysed side), else the preset's PSIS pair (or sacrum), heels and toes.
pub fn event_markers(study: &Study, labels: &[String], preset: Option<&'static myodyn_lab::presets::Preset>) -> (Vec<String>, Vec<(myodyn_gait::Side, Option<String>, Option<String>)>) {
    use myodyn_lab::presets::Landmark;
    let ev = study.events.clone().unwrap_or_default();
    let pelvis = match (&ev.pelvis, preset) {
        (Some(v), _) => v.clone(),
        (None, Some(p)) => match (p.resolve(Landmark::Psis, Side::Left, labels), p.resolve(Landmark::Psis, Side::Right, labels)) {
            (Some(a), Some(b)) => vec![a.to_string(), b.to_string()],
            _ => p.resolve(Landmark::Sacrum, Side::Centre, labels).map(|s| vec![s.to_string()]).unwrap_or_default(),
        },
        (None, None) => Vec::new(),
    };
    let analysed = side_of(study);
    let mut feet = Vec::new();
    for (s, gs) in [(Side::Left, myodyn_gait::Side::Left), (Side::Right, myodyn_gait::Side::Right)] {
        let fm = preset.map(|p| p.foot_markers(s, labels));
        let mut heel = fm.as_ref().and_then(|f| f.heel.clone());
        let mut toe = fm.as_ref().and_then(|f| f.toe.clone());
        if s == analysed {
            if ev.heel.is_some() {
                heel = ev.heel.clone();
            }
            if ev.toe.is_some() {
                toe = ev.toe.clone();
            }
            if toe.is_none() {
                toe = study.markers.landmarks.get("toe").cloned();
            }
        }
        feet.push((gs, heel, toe));
    }
    (pelvis, feet)
}

fn axis_spec(s: Option<&str>, key: &str, path: &Path) -> Result<AxisSpec> {
    match s {
        None => Ok(AxisSpec::Auto),
        Some(v) => AxisSpec::parse(v).map_err(|e| err!(Study, "{}: [lab] {key} = \"{v}\": {e}", path.display())),
    }
}

fn side_of(study: &Study) -> Side {
    match study.model.side.as_deref() {
        Some("left") => Side::Left,
        _ => Side::Right,
    }
}

/// `(leg3 study whose [markers] file is a C3D) => (LegInputs)`.
pub fn c3d_leg_inputs(study: &Study, path: &Path) -> Result<LegInputs> {
    let file = &study.markers.file;
    let c3d = myodyn_mocap::c3d::read(file)?;
    let mut markers = c3d.to_marker_set()?;
    let mut warnings = Vec::new();
    let plates = plates_from_c3d(&c3d, &PlatformOptions::default()).map_err(|e| err!(Input, "{e}"))?;
    let preset = best_preset(&markers.labels);
    let window = study.time.as_ref().map(|t| (t.start.unwrap_or(f64::NEG_INFINITY), t.end.unwrap_or(f64::INFINITY)));
    let opts = FrameOptions {
        vertical: axis_spec(study.lab.vertical.as_deref(), "vertical", path)?,
        forward: axis_spec(study.lab.forward.as_deref(), "forward", path)?,
        window_s: window,
        ..FrameOptions::default()
    };
    let frame: LabFrame = resolve_lab_frame(&markers, &plates, preset, &opts).map_err(|e| err!(Check, "{e}"))?;
    warnings.extend(frame.warnings.iter().map(|w| w.to_string()));
    let side = side_of(study);
    // the foot markers: the preset's, else the study's ankle and toe landmarks
    let foot = |s: Side| -> FootMarkers {
        match preset {
            Some(p) if p.foot_markers(s, &markers.labels).count() >= 2 => p.foot_markers(s, &markers.labels),
            _ if s == side => FootMarkers { side: s, heel: None, toe: study.markers.landmarks.get("toe").cloned(), ankle: study.markers.landmarks.get("ankle").cloned() },
            _ => FootMarkers { side: s, heel: None, toe: None, ankle: None },
        }
    };
    let (pelvis_markers, event_feet) = event_markers(study, &markers.labels, preset);
    let feet: Option<FeetResult> = if plates.is_empty() {
        None
    } else {
        let r = assign_plates(&markers, &plates, &frame, &foot(Side::Left), &foot(Side::Right), &c3d.events, &FeetOptions::default()).map_err(|e| err!(Check, "{e}"))?;
        warnings.extend(r.warnings.iter().map(|w| w.to_string()));
        Some(r)
    };
    // body mass
    let body_mass = match study.subject.mass_kg {
        Some(m) => (m, "study ([subject] mass_kg)".to_string()),
        None => {
            let found = body_mass_from_file(&c3d, feet.as_ref());
            warnings.extend(found.warnings.iter().map(|w| w.to_string()));
            match found.mass {
                Some(m) => (m.kg, format!("{}: {}", file.display(), m.source)),
                None => bail!(Study, "{}: no body mass: the study has no [subject] mass_kg and {} stores none (no PROCESSING:Bodymass, no normalised ground-reaction point); give [subject] mass_kg", path.display(), file.display()),
            }
        }
    };
    // the analysed foot's reaction, rotated with the markers
    frame.rotate_markers(&mut markers);
    let mut gait = GaitContext {
        c3d_events: Some(c3d.events.iter().map(|e| (e.label.clone(), e.context.clone(), e.time_s)).collect()),
        plates: Vec::new(),
        markers: Some(markers.clone()),
        pelvis: pelvis_markers,
        feet: event_feet,
    };
    if let Some(fr) = &feet {
        for (r, gs) in [(&fr.left, myodyn_gait::Side::Left), (&fr.right, myodyn_gait::Side::Right)] {
            let mut r = r.clone();
            r.rotate(&frame);
            gait.plates.push(crate::gait_stage::FootPlate { side: gs, time: r.time.clone(), fz: r.force.iter().map(|f| f[1]).collect() });
        }
    }
    let mut facts = json!({
        "lab_frame": {"description": frame.describe(), "rotation_lab_to_analysis": frame.rotation, "forward_lab": frame.forward_lab, "vertical_lab": frame.vertical_lab,
            "right_lab": frame.right_lab, "source": format!("{:?}", frame.source), "heading_change_deg": frame.heading_change_deg,
            "analysis_axes": "X forward (progression), Y up, Z the subject's right; the planar leg uses X and Y (viewed from the right)"},
        "marker_preset": preset.map(|p| p.name),
    });
    let forces = match (&study.forces, &feet) {
        (None, Some(_)) => {
            warnings.push(format!("forces: {} has force plates but the study has no [forces]: no ground reaction is applied (add [forces] file = the same C3D)", file.display()));
            None
        }
        (None, None) => None,
        (Some(_), None) => bail!(Check, "{}: [forces] is given but {} has no force platforms (FORCE_PLATFORM:USED = 0)", path.display(), file.display()),
        (Some(fs), Some(feet)) => {
            if fs.file != *file {
                bail!(Study, "{}: [forces] file: with a C3D [markers] file the plates are read from that C3D; give the same file", path.display());
            }
            facts["plates_to_feet"] = json!(feet.contacts.iter().map(|c| json!({
                "plate": c.plate, "start_s": c.start_s, "end_s": c.end_s, "side": format!("{:?}", c.side).to_lowercase(), "used": c.used(),
                "frames": c.frames, "distance_left_m": c.distance_left_m, "distance_right_m": c.distance_right_m, "confidence": c.confidence,
                "event_side": c.event_side.map(|s| s.name()), "peak_vertical_n": c.peak_vertical_n,
            })).collect::<Vec<_>>());
            let mut r: FootReaction = if side == Side::Left { feet.left.clone() } else { feet.right.clone() };
            if !r.contact.iter().any(|&c| c) {
                // the plates were struck, but not by this foot: a warning (not the "no contact at
                // all" error of a [forces] table that never exceeds the threshold)
                warnings.push(format!("forces: {}: no plate contact of the {} foot (the analysed side); the leg is analysed without a ground reaction", file.display(), if side == Side::Left { "left" } else { "right" }));
                None
            } else {
                r.rotate(&frame);
                Some(reaction_table(&r, file))
            }
        }
    };
    let mut s = study.clone();
    if forces.is_none() {
        s.forces = None;
    }
    s.lab = LabSection { vertical: Some("+y".into()), forward: Some("+x".into()) };
    s.subject.mass_kg = Some(body_mass.0);
    if let Some(f) = s.forces.as_mut() {
        *f = ForcesSection {
            file: f.file.clone(),
            segment: f.segment.clone(),
            loads: None,
            cutoff_hz: Some(f.cutoff_hz.unwrap_or(study.markers.cutoff_hz)),
            prefix: None,
            plate_y: None,
            threshold_n: f.threshold_n,
            free_moment: Some("ground_torque_z".into()),
            columns: None,
            rate_hz: None,
            remove_flight_offset: None,
            offset_detect_n: None,
            plate_right_foot: None,
            plate_left_foot: None,
        };
        if matches!(f.cutoff_hz, Some(Cutoff::Residual)) {
            bail!(Study, "{}: [forces] cutoff_hz = \"residual\" is not supported for forces", path.display());
        }
    }
    Ok(LegInputs { study: s, markers, forces, body_mass, warnings, facts, gait })
}

/// `(foot reaction, analysis axes) => (an OpenSim-style GRF table)`; outside contact the force
/// and free moment are 0 and the CoP (undefined there) is written as 0.
fn reaction_table(r: &FootReaction, file: &Path) -> Storage {
    let cop = |k: usize, c: usize| if r.cop[k][c].is_finite() { r.cop[k][c] } else { 0.0 };
    let n = r.time.len();
    let labels = ["ground_force_vx", "ground_force_vy", "ground_force_vz", "ground_force_px", "ground_force_py", "ground_force_pz", "ground_torque_z"];
    let columns = vec![
        r.force.iter().map(|f| f[0]).collect(),
        r.force.iter().map(|f| f[1]).collect(),
        r.force.iter().map(|f| f[2]).collect(),
        (0..n).map(|k| cop(k, 0)).collect(),
        (0..n).map(|k| cop(k, 1)).collect(),
        (0..n).map(|k| cop(k, 2)).collect(),
        r.free_moment.iter().map(|m| m[2]).collect(),
    ];
    Storage {
        source: file.to_path_buf(),
        name: "plates to feet".into(),
        in_degrees: Some(false),
        header: Vec::new(),
        labels: labels.iter().map(|s| s.to_string()).collect(),
        time: r.time.clone(),
        columns,
    }
}
