//! Static optimization with the library, as OpenSim's AnalyzeTool + StaticOptimization is run:
//! `run_so MODEL.osim COORDINATES.mot LOADS.xml|- CUTOFF_HZ ACTUATORS.xml|- OUT.sto [START END [JR.sto]]`
//! (ID with `processing = "opensim"`, then SO with p = 2 and the model's force set). Writes the
//! muscle and actuator forces (NaN in frames not solved) of the frames inside [START, END]
//! (half a sample of tolerance), the activations and controls in OUT.sto.activation.sto, and prints `frames solved: k of n`; with `JR.sto`, also the
//! joint reactions (on child, in ground; NaN in frames not solved). Used by
//! bench/opensim/compare_so.py.
use myodyn_osim::{
    half_sample, run_id, window_frames, ActuatorSet, CoordinateTable, ExternalLoads, IdOptions,
    OsimModel, Processing, SoOptions, StaticOptimization,
};
use std::io::Write;

fn main() {
    if let Err(e) = run() {
        eprintln!("run_so: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if !(6..=9).contains(&a.len()) || a.len() == 7 {
        return Err("usage: run_so MODEL COORDS LOADS|- CUTOFF ACTUATORS|- OUT.sto [START END [JR.sto]]".into());
    }
    let model = OsimModel::from_file(&a[0])?;
    let st = myodyn_mocap::sto::read(std::path::Path::new(&a[1]))?;
    let (coords, _) = CoordinateTable::from_storage(&model, &st)?;
    let loads = if a[2] == "-" { None } else { Some(ExternalLoads::from_file(&a[2], None, &model)?) };
    let fc: f64 = a[3].parse()?;
    let acts = if a[4] == "-" { ActuatorSet::default() } else { ActuatorSet::from_file(&a[4], &model)? };
    let t0 = std::time::Instant::now();
    let id = run_id(&model, &coords, loads.as_ref(), &IdOptions {
        processing: Processing::OpenSim { cutoff_hz: (fc >= 0.0).then_some(fc) },
    })?;
    let so = StaticOptimization::new(&model, &acts);
    for w in &so.warnings {
        eprintln!("run_so: warning: {w}");
    }
    let r = so.run(&id, loads.as_ref(), &SoOptions::default())?;
    let secs = t0.elapsed().as_secs_f64();
    let (s, e) = if a.len() >= 8 { (Some(a[6].parse()?), Some(a[7].parse()?)) } else { (None, None) };
    let frames = window_frames(&r.time, s, e, half_sample(&r.time));
    let solved = frames.clone().filter(|&k| r.solved[k]).count();
    println!("frames solved: {solved} of {} ({:.2} s for ID + SO of {} frames)", frames.len(), secs, r.time.len());
    for (k, m) in &r.failures {
        if frames.contains(k) {
            println!("failed frame {k}: {m}");
        }
    }
    let mut f = std::io::BufWriter::new(std::fs::File::create(&a[5])?);
    writeln!(f, "Static Optimization forces\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader", frames.len(), r.labels.len() + 1)?;
    writeln!(f, "time\t{}", r.labels.join("\t"))?;
    for k in frames.clone() {
        write!(f, "{:.10}", r.time[k])?;
        for c in &r.forces {
            write!(f, "\t{:.10e}", c[k])?;
        }
        writeln!(f)?;
    }
    // The activations / controls beside it (OUT.sto.activation.sto), for the objective check.
    let mut f = std::io::BufWriter::new(std::fs::File::create(format!("{}.activation.sto", a[5]))?);
    writeln!(f, "Static Optimization activations\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader", frames.len(), r.labels.len() + 1)?;
    writeln!(f, "time\t{}", r.labels.join("\t"))?;
    for k in frames.clone() {
        write!(f, "{:.10}", r.time[k])?;
        for c in &r.activations {
            write!(f, "\t{:.10e}", c[k])?;
        }
        writeln!(f)?;
    }
    drop(f);
    if let Some(jr) = a.get(8) {
        let mut f = std::io::BufWriter::new(std::fs::File::create(jr)?);
        writeln!(f, "Joint reactions\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader", frames.len(), r.reaction_labels.len() + 1)?;
        writeln!(f, "time\t{}", r.reaction_labels.join("\t"))?;
        for k in frames {
            write!(f, "{:.10}", r.time[k])?;
            for c in &r.reactions {
                write!(f, "\t{:.10e}", c[k])?;
            }
            writeln!(f)?;
        }
    }
    Ok(())
}
