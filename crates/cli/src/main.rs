//! `myodyn`: motion capture and force plates → joint torques, joint reactions, muscle forces.
use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::PathBuf;

use myodyn::{cmd_c3d, demo, run};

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
    },
    /// The embedded default: a generated leg-raising trial (seed 003) analysed with both
    /// formulations; prints a comparison table.
    Demo {
        /// Output folder.
        #[arg(long, default_value = "myodyn_demo")]
        out: PathBuf,
    },
    /// Forward dynamics after a study's inverse dynamics (the round trip of seed 003 §5).
    ///
    /// Runs the study like `run`, then its [forward] section (default: drive = "inverse", free
    /// hip loaded by the hip reaction, natural coordinates, rtol 1e-8), writing also
    /// forward_trajectory.csv, forward_drift.json and forward_hip.svg.
    Forward {
        /// The study file (TOML).
        study: PathBuf,
        /// Output folder (created if missing).
        #[arg(long, default_value = "myodyn_out")]
        out: PathBuf,
    },
    /// A jump with the whole-body model body12 (seed 000): push-off, flight and landing from a
    /// C3D file with force plates — body mass from the data, flight residuals and COM parabola,
    /// computed vs measured ground reaction, joint moments (see examples/jump/study.toml).
    ///
    /// Study sections: [jump] file, formulation ("projection" | "natural"), side ("auto" |
    /// "right" | "left": whose markers make the bilateral leg and arm; auto rejects a foot whose
    /// markers cannot be on a foot); [subject] mass_kg, height_m (estimated when absent);
    /// [processing] cutoff_hz, order; [forces] threshold_n, remove_flight_offset,
    /// offset_detect_n; [contact] heel_rise_m; [muscles] set = "leg23", criterion
    /// ("cubic-stress" | "activation" | "pseudo-inverse" | "min-max"), reserves: the seed-000
    /// hybrid of 23 muscles at hip, knee and ankle with net torques elsewhere; [output] plots.
    Jump {
        /// The jump study file (TOML).
        study: PathBuf,
        /// Output folder (created if missing).
        #[arg(long, default_value = "myodyn_jump")]
        out: PathBuf,
    },
    // --- spatial (seed 002, crate myodyn-natural3d) ---
    /// Spatial (3D) inverse dynamics in natural coordinates (seed 002): body44, the whole body
    /// (16 segments, 44 DOF) on a full-body C3D with two force plates, or its lower-limb part
    /// (18 DOF) on TRC markers with OpenSim ground reactions.
    ///
    /// Inputs (study TOML, paths relative to it, unknown keys rejected): [model] builtin =
    /// "body44" | "body44_legs", mass_kg (body44: optional, estimated by impulse-momentum),
    /// height_m (body44_legs); [markers] file (.c3d | .trc), static (.trc, body44_legs),
    /// cutoff_hz, vertical_axis; [forces] plate_right_foot, plate_left_foot (1-based),
    /// offset_window_s (body44), file (.mot), loads (ExternalLoads .xml) (body44_legs),
    /// cutoff_hz, contact_threshold_n. See examples/body44_jump and examples/body44_walk.
    ///
    /// Writes into DIR (all together or not at all): joint_moments.csv (N·m, net moment of the
    /// proximal ON the distal segment about the joint's anatomical axes, + flexion, adduction,
    /// internal rotation, ankle dorsiflexion and inversion on either side; locked axes are
    /// constraint moments), joint_moments_per_kg.csv, joint_reactions.csv (N, force ON the
    /// distal segment, ground axes: X forward, Y up, Z right), joint_reactions_per_bw.csv,
    /// joint_angles.csv (deg, same signs), summary.json (segment_length_variation_m before /
    /// after, mass; body44 also its source) and, for body44, torque plots per kg (SVG).
    Spatial {
        /// The spatial study file (TOML).
        study: PathBuf,
        /// Output folder (created if missing).
        #[arg(long, default_value = "myodyn_spatial")]
        out: PathBuf,
    },
    // --- end spatial ---
}

fn main() {
    // `run` of an OpenSim study has parallel sections of 0.5–3 ms; the worker thread that runs
    // them needs 1–4 ms to be scheduled the first time on the machines measured, so it is
    // started before anything else (it spins only while a session is open: see myodyn-par).
    let _parallel = (std::env::args().nth(1).as_deref() == Some("run")).then(myodyn_par::Session::start);
    let cli = Cli::parse();
    if let Err(e) = real_main(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn real_main(cli: Cli) -> Result<()> {
    match cli.cmd {
        Cmd::Run { study, out } => {
            // Built-in planar models and OpenSim models ([model] osim) alike.
            emit(&run::run_any(&study, &out)?);
        }
        Cmd::C3d { file, json } => emit(&cmd_c3d::c3d_info(&file, json)?),
        Cmd::Convert { file, trc, mot, threshold } => {
            if trc.is_none() && mot.is_none() {
                anyhow::bail!("convert: nothing to write; give --trc OUT.trc and/or --mot OUT.mot");
            }
            emit(&cmd_c3d::convert(&file, trc.as_deref(), mot.as_deref(), threshold)?)
        }
        Cmd::Demo { out } => {
            emit(&demo::run(&out)?);
        }
        Cmd::Forward { study, out } => {
            emit(&myodyn::forward::forward_command(&study, &out)?);
        }
        Cmd::Jump { study, out } => {
            emit(&myodyn::jump::jump_command(&study, &out)?);
        }
        // --- spatial ---
        Cmd::Spatial { study, out } => {
            emit(&myodyn::spatial::spatial_command(&study, &out)?);
        }
        // --- end spatial ---
    }
    Ok(())
}

/// Print to stdout; a closed pipe (e.g. `| head`) is not an error worth a panic.
fn emit(s: &str) {
    use std::io::Write;
    let _ = std::io::stdout().write_all(s.as_bytes());
}
