//! Batch runs of one template study over the trials of a manifest, on one machine or as the
//! shards of a cluster job.
//!
//! * [`manifest`]: the manifest (TOML) or a glob → one checked study per trial.
//! * [`run`]: the trials of one shard on `jobs` threads; a failure (bad input, static
//!   optimization failing in too many frames, a timeout, a panic) stays with its trial;
//!   finished trials are reused on a re-run with the same inputs.
//! * [`dataset`]: the per-trial tables gathered into long tables (CSV and Parquet) with
//!   `trial` and `subject` columns, and the gait-cycle means per subject and over all trials.
//!
//! Layout of `DIR`: `trials/<id>/` (one `runner::run` output each), `failed/<id>.json`,
//! `shards/<I>-of-<N>.json`, `dataset/`, `batch_report.json`.
//!
//! Within-trial parallelism: off. A batch holds a `myodyn_par::sessions_off()` guard while its
//! trials run, so an analysis's `Session` (the OpenSim run opens one) opens nothing and
//! `myodyn_par::join` runs both halves on the calling thread: batch threads never share the
//! single spinning worker, which would otherwise take a core from them.

#![warn(missing_docs)]

pub mod dataset;
pub mod manifest;
pub mod run;

use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

pub use manifest::{Manifest, ManifestError, Trial};
pub use run::{Options, Progress};

/// Shard `index` of `count` (0-based): trial k belongs to shard k mod count.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0 … count-1.
    pub index: usize,
    /// ≥ 1.
    pub count: usize,
}

impl Shard {
    /// Parse `I/N`.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (i, n) = s.split_once('/').ok_or_else(|| format!("--shard '{s}': expected I/N, e.g. 0/4"))?;
        let index: usize = i.trim().parse().map_err(|_| format!("--shard '{s}': I is not a number"))?;
        let count: usize = n.trim().parse().map_err(|_| format!("--shard '{s}': N is not a number"))?;
        Shard::new(index, count).map_err(|e| format!("--shard '{s}': {e}"))
    }
    /// A checked shard.
    pub fn new(index: usize, count: usize) -> Result<Shard, String> {
        if count == 0 || index >= count {
            return Err(format!("expected 0 ≤ I < N, found I = {index}, N = {count}"));
        }
        Ok(Shard { index, count })
    }
    /// From the environment of a cluster job: Slurm's `SLURM_ARRAY_TASK_ID` with
    /// `SLURM_ARRAY_TASK_COUNT`, or Kubernetes' `JOB_COMPLETION_INDEX` with `MYODYN_SHARDS`.
    /// `None` when neither is set.
    pub fn from_env(var: &dyn Fn(&str) -> Option<String>) -> Result<Option<Shard>, String> {
        let num = |name: &str| -> Result<Option<usize>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v.trim().parse().map(Some).map_err(|_| format!("{name}={v}: expected a whole number")),
            }
        };
        let (i, n, names) = if let Some(i) = num("SLURM_ARRAY_TASK_ID")? {
            (i, num("SLURM_ARRAY_TASK_COUNT")?, "SLURM_ARRAY_TASK_ID with SLURM_ARRAY_TASK_COUNT")
        } else if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            (i, num("MYODYN_SHARDS")?, "JOB_COMPLETION_INDEX with MYODYN_SHARDS")
        } else {
            return Ok(None);
        };
        let n = n.ok_or_else(|| format!("{names}: the shard count is not set"))?;
        Shard::new(i, n).map(Some).map_err(|e| format!("{names}: {e}"))
    }
    /// Whether trial `k` (0-based, manifest order) is in this shard.
    pub fn owns(&self, k: usize) -> bool {
        k % self.count == self.index
    }
    /// `I-of-N`.
    pub fn name(&self) -> String {
        format!("{}-of-{}", self.index, self.count)
    }
}

/// What happened to one trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrialStatus {
    /// Ran and succeeded now.
    Ran,
    /// Succeeded in an earlier run with the same inputs; not run again.
    Reused,
    /// Failed (see `error`).
    Failed,
}

/// One trial's record in a shard report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Manifest position.
    pub index: usize,
    /// Trial id.
    pub id: String,
    /// Subject (may be empty). Shared: a batch has few subjects and many trials.
    #[serde(with = "shared_str")]
    pub subject: Arc<str>,
    /// What happened.
    pub status: TrialStatus,
    /// The error of a failed trial.
    pub error: Option<String>,
    /// The run's warnings. Shared: a batch's trials mostly repeat a few warnings (at 1,000
    /// trials 2,000 warnings of 175 bytes, 50 different).
    #[serde(with = "shared_strs")]
    pub warnings: Vec<Arc<str>>,
    /// Wall time of this trial in this run, s.
    pub elapsed_s: f64,
}

/// Serde for a shared string (as a plain string).
mod shared_str {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::sync::Arc;
    pub fn serialize<S: Serializer>(v: &Arc<str>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(v)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Arc<str>, D::Error> {
        String::deserialize(d).map(Arc::from)
    }
}

/// Serde for a list of shared strings (as a list of strings).
mod shared_strs {
    use serde::{Deserialize, Deserializer, Serializer};
    use std::sync::Arc;
    pub fn serialize<S: Serializer>(v: &[Arc<str>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| &**x))
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Arc<str>>, D::Error> {
        Vec::<String>::deserialize(d).map(|v| v.into_iter().map(Arc::from).collect())
    }
}

/// One copy of each distinct string: `get` returns the shared copy of `s` (made here, by the
/// calling thread, the first time).
#[derive(Default)]
pub(crate) struct Interner(std::collections::HashSet<Arc<str>>);

impl Interner {
    pub(crate) fn get(&mut self, s: &str) -> Arc<str> {
        if let Some(a) = self.0.get(s) {
            return a.clone();
        }
        let a: Arc<str> = Arc::from(s);
        self.0.insert(a.clone());
        a
    }
}

/// `DIR/shards/<I>-of-<N>.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardReport {
    /// myodyn's version.
    pub myodyn_version: String,
    /// Hash of the manifest text.
    pub manifest_hash: String,
    /// Trials in the whole manifest.
    pub manifest_trials: usize,
    /// This shard.
    pub shard_index: usize,
    /// Shards in all.
    pub shard_count: usize,
    /// Wall time of this shard, s.
    pub elapsed_s: f64,
    /// The trials of this shard, in manifest order.
    pub trials: Vec<TrialRecord>,
}

/// An error of the batch as a whole.
pub type BatchError = String;

/// `(manifest, DIR, options) => (DIR/trials, DIR/shards/<I>-of-<N>.json)`; with one shard
/// also `DIR/dataset` and `DIR/batch_report.json` (as [`merge`] writes them).
pub fn run_batch(manifest: &Manifest, out: &Path, opts: &Options, progress: &(dyn Fn(Progress, &TrialRecord) + Sync)) -> Result<ShardReport, BatchError> {
    let report = run_trials(manifest, out, opts, progress)?;
    finish_shard(&report, out, opts)?;
    Ok(report)
}

/// The first half of [`run_batch`]: `(manifest, DIR, options) => (DIR/trials,
/// DIR/shards/<I>-of-<N>.json)`. The report holds all that the dataset pass needs, so a caller
/// may drop the manifest (~0.5 KB per trial) before [`finish_shard`], as the CLI does: the
/// dataset pass is the batch's peak memory.
pub fn run_trials(manifest: &Manifest, out: &Path, opts: &Options, progress: &(dyn Fn(Progress, &TrialRecord) + Sync)) -> Result<ShardReport, BatchError> {
    let t0 = std::time::Instant::now();
    std::fs::create_dir_all(out.join("shards")).map_err(|e| format!("creating {}: {e}", out.join("shards").display()))?;
    let trials = run::run_shard(manifest, out, opts, progress).map_err(|e| format!("{}: {e}", out.display()))?;
    let report = ShardReport {
        myodyn_version: env!("CARGO_PKG_VERSION").into(),
        manifest_hash: manifest.hash.clone(),
        manifest_trials: manifest.trials.len(),
        shard_index: opts.shard.index,
        shard_count: opts.shard.count,
        elapsed_s: t0.elapsed().as_secs_f64(),
        trials,
    };
    let path = out.join("shards").join(format!("{}.json", opts.shard.name()));
    write_json(&path, &report)?;
    Ok(report)
}

/// The second half of [`run_batch`]: with one shard, `(its report) => (DIR/dataset,
/// DIR/batch_report.json)`; with several, nothing (`merge` does it once all are done).
pub fn finish_shard(report: &ShardReport, out: &Path, opts: &Options) -> Result<(), BatchError> {
    if opts.shard.count == 1 {
        finish(out, std::slice::from_ref(report), opts.jobs.max(1))?;
    }
    Ok(())
}

/// `value` as pretty JSON at `path`, by one rename; serialized straight to the file (the shard
/// report of a large batch is not built as a JSON tree or a string first).
fn write_json<T: serde::Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), BatchError> {
    let tmp = path.with_extension("json.tmp");
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        serde_json::to_writer_pretty(&mut w, value).map_err(std::io::Error::other)?;
        w.write_all(b"\n")?;
        w.flush()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| format!("writing {}: {e}", path.display()))
}

/// `(DIR/shards/*.json) => (DIR/dataset, DIR/batch_report.json)`: the shard reports of one
/// manifest and one shard count, all present, combined. When reports of several shard counts
/// are complete, the most recently written set is used.
pub fn merge(out: &Path) -> Result<serde_json::Value, BatchError> {
    let dir = out.join("shards");
    let rd = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e} (run the shards first)", dir.display()))?;
    let mut reports: Vec<(std::time::SystemTime, ShardReport)> = Vec::new();
    let mut strings = Interner::default();
    for e in rd.filter_map(|e| e.ok()) {
        let p = e.path();
        if p.extension().and_then(|x| x.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        let mut r: ShardReport = serde_json::from_str(&text).map_err(|e| format!("{}: not a shard report: {e}", p.display()))?;
        for t in &mut r.trials {
            t.subject = strings.get(&t.subject);
            t.warnings.iter_mut().for_each(|w| *w = strings.get(w));
        }
        let t = e.metadata().and_then(|m| m.modified()).unwrap_or(std::time::UNIX_EPOCH);
        reports.push((t, r));
    }
    // Group by (manifest, N); keep complete groups; newest first.
    let mut groups: std::collections::BTreeMap<(String, usize), Vec<(std::time::SystemTime, ShardReport)>> = Default::default();
    for (t, r) in reports {
        groups.entry((r.manifest_hash.clone(), r.shard_count)).or_default().push((t, r));
    }
    let mut complete: Vec<(std::time::SystemTime, Vec<ShardReport>)> = Vec::new();
    let mut incomplete = Vec::new();
    for ((_, n), mut g) in groups {
        g.sort_by_key(|(_, r)| r.shard_index);
        g.dedup_by_key(|(_, r)| r.shard_index);
        if g.len() == n {
            let newest = g.iter().map(|(t, _)| *t).max().unwrap_or(std::time::UNIX_EPOCH);
            complete.push((newest, g.into_iter().map(|(_, r)| r).collect()));
        } else {
            let have: Vec<String> = g.iter().map(|(_, r)| r.shard_index.to_string()).collect();
            incomplete.push(format!("{} of {n} shards ({} present)", g.len(), have.join(", ")));
        }
    }
    complete.sort_by_key(|(t, _)| *t);
    let Some((_, set)) = complete.pop() else {
        return Err(format!("{}: no complete set of shard reports: {}", dir.display(), if incomplete.is_empty() { "none found".to_string() } else { incomplete.join("; ") }));
    };
    finish(out, &set, std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// `(shard reports) => (DIR/dataset, DIR/batch_report.json)`.
fn finish(out: &Path, reports: &[ShardReport], threads: usize) -> Result<serde_json::Value, BatchError> {
    let mut trials: Vec<&TrialRecord> = reports.iter().flat_map(|r| r.trials.iter()).collect();
    trials.sort_by_key(|t| t.index);
    let n = reports.first().map_or(0, |r| r.manifest_trials);
    if trials.len() != n || trials.iter().enumerate().any(|(k, t)| t.index != k) {
        return Err(format!("{}: the shard reports cover {} of the manifest's {n} trials", out.display(), trials.len()));
    }
    let ok: Vec<(&str, &str)> = trials.iter().filter(|t| t.status != TrialStatus::Failed).map(|t| (t.id.as_str(), &*t.subject)).collect();
    let tables = dataset::write_dataset(out, &ok, threads)?;
    let failed: Vec<serde_json::Value> = trials.iter().filter(|t| t.status == TrialStatus::Failed).map(|t| serde_json::json!({"id": t.id, "error": t.error})).collect();
    let warnings: serde_json::Map<String, serde_json::Value> = trials.iter().filter(|t| !t.warnings.is_empty()).map(|t| (t.id.clone(), serde_json::json!(t.warnings.iter().map(|w| &**w).collect::<Vec<&str>>()))).collect();
    let r0 = &reports[0];
    let report = serde_json::json!({
        "myodyn_version": r0.myodyn_version,
        "manifest_hash": r0.manifest_hash,
        "trials": n,
        "succeeded": ok.len(),
        "failed": failed,
        "warnings": warnings,
        "reused": trials.iter().filter(|t| t.status == TrialStatus::Reused).count(),
        "shards": r0.shard_count,
        "dataset": tables,
        "elapsed_s": reports.iter().map(|r| r.elapsed_s).fold(0.0, f64::max),
    });
    write_json(&out.join("batch_report.json"), &report)?;
    Ok(report)
}
