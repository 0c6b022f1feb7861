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
use myodyn_report::{OutputSet, Table};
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
    /// A walking trial's quantities and event inputs for the gait stage.
    pub gait: Option<crate::gait_stage::GaitTrial>,
    /// Why the run has no gait cycles (e.g. a jump), for summary.json → gait.
    pub no_gait: Option<String>,
    /// The report's stick figure.
    pub stick: Option<myodyn_report::html::StickFigure>,
}

/// What the gait stage found, for the console.
#[derive(Debug, Clone, Default)]
pub struct GaitSummary {
    /// Where the events came from (`c3d`, `plates`, `kinematics`).
    pub source: String,
    /// `(side, cycles, cycles with kinetics)`.
    pub cycles: Vec<(String, usize, usize)>,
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
    /// Gait events and cycles (None: not a walking trial, or no events found).
    pub gait: Option<GaitSummary>,
    /// Why there are no gait cycles (when `gait` is None; as summary.json → gait → why).
    pub no_gait_why: Option<String>,
    /// Peak joint moments per kg of body mass `(column, min, max)` from joint_moments.csv.
    pub peaks_per_kg: Vec<(String, f64, f64)>,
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
            let stick = r.stick.clone();
            Staged { report: r.report(), warnings, body_mass: mass.or(r.model_mass.clone()), phases: Vec::new(), nan_tables: vec!["muscle_forces.csv", "activations.csv", "joint_reactions_muscles.csv"], gait: r.gait.clone(), no_gait: None, stick }
        }
    };
    progress(study.family.name(), 1, 1);
    let mut staged = staged;
    let mut gait_why: Option<String> = None;
    // The result check of the family's tables, made before the gait stage stages its own
    // (checked after it); its error is returned after the gait stage's, as when every table
    // was checked after it.
    let mut nan_tables = staged.nan_tables.clone();
    if staged.gait.is_some() {
        nan_tables.extend(GAIT_NAN_TABLES);
    }
    let family_csvs: Vec<String> = set.files().iter().filter(|f| f.ends_with(".csv")).cloned().collect();
    let family_check = check_files(&set, &family_csvs, &nan_tables);
    // The report's plots over time need only the family's tables: their JSON is written on the
    // second core while this thread runs the gait stage.
    let plots = study.report().then(|| crate::report_page::time_plots(&set, staged.gait.as_ref()));
    let (gait, prepared) = myodyn_par::join(
        || -> Result<Option<_>> {
            let Some(trial) = &staged.gait else { return Ok(None) };
            progress("gait cycles", 0, 1);
            let mut w = Vec::new();
            let g = crate::gait_stage::stage_gait(study, trial, &mut set, &mut w)?;
            Ok(Some((g, w)))
        },
        || plots.map(|(p, notes)| crate::report_page::PreparedSeries { json: myodyn_report::html::series_json(&p), notes }),
    );
    let gait = gait?;
    let gait = match gait {
        Some((g, w)) => {
            staged.warnings.extend(w);
            staged.nan_tables.extend(GAIT_NAN_TABLES);
            progress("gait cycles", 1, 1);
            match g {
                Ok(g) => Some(g),
                Err(why) => {
                    gait_why = Some(why);
                    None
                }
            }
        }
        None => None,
    };
    family_check?;
    let rest: Vec<String> = set.files().iter().filter(|f| f.ends_with(".csv") && !family_csvs.contains(f)).cloned().collect();
    check_files(&set, &rest, &staged.nan_tables)?;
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
    match (&gait, &staged.gait, &staged.no_gait) {
        (Some(g), _, _) => {
            summary.insert("gait".into(), g.facts.clone());
        }
        (None, Some(_), _) => {
            summary.insert("gait".into(), json!({"cycles": 0, "why": gait_why.clone().unwrap_or_default()}));
        }
        (None, None, Some(why)) => {
            gait_why = Some(why.clone());
            summary.insert("gait".into(), json!({"cycles": 0, "why": why}));
        }
        _ => {}
    }
    let peaks_per_kg = peaks_per_kg(&set, staged.body_mass.as_ref().map(|m| m.0));
    if !peaks_per_kg.is_empty() {
        summary.insert("peak_moments_nm_per_kg".into(), json!(peaks_per_kg.iter().map(|(n, lo, hi)| (n.clone(), json!({"min": lo, "max": hi}))).collect::<serde_json::Map<_, _>>()));
    }
    summary.insert("provenance".into(), provenance(study)?);
    let mut files: Vec<String> = set.files().to_vec();
    if !files.iter().any(|f| f == "summary.json") {
        files.push("summary.json".into());
    }
    if study.report() {
        files.push("report.html".into());
    }
    summary.insert("files".into(), json!(files));
    let mut summary = serde_json::Value::Object(summary);
    if study.report() {
        progress("report.html", 0, 1);
        let title = format!("{} — {}", study_path.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default(), study.family.name());
        let mut shown = summary.clone();
        if let Some(o) = shown.as_object_mut() {
            o.remove("provenance");
            o.remove("files");
        }
        // the page's notes on a table too wide to plot whole are shown on it only; a normal
        // band that matches no plot is a warning of the run
        let w = crate::report_page::stage_report(study, &mut set, &title, &shown, &staged.warnings, staged.gait.as_ref(), gait.as_ref(), staged.stick.take(), prepared)?;
        if !w.is_empty() {
            if let Some(a) = summary.get_mut("warnings").and_then(|a| a.as_array_mut()) {
                a.extend(w.iter().map(|x| json!(x)));
            }
            staged.warnings.extend(w);
        }
        progress("report.html", 1, 1);
    }
    set.write_json("summary.json", &summary)?;
    let files = set.commit().with_context(|| format!("writing results into {}", out.display()))?;
    let gait_summary = gait.as_ref().map(|g| GaitSummary {
        source: g.source.as_str().to_string(),
        cycles: g.facts["sides"].as_object().map(|m| m.iter().map(|(k, v)| (k.clone(), v["cycles"].as_u64().unwrap_or(0) as usize, v["cycles_with_kinetics"].as_u64().unwrap_or(0) as usize)).collect()).unwrap_or_default(),
    });
    Ok(RunOutcome { family: study.family, files, warnings: staged.warnings, body_mass: staged.body_mass, phases: staged.phases, report: staged.report, gait: gait_summary, no_gait_why: gait_why, peaks_per_kg })
}

/// `(staged joint_moments.csv, body mass) => (per column ending in _moment: min and max per kg)`.
fn peaks_per_kg(set: &OutputSet, mass: Option<f64>) -> Vec<(String, f64, f64)> {
    let (Some(m), Some(text)) = (mass, set.read_staged("joint_moments.csv")) else { return Vec::new() };
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let mut acc: Vec<(String, f64, f64)> = head.iter().filter(|h| h.ends_with("_moment")).map(|h| (h.to_string(), f64::INFINITY, f64::NEG_INFINITY)).collect();
    let idx: Vec<usize> = head.iter().enumerate().filter(|(_, h)| h.ends_with("_moment")).map(|(k, _)| k).collect();
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        for (a, &k) in acc.iter_mut().zip(&idx) {
            if let Some(v) = f.get(k).and_then(|v| v.parse::<f64>().ok()).filter(|v| v.is_finite()) {
                a.1 = a.1.min(v / m);
                a.2 = a.2.max(v / m);
            }
        }
    }
    acc.retain(|a| a.1.is_finite());
    acc
}

/// The gait stage's tables in which NaN is explained (a side's kinetics without a cycle on a plate).
const GAIT_NAN_TABLES: [&str; 3] = ["gait_cycles.csv", "gait_cycles_mean.csv", "spatiotemporal.csv"];

/// `(staged CSV tables named, in order) => ()`: any value ≥ 1e6 in magnitude, and NaN outside
/// `nan_tables` (whose per-frame status explains it), is an error naming the table, column and
/// row. A table kept in memory ([`OutputSet::kept_table`]) is checked on its numbers (the same
/// verdict and message as on its text: the text reads back exactly, and a magnitude ≥ 1e6 is
/// written with an exponent or seven digits before the point); the others on their text.
fn check_files(set: &OutputSet, names: &[String], nan_tables: &[&str]) -> Result<()> {
    for name in names {
        let nan_ok = nan_tables.iter().any(|t| t == name);
        if let Some(t) = set.kept_table(name) {
            check_table(name, t, nan_ok)?;
            continue;
        }
        let Some(text) = set.read_staged(name) else { continue };
        check_text(name, &text, nan_ok)?;
    }
    Ok(())
}

fn check_failure(name: &str, column: &str, row: usize, v: f64) -> crate::Error {
    err!(Check, "result check: {name}, column '{column}', row {row}: {v} ({}); nothing was written",
        if v.is_nan() { "a NaN that no per-frame status explains" } else { "a magnitude of 1e6 or more is not a plausible joint load: check the units of the inputs" })
}

/// [`check_text`] on a kept table's numbers, row by row as the text is scanned.
pub fn check_table(name: &str, t: &Table, nan_ok: bool) -> Result<()> {
    let bad = |v: f64| if v.is_nan() { !nan_ok } else { v.abs() >= 1e6 };
    for (r, &tm) in t.time.iter().enumerate() {
        if bad(tm) {
            return Err(check_failure(name, "time", r + 1, tm));
        }
        for (n, v) in &t.columns {
            if let Some(&x) = v.get(r) {
                if bad(x) {
                    return Err(check_failure(name, n, r + 1, x));
                }
            }
        }
    }
    Ok(())
}

/// One table of [`check_files`].
///
/// One pass over the bytes: a field is parsed only when it can be out of range (it has a
/// letter, i.e. an exponent, NaN, inf or text, or seven digits before its decimal point), so
/// the check costs little beside writing the tables. Lines are those of `str::lines` (a '\r'
/// before a '\n' is not part of the field).
pub fn check_text(name: &str, text: &str, nan_ok: bool) -> Result<()> {
    let b = text.as_bytes();
    let Some(head_end) = b.iter().position(|&c| c == b'\n') else { return Ok(()) };
    let (mut row, mut col, mut start) = (0usize, 0usize, head_end + 1);
    let (mut digits, mut before_point, mut letter) = (0u32, true, false);
    for i in head_end + 1..=b.len() {
        let c = if i < b.len() { b[i] } else { b'\n' };
        if c == b',' || c == b'\n' {
            if letter || digits >= 7 {
                let end = if c == b'\n' && i < b.len() && i > start && b[i - 1] == b'\r' { i - 1 } else { i };
                // fields end at ASCII bytes, so a field of UTF-8 text is UTF-8
                if let Ok(v) = std::str::from_utf8(&b[start..end]).unwrap_or("").parse::<f64>() {
                    let bad = if v.is_nan() { !nan_ok } else { v.abs() >= 1e6 };
                    if bad {
                        let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').collect();
                        return Err(check_failure(name, header.get(col).copied().unwrap_or("?"), row + 1, v));
                    }
                }
            }
            (digits, before_point, letter) = (0, true, false);
            start = i + 1;
            if c == b'\n' {
                row += 1;
                col = 0;
            } else {
                col += 1;
            }
        } else if c.is_ascii_alphabetic() {
            letter = true;
        } else if before_point {
            if c == b'.' {
                before_point = false;
            } else if c.is_ascii_digit() {
                digits += 1;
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
