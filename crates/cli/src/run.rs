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
    let ms = myodyn_mocap::trc::read(path).map_err(|e| anyhow!("{e}"))?;
    let names = spec.landmarks();
    for k in study.markers.landmarks.keys() {
        if !names.contains(k) {
            bail!("[markers] landmarks: model '{}' has no landmark '{k}'; its landmarks are: {}", spec.name, names.join(", "));
        }
    }
    let vert = if study.markers.plane == "xz" { 2 } else { 1 };
    let mut frames: Vec<usize> = (0..ms.n_frames()).collect();
    if let Some(w) = &study.time {
        let (a, b) = (w.start.unwrap_or(f64::NEG_INFINITY), w.end.unwrap_or(f64::INFINITY));
        frames.retain(|&f| ms.time[f] >= a - 1e-9 && ms.time[f] <= b + 1e-9);
        if frames.is_empty() {
            bail!("[time] start = {a}, end = {b}: no frame of {} lies in that window ({} to {} s)", path.display(), ms.time[0], ms.time[ms.n_frames() - 1]);
        }
    }
    let mut landmarks = Vec::new();
    let mut labels = Vec::new();
    for n in &names {
        let label = study.markers.landmarks.get(n).ok_or_else(|| anyhow!("[markers] landmarks: no marker given for the model's landmark '{n}' (model '{}' needs: {})", spec.name, names.join(", ")))?;
        let traj = ms.marker(label).map_err(|e| anyhow!("[markers] landmark '{n}': {e}"))?;
        let mut v = Vec::with_capacity(frames.len());
        for &f in &frames {
            let p = traj[f];
            if !(p[0].is_finite() && p[vert].is_finite()) {
                bail!("{}: marker '{label}' (landmark '{n}') is missing at frame {} (t = {} s); fill the gap first", path.display(), ms.frame_numbers[f], ms.time[f]);
            }
            v.push([p[0], p[vert]]);
        }
        landmarks.push(v);
        labels.push(label.clone());
    }
    let time: Vec<f64> = frames.iter().map(|&f| ms.time[f]).collect();
    let info = json!({"file": path.display().to_string(), "rate_hz": ms.rate_hz, "units_in_file": ms.file_units, "plane": study.markers.plane,
        "landmarks": names.iter().zip(&labels).map(|(n, l)| (n.clone(), json!(l))).collect::<serde_json::Map<_,_>>()});
    Ok((PlanarTrial { source: path.display().to_string(), rate_hz: ms.rate_hz, time, landmarks, labels }, info))
}

/// Read the ground reaction and bring it to the marker frames.
pub fn load_ground(fs: &ForcesSection, spec: &PlanarSpec, time: &[f64], plane: &str, order: usize) -> Result<(GroundReaction, serde_json::Value)> {
    let segment = spec.segments.iter().position(|s| s.name == fs.segment).ok_or_else(|| {
        anyhow!("[forces] segment = \"{}\": model '{}' has no such segment; its segments are: {}", fs.segment, spec.name, spec.segments.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", "))
    })?;
    let st = myodyn_mocap::sto::read(&fs.file).map_err(|e| anyhow!("{e}"))?;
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

/// Run an already parsed study (`study_path` is only reported).
pub fn run_loaded(study: &Study, study_path: &Path, out: &Path) -> Result<(PlanarResult, Vec<PathBuf>)> {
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
    let files = output::write(&r, out, OutputOptions { clinical: study.output.clinical, plots: study.output.plots }, facts)?;
    Ok((r, files))
}
