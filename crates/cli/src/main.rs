//! `myodyn`: motion capture and force plates → joint torques, joint reactions, muscle forces.
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

use myodyn::{demo, run};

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
    /// Run a study file: inverse dynamics with joint reactions, tables, plots, summary.json.
    ///
    /// Writes into DIR: joint_moments.csv (N·m, moment of the proximal segment ON the distal one,
    /// counter-clockwise positive, x forward, y up), joint_reactions.csv (N, force ON the distal
    /// segment, ground axes), kinematics.csv, joint_powers.csv, summary.json and SVG plots. Files
    /// are written all together or not at all.
    Run {
        /// The study file (TOML). Paths inside it are relative to it.
        study: PathBuf,
        /// Output folder (created if missing).
        #[arg(long, default_value = "myodyn_out")]
        out: PathBuf,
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
    let cli = Cli::parse();
    if let Err(e) = real_main(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Run { study, out } => {
            let (r, files) = run::run_study(&study, &out)?;
            let mut s = format!("{} frames, model {}, {} formulation\n", r.time.len(), r.model.name, r.formulation.name());
            for f in files {
                s.push_str(&format!("  wrote {}\n", f.display()));
            }
            emit(&s);
        }
        Cmd::Demo { out } => {
            emit(&demo::run(&out)?);
        }
    }
    Ok(())
}

/// Print to stdout; a closed pipe (e.g. `| head`) is not an error worth a panic.
fn emit(s: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(s.as_bytes());
}
