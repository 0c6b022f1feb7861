//! Running the trials of one shard: parallel, each failure kept to its trial, resumable.
//!
//! Stages per trial:
//! 1. `(study) => (input hash)`: XXH3-128 of the provenance `runner::provenance` records (myodyn
//!    version, the resolved study, a hash of every input file's bytes).
//! 2. `(hash, DIR/trials/<id>/summary.json) => (skip?)`: a trial whose summary carries the same
//!    `batch.input_hash` and whose listed files all exist is not run again; one that failed for
//!    the same hash (`DIR/failed/<id>.json`) is not retried unless `retry_failed`.
//! 3. `(study) => (outputs in DIR/.staging/<shard>/<id>)`: `runner::run` on its own thread,
//!    inside `catch_unwind`, within the timeout; then the static-optimization check and the
//!    `batch` block added to summary.json.
//! 4. `(staging) => (DIR/trials/<id>)`: one directory rename, so a killed batch leaves either
//!    the finished trial or nothing.

use crate::manifest::{Manifest, Trial};
use crate::{Shard, TrialRecord, TrialStatus};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How a batch runs.
#[derive(Debug, Clone)]
pub struct Options {
    /// Threads running trials (≥ 1).
    pub jobs: usize,
    /// Which part of the manifest this process runs.
    pub shard: Shard,
    /// A trial whose static optimization fails in more than this fraction of its frames fails.
    pub max_failed_frames: f64,
    /// Per-trial time limit.
    pub timeout: Option<Duration>,
    /// Re-run trials that failed before with the same inputs.
    pub retry_failed: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options { jobs: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1), shard: Shard { index: 0, count: 1 }, max_failed_frames: 0.5, timeout: None, retry_failed: false }
    }
}

/// Progress over the trials of a shard.
#[derive(Debug, Clone, Copy, Default)]
pub struct Progress {
    /// Trials of this shard.
    pub total: usize,
    /// Finished (succeeded, reused or failed).
    pub done: usize,
    /// Of which failed.
    pub failed: usize,
    /// Of which reused from an earlier run.
    pub reused: usize,
}

/// `(trial) => (input hash)`, or why the inputs cannot be read.
pub fn input_hash(study: &myodyn_analysis::study::Study) -> Result<String, String> {
    let p = myodyn_analysis::runner::provenance(study).map_err(|e| e.to_string())?;
    Ok(format!("{:032x}", xxhash_rust::xxh3::xxh3_128(p.to_string().as_bytes())))
}

/// Run the trials of `opts.shard` into `out`; `progress` is called (from any thread, one call
/// at a time) after each trial. Returns the records in manifest order.
pub fn run_shard(manifest: &Manifest, out: &Path, opts: &Options, progress: &(dyn Fn(Progress, &TrialRecord) + Sync)) -> std::io::Result<Vec<TrialRecord>> {
    let mine: Vec<&Trial> = manifest.trials.iter().filter(|t| opts.shard.owns(t.index)).collect();
    let staging = out.join(".staging").join(opts.shard.name());
    if staging.exists() {
        std::fs::remove_dir_all(&staging)?;
    }
    std::fs::create_dir_all(&staging)?;
    std::fs::create_dir_all(out.join("trials"))?;
    std::fs::create_dir_all(out.join("failed"))?;
    // the trials run on this function's threads: no within-trial worker spinning beside them
    let _no_sessions = myodyn_par::sessions_off();
    let next = AtomicUsize::new(0);
    let mut records: Vec<Option<TrialRecord>> = vec![None; mine.len()];
    let mut st = Progress { total: mine.len(), ..Default::default() };
    let jobs = opts.jobs.max(1).min(mine.len().max(1));
    // Workers run trials and send their records here; this thread keeps a copy made by itself.
    // A record is the one allocation that outlives a trial: made on a worker, its few hundred
    // bytes would sit among that trial's freed megabytes in the worker's malloc arena and keep
    // them from being reused (with two workers the peak memory then grew with the number of
    // trials: bench/batch/README.md).
    let (tx, rx) = std::sync::mpsc::channel::<(usize, TrialRecord)>();
    let mut strings = crate::Interner::default();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            let tx = tx.clone();
            let next = &next;
            let mine = &mine;
            let staging = &staging;
            s.spawn(move || loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(trial) = mine.get(k) else { break };
                let rec = run_trial(manifest, trial, out, staging, opts);
                release_freed_memory();
                if tx.send((k, rec)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for (k, rec) in rx {
            st.done += 1;
            match rec.status {
                TrialStatus::Failed => st.failed += 1,
                TrialStatus::Reused => st.reused += 1,
                TrialStatus::Ran => {}
            }
            progress(st, &rec);
            // subjects and warnings: one shared copy each (they repeat from trial to trial)
            let copy = TrialRecord { id: rec.id.clone(), subject: strings.get(&rec.subject), error: rec.error.clone(), warnings: rec.warnings.iter().map(|w| strings.get(w)).collect(), ..rec };
            records[k] = Some(copy);
        }
    });
    let _ = std::fs::remove_dir(&staging);
    Ok(records.into_iter().map(|r| r.expect("every trial of the shard was run")).collect())
}

/// Give the memory a finished trial freed back to the system (glibc keeps freed memory in each
/// thread's arena; a trial's megabytes of transient buffers land at different places in it, so
/// without this the resident memory of a long batch crept up with the number of trials).
/// Costs well under a millisecond a trial; elsewhere a no-op.
fn release_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages of malloc's own arenas to the kernel; it
    // touches no memory in use and is thread-safe (it takes each arena's lock).
    unsafe {
        libc::malloc_trim(0);
    }
}

fn record(trial: &Trial, status: TrialStatus, error: Option<String>, warnings: Vec<String>, t0: Instant) -> TrialRecord {
    let warnings = warnings.iter().map(|w| std::sync::Arc::from(w.as_str())).collect();
    TrialRecord { index: trial.index, id: trial.id.clone(), subject: trial.subject.as_str().into(), status, error, warnings, elapsed_s: t0.elapsed().as_secs_f64() }
}

fn run_trial(manifest: &Manifest, trial: &Trial, out: &Path, staging_root: &Path, opts: &Options) -> TrialRecord {
    let t0 = Instant::now();
    let fail = |e: String| record(trial, TrialStatus::Failed, Some(e), Vec::new(), t0);
    let study = match manifest.study(trial) {
        Ok(s) => s,
        Err(e) => return fail(e),
    };
    // 1. The hash.
    let hash = match input_hash(&study) {
        Ok(h) => h,
        Err(e) => return fail(e),
    };
    let final_dir = out.join("trials").join(&trial.id);
    let failed_file = out.join("failed").join(format!("{}.json", trial.id));
    // 2. Skip what is done.
    if let Some(w) = complete(&final_dir, &hash) {
        let _ = std::fs::remove_file(&failed_file);
        return record(trial, TrialStatus::Reused, None, w, t0);
    }
    if !opts.retry_failed {
        if let Some(e) = std::fs::read_to_string(&failed_file).ok().and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok()) {
            if e["input_hash"] == json!(hash) {
                if let Some(msg) = e["error"].as_str() {
                    return record(trial, TrialStatus::Failed, Some(msg.to_string()), Vec::new(), t0);
                }
            }
        }
    }
    // 3. Run.
    let stage = staging_root.join(&trial.id);
    let result = run_isolated(study, manifest.study_path(trial), stage.clone(), hash.clone(), trial.id.clone(), trial.subject.clone(), opts);
    match result {
        Ok(warnings) => {
            // 4. Commit.
            let commit = (|| -> std::io::Result<()> {
                if final_dir.exists() {
                    std::fs::remove_dir_all(&final_dir)?;
                }
                std::fs::rename(&stage, &final_dir)
            })();
            match commit {
                Ok(()) => {
                    let _ = std::fs::remove_file(&failed_file);
                    record(trial, TrialStatus::Ran, None, warnings, t0)
                }
                Err(e) => fail(format!("moving the results into {}: {e}", final_dir.display())),
            }
        }
        Err(e) => {
            let _ = std::fs::remove_dir_all(&stage);
            let _ = write_atomic(&failed_file, &serde_json::to_vec_pretty(&json!({"id": trial.id, "input_hash": hash, "error": e})).unwrap_or_default());
            fail(e)
        }
    }
}

/// The warnings of a finished trial in `dir` for `hash`, or None if it is absent, stale or
/// incomplete.
fn complete(dir: &Path, hash: &str) -> Option<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("summary.json")).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    if v["batch"]["input_hash"].as_str()? != hash {
        return None;
    }
    for f in v["files"].as_array()? {
        if !dir.join(f.as_str()?).is_file() {
            return None;
        }
    }
    Some(v["warnings"].as_array().map(|a| a.iter().filter_map(|w| w.as_str().map(String::from)).collect()).unwrap_or_default())
}

fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = path.with_extension("json.tmp");
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path)
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".into()
    }
}

/// `runner::run` into `stage` inside `catch_unwind`, on its own thread when there is a timeout
/// (a trial past its time is abandoned: its thread finishes in the background but nothing it
/// writes reaches `DIR/trials`). Returns the trial's warnings or its error.
fn run_isolated(study: myodyn_analysis::study::Study, study_path: PathBuf, stage: PathBuf, hash: String, id: String, subject: String, opts: &Options) -> Result<Vec<String>, String> {
    let max_failed = opts.max_failed_frames;
    let job = move || -> Result<Vec<String>, String> {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| myodyn_analysis::runner::run(&study, &study_path, &stage, None)));
        let outcome = match r {
            Ok(Ok(o)) => o,
            Ok(Err(e)) => return Err(e.to_string()),
            Err(p) => return Err(format!("panic (a bug in myodyn; please report it): {}", panic_text(&*p))),
        };
        let sp = stage.join("summary.json");
        let text = std::fs::read_to_string(&sp).map_err(|e| format!("{}: {e}", sp.display()))?;
        let mut v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", sp.display()))?;
        so_check(&v, max_failed)?;
        v["batch"] = json!({"id": id, "subject": subject, "input_hash": hash});
        write_atomic(&sp, &serde_json::to_vec_pretty(&v).map_err(|e| e.to_string())?).map_err(|e| format!("{}: {e}", sp.display()))?;
        Ok(outcome.warnings)
    };
    let Some(limit) = opts.timeout else { return job() };
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::Builder::new()
        .name("myodyn-trial".into())
        .spawn(move || {
            let _ = tx.send(job());
        })
        .map_err(|e| format!("cannot start a thread for the trial: {e}"))?;
    match rx.recv_timeout(limit) {
        Ok(r) => r,
        Err(std::sync::mpsc::RecvTimeoutError::Timeout) => Err(format!("timed out after {} s (--timeout-s)", limit.as_secs_f64())),
        Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => Err("the trial's thread ended without a result".into()),
    }
}

/// `(summary.json) => ()`: static optimization unsolved in more than `max` of the frames is a
/// failure of the trial.
fn so_check(summary: &serde_json::Value, max: f64) -> Result<(), String> {
    let so = &summary["static_optimization"];
    let Some(solved) = so["frames_solved"].as_u64() else { return Ok(()) };
    let failed = so["failures"].as_array().map_or(0, |a| a.len()) as u64;
    let total = solved + failed;
    if total > 0 && failed as f64 > max * total as f64 {
        let first = so["failures"][0]["message"].as_str().unwrap_or("");
        return Err(format!("static optimization failed in {failed} of {total} frames (more than --max-failed-frames {max}); first: {first}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn so_threshold() {
        let s = json!({"static_optimization": {"frames_solved": 4, "failures": [{"frame": 1, "message": "x"}]}});
        assert!(so_check(&s, 0.5).is_ok());
        assert!(so_check(&s, 0.1).is_err());
        let s = json!({"static_optimization": {"frames_solved": 1, "failures": [{"frame": 1, "message": "m"}, {"frame": 2, "message": "m"}]}});
        assert!(so_check(&s, 0.5).unwrap_err().contains("2 of 3"));
        assert!(so_check(&json!({}), 0.0).is_ok());
    }
}
