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
    warnings.extend(c3d.zero_filled_warning().map(|w| format!("markers: {w}")));
    if study.forces.is_some() {
        warnings.extend(plates.iter().flat_map(|p| p.data.warnings.iter().map(|w| format!("forces: {}: {w}", file.display()))));
    }
    let mut label_facts = json!({});
    let landmarks = landmarks_as_spelt(&study.markers.landmarks, &markers, &mut label_facts)?;
    landmarks_have_data(&markers, &landmarks)?;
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
            _ if s == side => FootMarkers { side: s, heel: None, toe: landmarks.get("toe").cloned(), ankle: landmarks.get("ankle").cloned() },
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
                None => bail!(Study, "{}: no body mass: the study has no [subject] mass_kg and {} stores none (no PROCESSING:Bodymass, no normalised ground-reaction point or Plug-in Gait ankle force over a plate stance); give [subject] mass_kg", path.display(), file.display()),
            }
        }
    };
    // along the vertical the hip must be above the ankle (in the file's axes, before rotating)
    check_up(&markers, &frame, landmarks.get("hip").map(|s| s.as_str()), landmarks.get("ankle").map(|s| s.as_str()), window)?;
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
    if let Some(v) = label_facts.get("landmark_labels") {
        facts["landmark_labels"] = v.clone();
    }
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
    s.markers.landmarks = landmarks;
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

/// `(the study's landmarks, the C3D's labels) => (the landmarks as the file spells them)`: a
/// label the file lacks exactly is matched without the subject prefix Vicon writes
/// (`A22:LFEP` for `LFEP`, SUBJECTS:LABEL_PREFIXES) when exactly one label fits; the matches
/// are reported in summary.json → `landmark_labels`. Two subjects' labels fitting is an error.
fn landmarks_as_spelt(lm: &std::collections::BTreeMap<String, String>, m: &MarkerSet, facts: &mut serde_json::Value) -> Result<std::collections::BTreeMap<String, String>> {
    let mut out = lm.clone();
    let mut matched = serde_json::Map::new();
    for (name, label) in out.iter_mut() {
        if m.index_of(label).is_some() {
            continue;
        }
        let fits: Vec<&String> = m.labels.iter().filter(|l| myodyn_lab::presets::strip_subject(l) == label.as_str()).collect();
        match fits.as_slice() {
            [] => {}
            [one] => {
                matched.insert(name.clone(), json!({"given": label.clone(), "file_label": one.as_str()}));
                *label = one.to_string();
            }
            many => bail!(Study, "{}: [markers] landmarks {name} = \"{label}\": the file has it for several subjects ({}); give the label with its prefix", m.source.display(), many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")),
        }
    }
    if !matched.is_empty() {
        facts["landmark_labels"] = serde_json::Value::Object(matched);
    }
    Ok(out)
}

/// `(markers, landmark labels) => ()`: a landmark with no data at all (missing, or exactly at the
/// origin, in every frame: an unlabelled or zero-filled export) is an error naming it.
fn landmarks_have_data(m: &MarkerSet, lm: &std::collections::BTreeMap<String, String>) -> Result<()> {
    for (name, label) in lm {
        let Ok(p) = m.marker(label) else { continue };
        if !p.is_empty() && p.iter().all(|q| !q.iter().all(|x| x.is_finite()) || q.iter().all(|&x| x == 0.0)) {
            bail!(Check, "{}: [markers] landmark '{name}' = \"{label}\" is missing or exactly at the origin (0, 0, 0) in all {} frames: the file has no data for it (a zero-filled or unlabelled export?); nothing was written", m.source.display(), p.len());
        }
    }
    Ok(())
}

/// `(markers in lab axes, resolved frame, hip and ankle labels) => ()`: along the frame's
/// vertical the hip must be above the ankle; the error names the file's likely up axis.
fn check_up(markers: &MarkerSet, frame: &LabFrame, hip: Option<&str>, ankle: Option<&str>, window: Option<(f64, f64)>) -> Result<()> {
    if let (Some(h), Some(a)) = (hip.and_then(|l| markers.marker(l).ok()), ankle.and_then(|l| markers.marker(l).ok())) {
        let frames: Vec<usize> = (0..markers.n_frames()).filter(|&f| window.is_none_or(|(a, b)| markers.time[f] >= a - 1e-9 && markers.time[f] <= b + 1e-9)).collect();
        let med = |v: [f64; 3]| -> Option<f64> {
            let mut d: Vec<f64> = frames.iter().map(|&f| (0..3).map(|c| (h[f][c] - a[f][c]) * v[c]).sum::<f64>()).filter(|x: &f64| x.is_finite()).collect();
            d.sort_by(|x, y| x.total_cmp(y));
            d.get(d.len() / 2).copied()
        };
        if let Some(m) = med(frame.vertical_lab) {
            if m < 0.1 {
                let other: Vec<String> = (0..3).filter_map(|c| {
                    let mut e = [0.0; 3];
                    e[c] = 1.0;
                    med(e).filter(|m| m.abs() > 0.2).map(|m| format!("{}{}", if m > 0.0 { "+" } else { "-" }, ["x", "y", "z"][c]))
                }).collect();
                bail!(Check, "{}: the vertical axis: along {} (the study's [lab] vertical) the hip marker '{}' is not above the ankle marker '{}' (median height difference {m:.3} m; expected about 0.8 m){}; nothing was written",
                    markers.source.display(), frame.describe().split(", up ").nth(1).and_then(|s| s.split(' ').next()).unwrap_or("?"), hip.unwrap_or(""), ankle.unwrap_or(""),
                    if other.is_empty() { String::new() } else { format!(": the file's up axis is probably {} (set [lab] vertical)", other.join(" or ")) });
            }
        }
    }
    Ok(())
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

/// The lab frame of a TRC / table trial (markers, and the ground-reaction table if any).
pub struct TableInputs {
    /// The study as the planar leg reads it: `[lab]` = the analysis frame (+y up, +x forward);
    /// `[forces] free_moment` naming the rotated column when the table was rotated.
    pub study: Study,
    /// Markers in the analysis frame.
    pub markers: MarkerSet,
    /// The ground-reaction table in the analysis frame.
    pub forces: Option<Storage>,
    /// Warnings of the stage (explicit axes against the data, heading turns).
    pub warnings: Vec<String>,
    /// summary.json → `lab_frame`.
    pub lab_frame: serde_json::Value,
}

/// `(leg3 study with TRC / table inputs, markers, ground-reaction table) => (markers and forces
/// in the analysis frame, X forward, Y up, Z right)`.
///
/// The frame is [`resolve_lab_frame`]'s: `[lab] vertical` / `forward` = `"auto"` (the default)
/// or a signed lab axis; the vertical from the table's mean loaded force (its plate has no
/// corners), else from the hip landmark above the ankle and toe landmarks; the forward axis
/// from the hip landmark's travel over the analysed window; each snapped to the lab axis
/// within 2°, so a file recorded in x-forward/y-up axes (Winter's walk, the ISB benchmark) is
/// not rotated at all and its numbers are untouched. Otherwise the markers and the table's
/// force (`{prefix}_vx/vy/vz`), point (`{prefix}_px/py/pz`) and free moment (the
/// `[forces] free_moment` column and its `_x/_y/_z` siblings) are rotated together.
pub fn table_leg_inputs(study: &Study, path: &Path, mut markers: MarkerSet, forces: Option<Storage>) -> Result<TableInputs> {
    let lm = &study.markers.landmarks;
    let (hip, ankle) = (lm.get("hip"), lm.get("ankle"));
    landmarks_have_data(&markers, lm)?;
    let upper: Vec<String> = hip.into_iter().cloned().collect();
    let feet: Vec<String> = ["ankle", "toe", "heel"].iter().filter_map(|k| lm.get(*k).cloned()).collect();
    let prefix = study.forces.as_ref().and_then(|f| f.prefix.clone()).unwrap_or_else(|| "ground_force".into());
    let mut plates = Vec::new();
    if let Some(st) = &forces {
        let col = |c: &str| st.column(&format!("{prefix}_v{c}")).ok();
        if let (Some(fx), Some(fy)) = (col("x"), col("y")) {
            let fz = col("z");
            let n = st.n_rows();
            let force: Vec<[f64; 3]> = (0..n).map(|i| [fx[i], fy[i], fz.map_or(0.0, |z| z[i])]).collect();
            // Only the force is used by the frame (a table has no corners: its mean loaded
            // force stands for the plate normal).
            let data = myodyn_mocap::c3d::PlatformData {
                rate_hz: if n > 1 { (n - 1) as f64 / (st.time[n - 1] - st.time[0]) } else { f64::NAN },
                time: st.time.clone(),
                force,
                moment_origin: Vec::new(),
                moment: Vec::new(),
                cop: Vec::new(),
                free_moment: Vec::new(),
                threshold_n: study.threshold_n(),
                n_cop_undefined: 0,
                force_plate: Vec::new(),
                moment_plate: Vec::new(),
                moment_origin_plate: Vec::new(),
                warnings: Vec::new(),
            };
            plates.push(myodyn_lab::plates::Plate { number: 1, corners: [[f64::NAN; 3]; 4], data });
        }
    }
    let window = study.time.as_ref().map(|t| (t.start.unwrap_or(f64::NEG_INFINITY), t.end.unwrap_or(f64::INFINITY)));
    let opts = FrameOptions {
        vertical: axis_spec(study.lab.vertical.as_deref(), "vertical", path)?,
        forward: axis_spec(study.lab.forward.as_deref(), "forward", path)?,
        window_s: window,
        upper_labels: upper,
        foot_labels: feet,
        ..FrameOptions::default()
    };
    if let Some((a, b)) = window {
        if !markers.time.iter().any(|&t| t >= a - 1e-9 && t <= b + 1e-9) {
            let (t0, t1) = (markers.time.first().copied().unwrap_or(f64::NAN), markers.time.last().copied().unwrap_or(f64::NAN));
            bail!("[time] start = {a}, end = {b}: no frame of {} lies in that window ({t0} to {t1} s)", markers.source.display());
        }
    }
    // marker units first (lengths do not depend on the axes): markers 1000x too small also
    // "do not travel", and the units are the cause to name
    let frame_numbers = markers.frame_numbers.clone();
    for (a, b, range) in [("hip", "knee", myodyn_lab::checks::THIGH), ("knee", "ankle", myodyn_lab::checks::SHANK), ("ankle", "toe", myodyn_lab::checks::FOOT)] {
        let (Some(la), Some(lb)) = (lm.get(a), lm.get(b)) else { continue };
        let (Ok(pa), Ok(pb)) = (markers.marker(la), markers.marker(lb)) else { continue };
        let sm = myodyn_lab::checks::SegmentMarkers { file: &markers.source, a: la, b: lb, pa, pb, frame_numbers: &frame_numbers };
        if let Err(e) = myodyn_lab::checks::segment_length(&sm, &range) {
            bail!(Check, "{e}; nothing was written (check the file's units: a TRC header saying mm for data in metres gives lengths 1000× too short)");
        }
    }
    let preset = best_preset(&markers.labels);
    let frame = resolve_lab_frame(&markers, &plates, preset, &opts).map_err(|e| err!(Check, "{e}"))?;
    let mut warnings: Vec<String> = frame.warnings.iter().map(|w| w.to_string()).collect();
    // the hip must be above the ankle along the vertical (checked in lab axes, so that the
    // message names the file's axes)
    check_up(&markers, &frame, hip.map(|s| s.as_str()), ankle.map(|s| s.as_str()), window)?;
    const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let rotated = frame.rotation != IDENTITY;
    let mut s = study.clone();
    s.lab = LabSection { vertical: Some("+y".into()), forward: Some("+x".into()) };
    let forces = match forces {
        Some(st) if rotated => {
            let fm = study.forces.as_ref().and_then(|f| f.free_moment.clone());
            let (t, fm_col) = rotate_table(&st, &frame, &prefix, fm.as_deref())?;
            if let (Some(f), Some(c)) = (s.forces.as_mut(), fm_col) {
                f.free_moment = Some(c);
            }
            Some(t)
        }
        other => other,
    };
    if rotated {
        frame.rotate_markers(&mut markers);
    }
    let lab_frame = json!({"description": frame.describe(), "rotation_lab_to_analysis": frame.rotation, "forward_lab": frame.forward_lab, "vertical_lab": frame.vertical_lab,
        "right_lab": frame.right_lab, "source": format!("{:?}", frame.source), "heading_change_deg": frame.heading_change_deg, "rotated": rotated,
        "analysis_axes": "X forward (progression), Y up, Z the subject's right; the planar leg uses X and Y (viewed from the right)"});
    warnings.dedup();
    Ok(TableInputs { study: s, markers, forces, warnings, lab_frame })
}

/// `(ground-reaction table in lab axes, frame) => (the table with its force, point and free
/// moment vectors in analysis axes; the free moment's new column)`. A component that the
/// rotation needs but the table lacks is an error naming it; `{prefix}_vz` / `_pz` absent are
/// taken as 0 only when the rotation does not mix them in.
fn rotate_table(st: &Storage, frame: &LabFrame, prefix: &str, free_moment: Option<&str>) -> Result<(Storage, Option<String>)> {
    let r = frame.rotation;
    let mut out = st.clone();
    let mut rotate = |names: [String; 3], what: &str| -> Result<()> {
        let cols: Vec<Option<Vec<f64>>> = names.iter().map(|n| st.column(n).ok().map(|c| c.to_vec())).collect();
        if cols.iter().all(|c| c.is_none()) {
            return Ok(());
        }
        for (i, name) in names.iter().enumerate() {
            let mut v = vec![0.0; st.n_rows()];
            for (j, c) in cols.iter().enumerate() {
                if r[i][j] == 0.0 {
                    continue;
                }
                let c = c.as_ref().ok_or_else(|| err!(Input, "{}: the lab frame ({}) mixes lab axis {} into {what}, but the table has no column '{}' (columns: {})", st.source.display(), frame.describe(), ["x", "y", "z"][j], names[j], st.labels.join(", ")))?;
                for (k, x) in v.iter_mut().enumerate() {
                    *x += r[i][j] * c[k];
                }
            }
            match out.index_of(name) {
                Some(k) => out.columns[k] = v,
                None => {
                    out.labels.push(name.clone());
                    out.columns.push(v);
                }
            }
        }
        Ok(())
    };
    rotate([format!("{prefix}_vx"), format!("{prefix}_vy"), format!("{prefix}_vz")], "the force")?;
    rotate([format!("{prefix}_px"), format!("{prefix}_py"), format!("{prefix}_pz")], "the point of application")?;
    let mut fm_col = None;
    if let Some(fm) = free_moment {
        let base = fm.strip_suffix(['x', 'y', 'z']).filter(|b| b.ends_with('_')).ok_or_else(|| {
            err!(Study, "{}: [forces] free_moment = \"{fm}\": the lab frame ({}) is rotated, so the free moment's axis must be known: name a column ending in _x, _y or _z whose siblings the table has", st.source.display(), frame.describe())
        })?;
        let names = [format!("{base}x"), format!("{base}y"), format!("{base}z")];
        // the sagittal (analysis Z) component goes to its own column; the lab columns stay
        let col = format!("{base}analysis_z");
        let cols: Vec<Option<&[f64]>> = names.iter().map(|n| st.column(n).ok()).collect();
        let mut v = vec![0.0; st.n_rows()];
        for (j, c) in cols.iter().enumerate() {
            if r[2][j] == 0.0 {
                continue;
            }
            let c = c.ok_or_else(|| err!(Input, "{}: the lab frame ({}) needs the free moment's lab {} component, but the table has no column '{}'", st.source.display(), frame.describe(), ["x", "y", "z"][j], names[j]))?;
            for (k, x) in v.iter_mut().enumerate() {
                *x += r[2][j] * c[k];
            }
        }
        out.labels.push(col.clone());
        out.columns.push(v);
        fm_col = Some(col);
    }
    Ok((out, fm_col))
}
