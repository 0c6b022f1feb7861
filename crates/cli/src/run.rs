//! `myodyn run STUDY.toml`: read the study's files, analyse, write the outputs.

use crate::output::{self, OutputOptions};
use crate::planar::{analyse, apply_overrides, Formulation, GroundReaction, PlanarResult, PlanarTrial, Processing};
use crate::study::{Cutoff, ForcesSection, Study};
use anyhow::{anyhow, bail, Context, Result};
use myodyn_model::builtin;
use myodyn_model::PlanarSpec;
use myodyn_signal::DiffScheme;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Read the study's marker file into landmark trajectories in the model plane.
pub fn load_trial(study: &Study, spec: &PlanarSpec) -> Result<(PlanarTrial, serde_json::Value)> {
    let path = &study.markers.file;
    let is_c3d = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("c3d"));
    let ms = if let Some(cols) = &study.markers.columns {
        let rate = study.markers.rate_hz.ok_or_else(|| anyhow!("[markers] columns given: rate_hz (Hz) is needed too"))?;
        myodyn_mocap::columns::read_markers(path, cols, rate).map_err(|e| anyhow!("{e}"))?
    } else if is_c3d {
        myodyn_mocap::c3d::read(path).and_then(|c| c.to_marker_set()).map_err(|e| anyhow!("{e}"))?
    } else {
        myodyn_mocap::trc::read(path).map_err(|e| anyhow!("{e}"))?
    };
    let names = spec.landmarks();
    for k in study.markers.landmarks.keys() {
        if !names.contains(k) {
            bail!("[markers] landmarks: model '{}' has no landmark '{k}'; its landmarks are: {}", spec.name, names.join(", "));
        }
    }
    let mut frames: Vec<usize> = (0..ms.n_frames()).collect();
    if let Some(w) = &study.time {
        let (a, b) = (w.start.unwrap_or(f64::NEG_INFINITY), w.end.unwrap_or(f64::INFINITY));
        frames.retain(|&f| ms.time[f] >= a - 1e-9 && ms.time[f] <= b + 1e-9);
        if frames.is_empty() {
            bail!("[time] start = {a}, end = {b}: no frame of {} lies in that window ({} to {} s)", path.display(), ms.time[0], ms.time[ms.n_frames() - 1]);
        }
    }
    // 3D trajectories of the model's landmarks over the window, gaps filled if asked
    let mut labels = Vec::new();
    let mut traj3: Vec<Vec<[f64; 3]>> = Vec::new();
    let mut filled = serde_json::Map::new();
    for n in &names {
        let label = study.markers.landmarks.get(n).ok_or_else(|| anyhow!("[markers] landmarks: no marker given for the model's landmark '{n}' (model '{}' needs: {})", spec.name, names.join(", ")))?;
        let traj = ms.marker(label).map_err(|e| anyhow!("[markers] landmark '{n}': {e}"))?;
        let mut v: Vec<[f64; 3]> = frames.iter().map(|&f| traj[f]).collect();
        if let Some(max_gap) = study.markers.max_gap {
            for c in 0..3 {
                let x: Vec<f64> = v.iter().map(|p| p[c]).collect();
                if x.iter().any(|a| a.is_nan()) {
                    let g = myodyn_signal::fill_gaps_spline(&x, max_gap).map_err(|e| anyhow!("{}: marker '{label}' (landmark '{n}'): {e}", path.display()))?;
                    if c == 0 {
                        filled.insert(label.clone(), json!(g.filled.iter().map(|(a, b)| [ms.frame_numbers[frames[*a]], ms.frame_numbers[frames[*b]]]).collect::<Vec<_>>()));
                    }
                    for (p, val) in v.iter_mut().zip(g.values) {
                        p[c] = val;
                    }
                }
            }
        }
        traj3.push(v);
        labels.push(label.clone());
    }
    let mut landmarks: Vec<Vec<[f64; 2]>> = Vec::new();
    let mut plane_info = json!(study.markers.plane);
    match study.markers.plane.as_str() {
        "sagittal" => {
            for (k, v) in traj3.iter().enumerate() {
                if let Some(f) = v.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
                    bail!("{}: marker '{}' (landmark '{}') is missing at frame {} (t = {} s); fill the gap first (e.g. [markers] max_gap)", path.display(), labels[k], names[k], ms.frame_numbers[frames[f]], ms.time[frames[f]]);
                }
            }
            let sp = myodyn_kinematics::sagittal_projection(&traj3, 0, [0.0, 0.0, 1.0]).map_err(|e| anyhow!("{}: sagittal projection: {e}", path.display()))?;
            plane_info = json!({"plane": "sagittal", "forward": sp.forward, "up": sp.up, "reference_landmark": names[0]});
            landmarks = sp.points;
        }
        p => {
            let vert = if p == "xz" { 2 } else { 1 };
            for (k, v) in traj3.iter().enumerate() {
                let mut out = Vec::with_capacity(v.len());
                for (i, p) in v.iter().enumerate() {
                    if !(p[0].is_finite() && p[vert].is_finite()) {
                        bail!("{}: marker '{}' (landmark '{}') is missing at frame {} (t = {} s); fill the gap first (e.g. [markers] max_gap)", path.display(), labels[k], names[k], ms.frame_numbers[frames[i]], ms.time[frames[i]]);
                    }
                    out.push([p[0], p[vert]]);
                }
                landmarks.push(out);
            }
        }
    }
    let time: Vec<f64> = frames.iter().map(|&f| ms.time[f]).collect();
    let info = json!({"file": path.display().to_string(), "rate_hz": ms.rate_hz, "units_in_file": ms.file_units, "plane": plane_info, "gaps_filled_frames": filled,
        "landmarks": names.iter().zip(&labels).map(|(n, l)| (n.clone(), json!(l))).collect::<serde_json::Map<_,_>>()});
    Ok((PlanarTrial { source: path.display().to_string(), rate_hz: ms.rate_hz, time, landmarks, labels }, info))
}

/// Read the ground reaction and bring it to the marker frames.
pub fn load_ground(fs: &ForcesSection, spec: &PlanarSpec, time: &[f64], plane: &str, order: usize) -> Result<(GroundReaction, serde_json::Value)> {
    let segment = spec.segments.iter().position(|s| s.name == fs.segment).ok_or_else(|| {
        anyhow!("[forces] segment = \"{}\": model '{}' has no such segment; its segments are: {}", fs.segment, spec.name, spec.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "))
    })?;
    let st = match &fs.columns {
        Some(cols) => {
            let rate = fs.rate_hz.ok_or_else(|| anyhow!("[forces] columns given: rate_hz (Hz) is needed too"))?;
            myodyn_mocap::columns::read_storage(&fs.file, cols, rate).map_err(|e| anyhow!("{e}"))?
        }
        None => myodyn_mocap::sto::read(&fs.file).map_err(|e| anyhow!("{e}"))?,
    };
    let v = if plane == "xz" { "z" } else { "y" };
    let col = |suffix: &str| -> Result<Vec<f64>> { Ok(st.column(&format!("{}_{}", fs.prefix, suffix)).map_err(|e| anyhow!("[forces] {e}"))?.to_vec()) };
    let fx = col("vx")?;
    let fy = col(&format!("v{v}"))?;
    let px = col("px")?;
    let py = match st.column(&format!("{}_p{v}", fs.prefix)) {
        Ok(c) => c.to_vec(),
        Err(_) => vec![fs.plate_y; st.n_rows()],
    };
    let mz = match &fs.free_moment {
        Some(c) => st.column(c).map_err(|e| anyhow!("[forces] free_moment: {e}"))?.to_vec(),
        None => vec![0.0; st.n_rows()],
    };
    let (t0, t1) = (st.time[0], st.time[st.n_rows() - 1]);
    if t0 > time[0] + 1e-6 || t1 < time[time.len() - 1] - 1e-6 {
        bail!(
            "{}: the force file covers {t0} to {t1} s, but the markers need {} to {} s",
            fs.file.display(),
            time[0],
            time[time.len() - 1]
        );
    }
    for (name, c) in [("vx", &fx), ("vy", &fy), ("px", &px)] {
        if let Some(i) = c.iter().position(|x| !x.is_finite()) {
            bail!("{}: column '{}_{name}' is not a number at row {} (t = {} s)", fs.file.display(), fs.prefix, i + 1, st.time[i]);
        }
    }
    let rate = (st.n_rows() - 1) as f64 / (t1 - t0);
    let filt = |x: Vec<f64>| -> Result<Vec<f64>> {
        match fs.cutoff_hz {
            Cutoff::None => Ok(x),
            Cutoff::Hz(fc) => myodyn_signal::lowpass_zero_lag(&x, rate, fc, order).map_err(|e| anyhow!("{}: filtering forces: {e}", fs.file.display())),
            Cutoff::Residual => bail!("[forces] cutoff_hz = \"residual\" is not supported for forces: give a number or \"none\""),
        }
    };
    let (fx, fy, mz) = (filt(fx)?, filt(fy)?, filt(mz)?);
    let rs = |x: &[f64]| myodyn_signal::resample_linear(&st.time, x, time).map_err(|e| anyhow!("{}: resampling to the marker frames: {e}", fs.file.display()));
    let (fxr, fyr, pxr, pyr, mzr) = (rs(&fx)?, rs(&fy)?, rs(&px)?, rs(&py)?, rs(&mz)?);
    let contact: Vec<bool> = fyr.iter().map(|&f| f > fs.threshold_n).collect();
    let g = GroundReaction {
        segment,
        force: fxr.iter().zip(&fyr).map(|(a, b)| [*a, *b]).collect(),
        cop: pxr.iter().zip(&pyr).map(|(a, b)| [*a, *b]).collect(),
        moment: mzr,
        contact,
        threshold_n: fs.threshold_n,
        source: fs.file.display().to_string(),
    };
    let info = json!({"file": fs.file.display().to_string(), "rate_hz": rate, "cutoff_hz": match fs.cutoff_hz { Cutoff::Hz(f) => json!(f), _ => json!("none") },
        "resampling": "linear interpolation to the marker times", "threshold_n": fs.threshold_n});
    Ok((g, info))
}

/// Resolve the built-in spec of a study with its overrides.
pub fn study_spec(study: &Study) -> Result<PlanarSpec> {
    let mut spec = builtin::builtin(&study.model.builtin).ok_or_else(|| anyhow!("[model] builtin = \"{}\": unknown model; built-in models are: {}", study.model.builtin, builtin::BUILTIN_NAMES.join(", ")))?;
    apply_overrides(&mut spec, &study.model.segments)?;
    if let Some(g) = study.model.gravity {
        spec.gravity = g;
    }
    Ok(spec)
}

/// Run a study end to end.
pub fn run_study(study_path: &Path, out: &Path) -> Result<(PlanarResult, Vec<PathBuf>)> {
    let study = Study::load(study_path)?;
    run_loaded(&study, study_path, out)
}

// --- OpenSim studies: dispatch (see crate::osim_run) ---
/// Run any study file: a built-in planar model (`run_study`) or an OpenSim model
/// (`[model] osim`, `crate::osim_run`). Returns the console report.
pub fn run_any(study_path: &Path, out: &Path) -> Result<String> {
    let study = Study::load(study_path)?;
    if study.model.osim.is_some() {
        return Ok(crate::osim_run::run(&study, study_path, out)?.report());
    }
    let (r, files) = run_loaded(&study, study_path, out)?;
    let mut s = format!("{} frames, model {}, {} formulation\n", r.time.len(), r.model.name, r.formulation.name());
    for f in files {
        s.push_str(&format!("  wrote {}\n", f.display()));
    }
    Ok(s)
}
// --- end OpenSim studies ---

/// Run an already parsed study (`study_path` is only reported).
pub fn run_loaded(study: &Study, study_path: &Path, out: &Path) -> Result<(PlanarResult, Vec<PathBuf>)> {
    if study.model.osim.is_some() {
        bail!("{}: an OpenSim study ([model] osim): run it with run_any / osim_run::run", study_path.display());
    }
    let spec = study_spec(study)?;
    let (trial, marker_info) = load_trial(study, &spec)?;
    let (ground, force_info) = match &study.forces {
        Some(fs) => {
            let (g, i) = load_ground(fs, &spec, &trial.time, &study.markers.plane, study.markers.order)?;
            (Some(g), i)
        }
        None => (None, json!(null)),
    };
    let mut facts = json!({"study": study_path.display().to_string(), "markers": marker_info, "forces": force_info});
    let (cutoff, residual_info) = match study.markers.cutoff_hz {
        Cutoff::None => (None, None),
        Cutoff::Hz(f) => (Some(f), None),
        Cutoff::Residual => {
            // Winter's residual analysis on every landmark coordinate; one cut-off for all
            // (the largest, so that no signal is over-smoothed), reported per signal.
            let mut per = serde_json::Map::new();
            let mut fc_max: f64 = 0.0;
            for (k, traj) in trial.landmarks.iter().enumerate() {
                for (c, axis) in ["x", "y"].iter().enumerate() {
                    let x: Vec<f64> = traj.iter().map(|p| p[c]).collect();
                    let ra = myodyn_signal::residual_analysis(&x, trial.rate_hz, &myodyn_signal::ResidualOptions { order: study.markers.order, ..Default::default() })
                        .map_err(|e| anyhow!("residual analysis of marker '{}' {axis}: {e}", trial.labels[k]))?;
                    per.insert(format!("{}_{axis}", trial.labels[k]), json!(ra.cutoff_hz));
                    fc_max = fc_max.max(ra.cutoff_hz);
                }
            }
            (Some(fc_max), Some(json!({"per_signal_hz": per, "used_hz": fc_max, "rule": "largest of the per-signal cut-offs"})))
        }
    };
    let scheme = if study.inverse_dynamics.differences == "central5" { DiffScheme::Central5 } else { DiffScheme::Central3 };
    let proc_ = Processing { marker_cutoff_hz: cutoff, order: study.markers.order, scheme };
    facts["filter"] = json!({"markers_cutoff_hz": cutoff, "order": proc_.order, "design": "Butterworth low-pass of the given order run forward and backward (scipy filtfilt equivalent, odd padding)", "residual_analysis": residual_info,
        "differences": study.inverse_dynamics.differences});
    let formulation = Formulation::parse(&study.inverse_dynamics.formulation)?;
    let r = analyse(&spec, study.subject.mass, &trial, ground.as_ref(), formulation, &proc_).with_context(|| format!("analysing {}", study_path.display()))?;
    // [forward] (issue 5): simulate before writing, so that a failure writes nothing.
    let fwd = match &study.forward {
        Some(fs) => Some(crate::forward::run_forward(fs, &r, ground.as_ref()).with_context(|| format!("[forward] of {}", study_path.display()))?),
        None => None,
    };
    // [muscles] (issue 4): the muscle stage after inverse dynamics, also before writing.
    let musc = match &study.muscles {
        Some(ms) => Some(crate::muscles::run_muscles(ms, study, study_path, &r, &proc_, &facts["markers"]["plane"]).with_context(|| format!("[muscles] of {}", study_path.display()))?),
        None => None,
    };
    if let Some(m) = &musc {
        facts["muscles"] = m.summary(&r, study.output.plots);
    }
    let mut files = output::write(&r, out, OutputOptions { clinical: study.output.clinical, plots: study.output.plots }, facts)?;
    if let Some(f) = fwd {
        files.extend(f.write(out, study.output.plots)?);
    }
    if let Some(m) = musc {
        files.extend(m.write(out, &r, ground.as_ref(), study.output.plots)?);
    }
    Ok((r, files))
}
