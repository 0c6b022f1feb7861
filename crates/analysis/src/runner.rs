//! One run of one study: the family's stages, then the checks and the summary every run has,
//! all staged in one [`OutputSet`] and committed together.
//!
//! Stages, in order:
//! 1. `(study) => (family outputs staged, Staged)`: leg3 ([`crate::run::run_leg`]), body12
//!    ([`crate::jump::run_body12`]), body44 / body44_legs ([`crate::spatial::run_spatial`]),
//!    OpenSim ([`crate::osim_run::run`]). The jump models first run the trial stage
//!    ([`crate::jump::trial_jump`]), so both report the same body mass and phases.
//! 2. `(staged tables) => (check)`: a NaN in a table that no per-frame status explains, or any
//!    value ≥ 1e6 in magnitude, is an error (nothing is written).
//! 3. `(Staged, study, inputs) => (summary.json)`: the family's summary plus `warnings`,
//!    `body_mass_kg`, `body_mass_source`, `phases`, `files` and `provenance` (myodyn version,
//!    the resolved study, a hash of each input file).
//! 4. `(staging) => (DIR)`: one commit ([`OutputSet::commit`]).

use crate::study::{Family, Study};
use crate::{Context, Result};
use myodyn_report::OutputSet;
use serde_json::json;
use std::path::{Path, PathBuf};

/// One phase of a trial: `support` / `flight` for jumps, `stance` / `swing` per side for walking.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PhaseRow {
    /// `support`, `flight`, `stance` or `swing`.
    pub kind: String,
    /// `left` / `right` (walking), none for the whole body.
    pub side: Option<String>,
    /// Start, s.
    pub start_s: f64,
    /// End, s.
    pub end_s: f64,
}

/// What a family's stage reports besides its staged files.
#[derive(Debug, Clone, Default)]
pub struct Staged {
    /// Lines for the console.
    pub report: String,
    /// Warnings (each names the check, the file and the frames).
    pub warnings: Vec<String>,
    /// Body mass (kg) and where it came from.
    pub body_mass: Option<(f64, String)>,
    /// Phases of the trial.
    pub phases: Vec<PhaseRow>,
    /// Tables in which NaN is explained by a per-frame status (e.g. unsolved muscle frames).
    pub nan_tables: Vec<&'static str>,
}

/// Progress of a long stage: `(stage name, done, total)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, usize, usize);

/// What a run did.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The model family.
    pub family: Family,
    /// Files written (final paths).
    pub files: Vec<PathBuf>,
    /// Warnings (also in summary.json → warnings).
    pub warnings: Vec<String>,
    /// Body mass (kg) and its source.
    pub body_mass: Option<(f64, String)>,
    /// Phases.
    pub phases: Vec<PhaseRow>,
    /// The family's console lines.
    pub report: String,
}

/// Run `study` (read from `study_path`, which is only reported) into `out`: every output or
/// none.
pub fn run(study: &Study, study_path: &Path, out: &Path, progress: Option<Progress>) -> Result<RunOutcome> {
    let mut noop = |_: &str, _: usize, _: usize| {};
    let progress: Progress = match progress {
        Some(p) => p,
        None => &mut noop,
    };
    let mut set = OutputSet::new(out).with_context(|| format!("preparing the output folder {}", out.display()))?;
    progress(study.family.name(), 0, 1);
    let staged = match study.family {
        Family::Leg3 => crate::run::run_leg(study, study_path, &mut set)?,
        Family::Body12 => crate::jump::run_body12(study, study_path, &mut set)?,
        Family::Body44 | Family::Body44Legs => crate::spatial::run_spatial(study, study_path, &mut set)?,
        Family::Osim => {
            let r = crate::osim_run::run(study, study_path, &mut set)?;
            let mut warnings = r.warnings.clone();
            warnings.extend(r.model_warnings.iter().cloned());
            if !r.so_failures.is_empty() {
                warnings.push(format!("static optimization: {} of {} frames not solved (summary.json → static_optimization.failures)", r.so_failures.len(), r.frames));
            }
            let mass = study.subject.mass_kg.map(|m| (m, "study ([subject] mass_kg)".to_string()));
            Staged { report: r.report(), warnings, body_mass: mass, phases: Vec::new(), nan_tables: vec!["muscle_forces.csv", "activations.csv", "joint_reactions_muscles.csv"] }
        }
    };
    progress(study.family.name(), 1, 1);
    check_tables(&set, &staged)?;
    let mut summary: serde_json::Map<String, serde_json::Value> = match set.read_staged("summary.json") {
        Some(t) => serde_json::from_str(&t).map_err(|e| err!("summary.json of the run is not JSON: {e}"))?,
        None => serde_json::Map::new(),
    };
    summary.insert("warnings".into(), json!(staged.warnings));
    if let Some((m, src)) = &staged.body_mass {
        summary.insert("body_mass_kg".into(), json!(m));
        summary.insert("body_mass_source".into(), json!(src));
    }
    summary.insert("phases".into(), json!(staged.phases));
    summary.insert("provenance".into(), provenance(study)?);
    let mut files: Vec<String> = set.files().to_vec();
    if !files.iter().any(|f| f == "summary.json") {
        files.push("summary.json".into());
    }
    summary.insert("files".into(), json!(files));
    set.write_json("summary.json", &serde_json::Value::Object(summary))?;
    let files = set.commit().with_context(|| format!("writing results into {}", out.display()))?;
    Ok(RunOutcome { family: study.family, files, warnings: staged.warnings, body_mass: staged.body_mass, phases: staged.phases, report: staged.report })
}

/// `(staged CSV tables) => ()`: any value ≥ 1e6 in magnitude, and NaN outside the tables whose
/// per-frame status explains it, is an error naming the table, column and row.
///
/// A byte scan: a field is parsed only when it can be out of range (an exponent, a letter, or
/// seven digits before the point), so the check costs little beside writing the tables.
fn check_tables(set: &OutputSet, staged: &Staged) -> Result<()> {
    for name in set.files().iter().filter(|f| f.ends_with(".csv")) {
        let Some(text) = set.read_staged(name) else { continue };
        let nan_ok = staged.nan_tables.iter().any(|t| t == name);
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        for (row, line) in lines.enumerate() {
            for (col, field) in line.split(',').enumerate() {
                let b = field.as_bytes();
                let digits_before_point = b.iter().take_while(|&&c| c != b'.' && c != b'e' && c != b'E').filter(|c| c.is_ascii_digit()).count();
                let suspicious = digits_before_point >= 7 || b.iter().any(|c| c.is_ascii_alphabetic());
                if !suspicious {
                    continue;
                }
                let Ok(v) = field.parse::<f64>() else { continue };
                let bad = if v.is_nan() { !nan_ok } else { v.abs() >= 1e6 };
                if bad {
                    bail!(Check, "result check: {name}, column '{}', row {}: {v} ({}); nothing was written",
                        header.get(col).copied().unwrap_or("?"), row + 1,
                        if v.is_nan() { "a NaN that no per-frame status explains" } else { "a magnitude of 1e6 or more is not a plausible joint load: check the units of the inputs" });
                }
            }
        }
    }
    Ok(())
}

/// `(study) => (myodyn version, the resolved study, a 128-bit XXH3 hash of each input file)`.
pub fn provenance(study: &Study) -> Result<serde_json::Value> {
    let mut inputs = Vec::new();
    for p in study.input_files() {
        let bytes = std::fs::read(&p).map_err(|e| err!(Input, "{}: {e}", p.display()))?;
        inputs.push(json!({"file": p.display().to_string(), "bytes": bytes.len(), "xxh3_128": format!("{:032x}", xxhash_rust::xxh3::xxh3_128(&bytes))}));
    }
    Ok(json!({"myodyn_version": env!("CARGO_PKG_VERSION"), "study": serde_json::to_value(study)?, "inputs": inputs}))
}
