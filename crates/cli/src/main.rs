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
    /// Check a study file without running it: keys, values, the files it names.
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

fn real_main(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Run { study, out } => {
            let s = Study::load(&study)?;
            let r = runner::run(&s, &study, &out, None)?;
            let mut text = r.report.clone();
            if let Some((m, src)) = &r.body_mass {
                text.push_str(&format!("  body mass {m:.2} kg ({src})\n"));
            }
            for p in &r.phases {
                text.push_str(&format!("  {}{} {:.4}–{:.4} s\n", p.kind, p.side.as_ref().map(|s| format!(" ({s})")).unwrap_or_default(), p.start_s, p.end_s));
            }
            for f in &r.files {
                text.push_str(&format!("  wrote {}\n", f.display()));
            }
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
            emit(&format!("{}: a valid {} study; it reads {} file(s)\n", study.display(), s.family.name(), s.input_files().len()));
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
    }
    Ok(())
}

/// Print to stdout; a closed pipe (e.g. `| head`) is not an error worth a panic.
fn emit(s: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(s.as_bytes());
}
