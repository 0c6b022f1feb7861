//! `myodyn`: motion capture and force plates → joint torques, joint reactions, muscle forces.
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

use myodyn_analysis::study::Study;
use myodyn_analysis::{cmd_c3d, demo, runner};

/// myodyn turns motion capture and force plates into the loads inside the body.
///
/// Start with `myodyn demo --out demo_out` (no input files needed), then write a study file
/// (see docs/USER_GUIDE.md) and run `myodyn run study.toml --out results`.
#[derive(Parser)]
#[command(name = "myodyn", version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Run a study file (every model: leg3, body12, body44, body44_legs, OpenSim .osim).
    ///
    /// Writes into DIR, all together or not at all: the model's tables (joint_moments.csv,
    /// joint_reactions.csv, kinematics.csv, …), plots and summary.json (warnings, body mass and
    /// its source, phases, files, provenance). Conventions of every output: docs/USER_GUIDE.md.
    /// `jump`, `spatial` and `forward` are other names for `run`.
    #[command(visible_aliases = ["jump", "spatial", "forward"])]
    Run {
        /// The study file (TOML). Paths inside it are relative to it.
        study: PathBuf,
        /// Output folder: new, empty, or a previous myodyn output (whose files are replaced).
        #[arg(long, default_value = "myodyn_out")]
        out: PathBuf,
    },
    /// Check a study file: its keys and values, the files it names, and a dry run of the
    /// analysis (what `run` would refuse is an error here too; nothing is written).
    Check {
        /// The study file (TOML).
        study: PathBuf,
    },
    /// Show what a C3D file holds: frames, rates, points, analog channels, force platforms
    /// (type, corners, origin), events and any warnings about the file.
    C3d {
        /// The C3D file.
        file: PathBuf,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Convert a C3D file to OpenSim's formats: markers as TRC (mm) and force-plate ground
    /// reactions as a GRF .mot (per plate: ground_force_v*, ground_force_p* = centre of pressure,
    /// ground_torque_* = free moment; lab axes as in the file).
    Convert {
        /// The C3D file.
        file: PathBuf,
        /// Write markers here (.trc).
        #[arg(long)]
        trc: Option<PathBuf>,
        /// Write ground reactions here (.mot).
        #[arg(long)]
        mot: Option<PathBuf>,
        /// Vertical force (N) below which a plate's centre of pressure is undefined and no load is written.
        #[arg(long, default_value_t = 20.0)]
        threshold: f64,
        /// Write OpenSim-ready files into this folder (all or none): <trial>.trc (mm), <trial>_grf.mot
        /// (per foot, ground_force_r_v*/p*, ground_torque_r_*, and _l_) and <trial>_grf.xml
        /// (ExternalLoads), in OpenSim's axes (X progression, Y up, Z right). Not with --trc/--mot.
        #[arg(long, value_name = "DIR")]
        opensim: Option<PathBuf>,
        /// With --opensim: the lab's vertical axis (+x, -x, ..., +z, or auto = from the data).
        #[arg(long)]
        vertical: Option<String>,
        /// With --opensim: the lab's direction of progression (+x, ..., or auto).
        #[arg(long)]
        forward: Option<String>,
        /// With --opensim: the body the right foot's load is applied to.
        #[arg(long, default_value = "calcn_r")]
        right_body: String,
        /// With --opensim: the body the left foot's load is applied to.
        #[arg(long, default_value = "calcn_l")]
        left_body: String,
        /// With --opensim: print a JSON summary (frame, contacts, files, each foot's reaction as written) instead of the text report.
        #[arg(long)]
        json: bool,
    },
    /// Run a template study over the trials of a manifest (or of files matching --glob), in
    /// parallel, each trial isolated: a failed trial is reported and the batch goes on; a
    /// re-run skips finished trials. Writes DIR/trials/<id>/, DIR/dataset/ (long tables, CSV
    /// and Parquet) and DIR/batch_report.json. Exit status 0 when the batch ran to its end,
    /// failed trials included (listed in batch_report.json → failed). See docs/BATCH.md.
    Batch {
        /// The manifest (TOML): `template = "study.toml"` and `[[trial]]` entries.
        manifest: Option<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Trials run at once (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run part I of N (0-based; trial k is in part k mod N). Default: from
        /// SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT or JOB_COMPLETION_INDEX/MYODYN_SHARDS.
        #[arg(long)]
        shard: Option<String>,
        /// Build the manifest from the files matching this pattern (with --template).
        #[arg(long, requires = "template")]
        glob: Option<String>,
        /// The template study for --glob.
        #[arg(long)]
        template: Option<PathBuf>,
        /// List the trials that would run, and stop.
        #[arg(long)]
        dry_run: bool,
        /// A trial fails when static optimization fails in more than this fraction of frames.
        #[arg(long, default_value_t = 0.5)]
        max_failed_frames: f64,
        /// Per-trial time limit, s.
        #[arg(long)]
        timeout_s: Option<f64>,
        /// Re-run the trials that failed before with the same inputs.
        #[arg(long)]
        retry_failed: bool,
        /// Combine DIR/shards/*.json into DIR/dataset and DIR/batch_report.json.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["manifest", "glob"])]
        merge: Option<PathBuf>,
    },
    /// Per-kernel timings of this (release) binary for bench/smoke/smoke.py: body12 per-frame
    /// inverse dynamics, C3D reading, leg9 load sharing (writing its frames for SciPy SLSQP).
    #[command(hide = true)]
    Bench {
        /// Also time reading this C3D file.
        #[arg(long)]
        c3d: Option<PathBuf>,
        /// Also solve the leg9 load-sharing frames and write them here (tools/golden/muscle_slsqp.py's input).
        #[arg(long)]
        sharing_frames: Option<PathBuf>,
    },
    /// The embedded default: a generated leg-raising trial (seed 003) analysed with both
    /// formulations; prints a comparison table.
    Demo {
        /// Output folder.
        #[arg(long, default_value = "myodyn_demo")]
        out: PathBuf,
    },
}

fn main() {
    // `run` of an OpenSim study has parallel sections of 0.5–3 ms; the worker thread that runs
    // them needs 1–4 ms to be scheduled the first time on the machines measured, so it is
    // started before anything else (it spins only while a session is open: see myodyn-par).
    let _parallel = matches!(std::env::args().nth(1).as_deref(), Some("run" | "jump" | "spatial" | "forward")).then(myodyn_par::Session::start);
    let cli = Cli::parse();
    if let Err(e) = real_main(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

/// The end-of-run summary: phases and cycles found, peak moments per kg, body mass and its
/// source, the number of warnings (listed after it on stderr).
fn run_summary(r: &runner::RunOutcome) -> String {
    let mut t = String::from("summary:\n");
    if let Some((m, src)) = &r.body_mass {
        t.push_str(&format!("  body mass {m:.2} kg ({src})\n"));
    }
    for p in &r.phases {
        // the planar leg's stance / swing are its plate force on or off (a foot on the floor
        // beside the plates is not in swing): said so, the gait events being the cycles' own
        let kind = match p.kind.as_str() {
            "stance" => "plate contact",
            "swing" => "no plate contact",
            k => k,
        };
        t.push_str(&format!("  {kind}{} {:.4}–{:.4} s\n", p.side.as_ref().map(|s| format!(" ({s})")).unwrap_or_default(), p.start_s, p.end_s));
    }
    match &r.gait {
        Some(g) => {
            for (side, n, k) in &g.cycles {
                t.push_str(&format!("  gait: {n} {side} cycle(s) from {} events, {k} with kinetics (stance on a plate)\n", g.source));
            }
        }
        None => match &r.no_gait_why {
            Some(why) => t.push_str(&format!("  gait: no gait cycles: {why}\n")),
            None => t.push_str("  gait: no gait cycles computed for this run\n"),
        },
    }
    if !r.peaks_per_kg.is_empty() {
        t.push_str("  peak joint moments (N·m/kg, min / max):\n");
        for (n, lo, hi) in &r.peaks_per_kg {
            t.push_str(&format!("    {n:<28} {lo:+8.3} / {hi:+8.3}\n"));
        }
    }
    t.push_str(&format!("  {} warning(s){}\n", r.warnings.len(), if r.warnings.is_empty() { "" } else { " (below)" }));
    t
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Run { study, out } => {
            let s = Study::load(&study)?;
            // a spinner with the stage and the elapsed time (drawn only on a terminal)
            // Off the terminal (a pipe, a file) indicatif draws nothing, but its steady tick
            // would still start a thread that wakes every 120 ms: no bar at all there.
            let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
                let bar = indicatif::ProgressBar::new_spinner();
                bar.set_style(indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed}").unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()));
                bar.enable_steady_tick(std::time::Duration::from_millis(120));
                bar
            } else {
                indicatif::ProgressBar::hidden()
            };
            let mut progress = |stage: &str, done: usize, total: usize| {
                if done < total {
                    bar.set_message(format!("{}: {stage}", study.display()));
                }
            };
            let r = runner::run(&s, &study, &out, Some(&mut progress));
            bar.finish_and_clear();
            let r = r?;
            let mut text = r.report.clone();
            for f in &r.files {
                text.push_str(&format!("  wrote {}\n", f.display()));
            }
            text.push_str(&run_summary(&r));
            emit(&text);
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
        }
        Cmd::Check { study } => {
            let s = Study::load(&study)?;
            let missing: Vec<String> = s.input_files().iter().filter(|p| !p.is_file()).map(|p| p.display().to_string()).collect();
            if !missing.is_empty() {
                anyhow::bail!("{}: the study names files that do not exist: {}", study.display(), missing.join(", "));
            }
            // a dry run: the analysis as `run` does it, into a temporary folder removed after,
            // so that what `run` would refuse (the data's units, gaps, landmarks, cut-offs) is
            // found here too
            let tmp = std::env::temp_dir().join(format!("myodyn-check-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&tmp);
            let r = runner::run(&s, &study, &tmp.join("out"), None);
            let _ = std::fs::remove_dir_all(&tmp);
            let r = r.map_err(|e| anyhow::anyhow!("{}: the study is well formed, but its analysis fails (as `run` would): {e:#}", study.display()))?;
            emit(&format!("{}: a valid {} study; it reads {} file(s); a dry run of the analysis (nothing written) gives {} warning(s)\n", study.display(), s.family.name(), s.input_files().len(), r.warnings.len()));
            for w in &r.warnings {
                eprintln!("warning: {w}");
            }
        }
        Cmd::C3d { file, json } => emit(&cmd_c3d::c3d_info(&file, json)?),
        Cmd::Convert { file, trc, mot, threshold, opensim, vertical, forward, right_body, left_body, json } => {
            if let Some(dir) = opensim {
                if trc.is_some() || mot.is_some() {
                    anyhow::bail!("convert: give either --opensim DIR or --trc/--mot, not both");
                }
                let o = cmd_c3d::OpenSimOptions { threshold_n: threshold, vertical, forward, right_body, left_body };
                let r = cmd_c3d::convert_opensim(&file, &dir, &o)?;
                if json {
                    emit(&(r.summary.to_string() + "\n"));
                } else {
                    emit(&r.report);
                }
                return Ok(());
            }
            if vertical.is_some() || forward.is_some() || json || right_body != "calcn_r" || left_body != "calcn_l" {
                anyhow::bail!("convert: --vertical, --forward, --right-body, --left-body and --json apply to --opensim DIR only");
            }
            if trc.is_none() && mot.is_none() {
                anyhow::bail!("convert: nothing to write; give --trc OUT.trc and/or --mot OUT.mot, or --opensim DIR");
            }
            emit(&cmd_c3d::convert(&file, trc.as_deref(), mot.as_deref(), threshold)?)
        }
        Cmd::Demo { out } => emit(&demo::run(&out)?),
        Cmd::Bench { c3d, sharing_frames } => emit(&myodyn_analysis::kernels::run(c3d.as_deref(), sharing_frames.as_deref())?),
        Cmd::Batch { manifest, out, jobs, shard, glob, template, dry_run, max_failed_frames, timeout_s, retry_failed, merge } => {
            if let Some(dir) = merge {
                let r = myodyn_batch::merge(&dir).map_err(anyhow::Error::msg)?;
                return batch_summary(&dir, &r);
            }
            let m = match (&manifest, &glob, &template) {
                (Some(p), None, _) => myodyn_batch::Manifest::load(p)?,
                (None, Some(g), Some(t)) => myodyn_batch::Manifest::from_glob(g, t)?,
                _ => anyhow::bail!("batch: give a MANIFEST, or --glob PATTERN --template STUDY, or --merge DIR"),
            };
            let shard = match shard {
                Some(s) => myodyn_batch::Shard::parse(&s).map_err(anyhow::Error::msg)?,
                None => myodyn_batch::Shard::from_env(&|v| std::env::var(v).ok()).map_err(anyhow::Error::msg)?.unwrap_or(myodyn_batch::Shard { index: 0, count: 1 }),
            };
            if dry_run {
                let mut text = String::new();
                for t in m.trials.iter().filter(|t| shard.owns(t.index)) {
                    let what = match m.study(t) {
                        Ok(s) => {
                            let files = s.input_files();
                            let missing: Vec<String> = files.iter().filter(|p| !p.is_file()).map(|p| p.display().to_string()).collect();
                            let list = files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(" ");
                            if missing.is_empty() { list } else { format!("ERROR missing: {}\t{list}", missing.join(" ")) }
                        }
                        Err(e) => format!("ERROR {e}"),
                    };
                    text.push_str(&format!("{}\t{}\t{what}\n", t.id, t.subject));
                }
                emit(&text);
                return Ok(());
            }
            let out = out.ok_or_else(|| anyhow::anyhow!("batch: --out DIR is required"))?;
            anyhow::ensure!((0.0..=1.0).contains(&max_failed_frames), "--max-failed-frames {max_failed_frames}: expected a fraction of a trial's frames, 0 to 1");
            let mut opts = myodyn_batch::Options { shard, max_failed_frames, retry_failed, ..Default::default() };
            if let Some(j) = jobs {
                anyhow::ensure!(j >= 1, "--jobs {j}: expected at least 1 thread");
                opts.jobs = j;
            }
            if let Some(t) = timeout_s {
                anyhow::ensure!(t > 0.0 && t.is_finite(), "--timeout-s {t}: expected a positive number of seconds");
                opts.timeout = Some(std::time::Duration::from_secs_f64(t));
            }
            let total = m.trials.iter().filter(|t| shard.owns(t.index)).count() as u64;
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} trials  {msg}  ETA {eta}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
            let progress = |p: myodyn_batch::Progress, r: &myodyn_batch::TrialRecord| {
                if let Some(e) = &r.error {
                    bar.suspend(|| eprintln!("failed: {}: {e}", r.id));
                }
                bar.set_position(p.done as u64);
                bar.set_message(format!("done {} (reused {}), failed {}, remaining {}", p.done - p.failed, p.reused, p.failed, p.total - p.done));
            };
            let report = myodyn_batch::run_trials(&m, &out, &opts, &progress).map_err(anyhow::Error::msg)?;
            bar.finish();
            // the manifest's trials are not needed by the dataset pass (the batch's peak memory)
            drop(m);
            myodyn_batch::finish_shard(&report, &out, &opts).map_err(anyhow::Error::msg)?;
            if shard.count == 1 {
                let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("batch_report.json"))?)?;
                return batch_summary(&out, &r);
            }
            let failed = report.trials.iter().filter(|t| t.error.is_some()).count();
            emit(&format!("shard {}/{}: {} trials, {failed} failed; wrote {}\n", shard.index, shard.count, report.trials.len(), out.join("shards").join(format!("{}.json", shard.name())).display()));
        }
    }
    Ok(())
}

fn batch_summary(dir: &std::path::Path, r: &serde_json::Value) -> Result<()> {
    emit(&format!("{} trials: {} succeeded, {} failed; wrote {}\n", r["trials"], r["succeeded"], r["failed"].as_array().map_or(0, |a| a.len()), dir.join("batch_report.json").display()));
    Ok(())
}

/// Print to stdout; a closed pipe (e.g. `| head`) is not an error worth a panic.
fn emit(s: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(s.as_bytes());
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outcome(gait: Option<runner::GaitSummary>, why: Option<&str>) -> runner::RunOutcome {
        runner::RunOutcome {
            family: myodyn_analysis::study::Family::Leg3,
            files: Vec::new(),
            warnings: vec!["a warning".into()],
            body_mass: Some((77.5, "PROCESSING:Bodymass".into())),
            phases: vec![
                runner::PhaseRow { kind: "swing".into(), side: Some("left".into()), start_s: 0.62, end_s: 2.69 },
                runner::PhaseRow { kind: "stance".into(), side: Some("left".into()), start_s: 2.7, end_s: 3.38 },
            ],
            report: String::new(),
            gait,
            no_gait_why: why.map(str::to_string),
            peaks_per_kg: vec![("knee_moment".into(), -0.5, 1.25)],
        }
    }

    /// The end-of-run summary says what the run found: the cycles per side and where the events
    /// came from, or why there are none (summary.json's reason, not a bare pointer to it).
    #[test]
    fn run_summary_says_cycles_or_why_not() {
        let g = runner::GaitSummary { source: "c3d".into(), cycles: vec![("left".into(), 3, 1)] };
        let s = run_summary(&outcome(Some(g), None));
        assert!(s.contains("body mass 77.50 kg (PROCESSING:Bodymass)"), "{s}");
        assert!(s.contains("gait: 3 left cycle(s) from c3d events, 1 with kinetics"), "{s}");
        // the leg's phases are plate contact, not the gait's stance and swing
        assert!(s.contains("no plate contact (left) 0.6200–2.6900 s") && s.contains("  plate contact (left) 2.7000–3.3800 s"), "{s}");
        assert!(!s.lines().any(|l| l.starts_with("  swing") || l.starts_with("  stance")), "{s}");
        assert!(s.contains("knee_moment") && s.contains("+1.250") && s.contains("1 warning(s) (below)"), "{s}");
        let s = run_summary(&outcome(None, Some("a jump has no gait cycles")));
        assert!(s.contains("gait: no gait cycles: a jump has no gait cycles"), "{s}");
        let s = run_summary(&outcome(None, None));
        assert!(s.contains("gait: no gait cycles computed for this run"), "{s}");
    }
}
