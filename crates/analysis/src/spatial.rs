//! `builtin = "body44"` and `"body44_legs"`: seed-002 spatial natural-coordinate inverse
//! dynamics (crate `myodyn-natural3d`).
//!
//! * `body44`: the whole body (16 segments, 15 joints, 44 DOF) on a Helen Hayes full-body C3D
//!   jump with two force plates ([`myodyn_natural3d::jump::run_jump`]). The body mass and the
//!   phases come from the trial stage ([`crate::jump::trial_jump`]), as for body12, and so do
//!   the plate offsets (measured over the flight the plates show).
//! * `body44_legs`: the lower-limb part of body44 (pelvis, thighs, shanks, feet; 18 DOF) on a
//!   TRC walking trial, a TRC static trial and OpenSim ground reactions (`.mot` + its
//!   ExternalLoads `.xml`) ([`myodyn_natural3d::body44::run_legs`]).
//!
//! Study keys: docs/USER_GUIDE.md ("Study files"); the study is checked by
//! [`Study::from_str`](crate::study::Study::from_str).

use crate::runner::Staged;
use crate::study::{Axis, Cutoff, Family, Study};
use crate::{Context, Result};
use myodyn_report::OutputSet;
use serde_json::json;
use myodyn_natural3d::body44::{self, LegsOptions, Subject};
use myodyn_natural3d::jump::{self, JumpOptions};
use std::path::Path;

fn read_trc(p: &Path) -> Result<myodyn_mocap::MarkerSet> {
    let is_trc = p
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    if !is_trc {
        bail!(
            "{}: expected a .trc marker file for builtin = \"body44_legs\"",
            p.display()
        );
    }
    myodyn_mocap::trc::read(p).map_err(|e| err!("{e}"))
}

/// `(body44 or body44_legs study) => (its files staged in out)`.
pub fn run_spatial(study: &Study, path: &Path, out: &mut OutputSet) -> Result<Staged> {
    let ctx = || format!("spatial study {}", path.display());
    let cut = |c: Cutoff, key: &str| -> Result<f64> {
        match c {
            Cutoff::Hz(f) => Ok(f),
            _ => bail!(Study, "{}: {key} must be a number (Hz) for builtin = \"{}\"", path.display(), study.family.name()),
        }
    };
    let marker_cutoff_hz = cut(study.markers.cutoff_hz, "[markers] cutoff_hz")?;
    let grf_cutoff_hz = cut(study.forces_cutoff(), "[forces] cutoff_hz")?;
    let contact_threshold_n = study.threshold_n();
    match study.family {
        Family::Body44 => {
            let trial = crate::jump::trial_jump(study, path)?;
            let f = study.forces.as_ref().ok_or_else(|| err!(Study, "{}: body44 needs [forces]", path.display()))?;
            let (r_plate, l_plate) = (f.plate_right_foot.unwrap_or(2), f.plate_left_foot.unwrap_or(1));
            let defaults = JumpOptions::default();
            let mut map = crate::marker_map::MarkerMap::resolve(study.markers.preset.as_deref(), &study.markers.landmarks, crate::marker_map::BODY44_KEYS, "body44", path)?;
            let default_map = map.is_default(crate::marker_map::BODY44_KEYS);
            let spelt = map.spell_for(&myodyn_mocap::c3d::read(&study.markers.file)?)?;
            let r = |key: &str| -> jump::MarkerRef {
                let e = map.entries.iter().find(|e| e.0 == key).expect("BODY44_KEYS are mapped");
                jump::MarkerRef { label: e.2.clone(), description: e.3.clone() }
            };
            let leg = |s: &str| [r(&format!("{s}_knee")), r(&format!("{s}_knee_medial")), r(&format!("{s}_ankle")), r(&format!("{s}_ankle_medial")), r(&format!("{s}_heel")), r(&format!("{s}_toe"))];
            let arm = |s: &str| [r(&format!("{s}_shoulder")), r(&format!("{s}_elbow")), r(&format!("{s}_wrist"))];
            let markers = jump::JumpMarkers { pelvis: [r("r_asis"), r("l_asis"), r("sacrum")], legs: [leg("r"), leg("l")], arms: [arm("r"), arm("l")], head: [r("head_top"), r("head_front"), r("head_rear")] };
            let opts = JumpOptions {
                markers,
                mass_kg: Some(trial.body_mass_kg),
                marker_cutoff_hz,
                grf_cutoff_hz,
                contact_threshold_n,
                offset_window_s: trial.offset_window_s.unwrap_or((f64::NAN, f64::NAN)),
                plate_of_foot: [r_plate - 1, l_plate - 1],
                ..defaults
            };
            if trial.offset_window_s.is_none() {
                bail!(Study, "{}: [forces] remove_flight_offset = false is not available for body44 (its plates are read with the offset removed)", path.display());
            }
            let c3d = &study.markers.file;
            let r = jump::run_jump(c3d, &opts).with_context(ctx)?;
            let report = format!(
                "body44 (16 segments, 44 DOF) on {}: {} frames, mass {:.2} kg ({}), take-off {:.4} s, landing {:.4} s\n  segment length variation: markers {:.4e} m, model {:.3e} m\n",
                c3d.display(),
                r.time.len(),
                trial.body_mass_kg,
                trial.body_mass_source,
                trial.flight.0,
                trial.flight.1,
                r.length_variation_before,
                r.length_variation_after,
            );
            jump::write_outputs_with(&r, out.staging_dir(), study.plots())?;
            out.adopt_staged()?;
            let mut warnings: Vec<String> = trial.mass_warning(study).into_iter().collect();
            for (side, chk) in ["right", "left"].iter().zip(&r.foot_checks) {
                if !chk.plausible() {
                    warnings.push(format!("foot markers: {}: the {side} foot markers fail the plausibility checks (the toe marker's lowest height {:.3} m, the floor at 0; ankle angle range {:.3} rad while the knee's is {:.3} rad): that foot's angles and its ankle and toe results are not trustworthy (summary.json → foot_marker_checks)", c3d.display(), chk.toe_min_height_m, chk.ankle_angle_range_rad, chk.knee_angle_range_rad));
                }
            }
            let mut summary: serde_json::Map<String, serde_json::Value> = out.read_staged("summary.json").and_then(|t| serde_json::from_str(&t).ok()).unwrap_or_default();
            summary.insert("body_mass_estimates".into(), json!(trial.estimates));
            summary.insert("take_off_s".into(), json!(trial.flight.0));
            summary.insert("landing_s".into(), json!(trial.flight.1));
            summary.insert("plate_offset_window_s".into(), json!(trial.offset_window_s));
            if !default_map || !spelt.is_empty() {
                let mut m = map.describe();
                m["labels_without_subject_prefix"] = json!(spelt.iter().map(|(k, g, f)| json!({"landmark": k, "given": g, "file_label": f})).collect::<Vec<_>>());
                summary.insert("marker_map".into(), m);
            }
            out.write_json("summary.json", &serde_json::Value::Object(summary))?;
            // the stick figure: the consistent landmarks (ground axes X forward, Y up, Z right)
            let (labels, segments) = jump::stick_figure_lines();
            let stick = myodyn_report::html::StickFigure { time: r.time.clone(), labels, points: r.consistent_landmarks.clone(), segments, grf: Vec::new(), dims: 3 };
            Ok(Staged { report, warnings, body_mass: Some((trial.body_mass_kg, trial.body_mass_source.clone())), phases: trial.phase_rows(), nan_tables: Vec::new(), gait: None, no_gait: Some(crate::jump::JUMP_NO_GAIT.into()), stick: Some(stick) })
        }
        Family::Body44Legs => {
            let vertical_axis = study.lab.vertical.as_deref().and_then(Axis::parse).map_or(1, |a| a.index);
            let opts = LegsOptions { marker_cutoff_hz, grf_cutoff_hz, contact_threshold_n, vertical_axis, ..LegsOptions::default() };
            let (mass_kg, height_m) = match (study.subject.mass_kg, study.subject.height_m) {
                (Some(m), Some(h)) => (m, h),
                _ => bail!(Study, "{}: [subject] mass_kg and height_m are required for builtin = \"body44_legs\"", path.display()),
            };
            let walk = &study.markers.file;
            let static_trial = study.markers.static_file.as_ref().ok_or_else(|| err!(Study, "{}: [markers] static is required for body44_legs", path.display()))?;
            let f = study.forces.as_ref().ok_or_else(|| err!(Study, "{}: body44_legs needs [forces]", path.display()))?;
            let loads = f.loads.as_ref().ok_or_else(|| err!(Study, "{}: body44_legs needs [forces] loads", path.display()))?;
            let w = read_trc(walk).with_context(ctx)?;
            let st = read_trc(static_trial).with_context(ctx)?;
            let forces = body44::foot_forces_from_external_loads(loads, &f.file).with_context(ctx)?;
            // the forces and the walk must be the same trial: disjoint time ranges are an error
            // (the run would drop the forces), partial coverage a warning
            let mut warnings = Vec::new();
            if let (Some(&m0), Some(&m1)) = (w.time.first(), w.time.last()) {
                let (f0, f1) = forces.iter().filter_map(|ff| Some((*ff.time.first()?, *ff.time.last()?))).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| (a.min(c), b.max(d)));
                if f0.is_finite() && (f1 < m0 - 1e-6 || f0 > m1 + 1e-6) {
                    bail!(Check, "{}: the forces span {f0:.4} to {f1:.4} s but the markers ({}) {m0:.4} to {m1:.4} s: the time ranges do not overlap (expected the same trial); nothing was written", f.file.display(), walk.display());
                }
                if f0.is_finite() && (f0 > m0 + 1e-6 || f1 < m1 - 1e-6) {
                    warnings.push(format!("forces: {} spans {f0:.4} to {f1:.4} s, only part of the markers' {m0:.4} to {m1:.4} s: no ground reaction is applied outside it", f.file.display()));
                }
            }
            let r = body44::run_legs(&w, &st, &forces, Subject { mass_kg, height_m }, &opts).with_context(ctx)?;
            let report = format!(
                "body44 lower limbs (7 bodies, 18 DOF) on {}: {} frames, mass {:.2} kg\n  segment length variation: markers {:.4e} m, model {:.3e} m; landmark RMS {:.4} m\n",
                walk.display(),
                r.time.len(),
                r.mass_kg,
                r.length_variation_before,
                r.length_variation_after,
                r.landmark_rms_m,
            );
            body44::write_outputs(&r, out.staging_dir())?;
            out.adopt_staged()?;
            // the stick figure: the consistent landmarks, in the data's axes when they are Y up
            // (the report's 3D view is Y up; another vertical axis gets no figure)
            let stick = (vertical_axis == 1).then(|| {
                let (labels, segments) = body44::legs_stick_figure_lines();
                myodyn_report::html::StickFigure { time: r.time.clone(), labels, points: r.consistent_landmarks.clone(), segments, grf: Vec::new(), dims: 3 }
            });
            Ok(Staged { report, warnings, body_mass: Some((mass_kg, "study ([subject] mass_kg)".into())), phases: Vec::new(), nan_tables: Vec::new(), gait: None, no_gait: Some("body44_legs runs do not compute gait cycles yet (its walking trial gets report.html only)".into()), stick })
        }
        _ => bail!("internal: run_spatial called for {}", study.family.name()),
    }
}
