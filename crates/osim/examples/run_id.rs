//! Inverse dynamics with the library, as OpenSim's InverseDynamicsTool is run:
//! `run_id MODEL.osim COORDINATES.mot LOADS.xml|- CUTOFF_HZ|-1 OUT.sto`
//! (`processing = "opensim"`; a negative cut-off means unfiltered). Writes the generalized
//! forces with OpenSim's column names. Used by bench/opensim/compare_id.py.
use myodyn_osim::{run_id, CoordinateTable, ExternalLoads, IdOptions, OsimModel, Processing};
use std::io::Write;

fn main() {
    if let Err(e) = run() {
        eprintln!("run_id: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() != 5 {
        return Err("usage: run_id MODEL.osim COORDINATES.mot LOADS.xml|- CUTOFF_HZ OUT.sto".into());
    }
    let model = OsimModel::from_file(&a[0])?;
    let st = myodyn_mocap::sto::read(std::path::Path::new(&a[1]))?;
    let (coords, missing) = CoordinateTable::from_storage(&model, &st)?;
    if !missing.is_empty() {
        eprintln!("run_id: coordinates missing from the file take their default: {missing:?}");
    }
    let loads = if a[2] == "-" { None } else { Some(ExternalLoads::from_file(&a[2], None, &model)?) };
    let fc: f64 = a[3].parse()?;
    let processing = Processing::OpenSim { cutoff_hz: (fc >= 0.0).then_some(fc) };
    let t0 = std::time::Instant::now();
    let id = run_id(&model, &coords, loads.as_ref(), &IdOptions { processing })?;
    eprintln!("run_id: {} frames in {:.1} ms", id.time.len(), t0.elapsed().as_secs_f64() * 1e3);
    let mut f = std::io::BufWriter::new(std::fs::File::create(&a[4])?);
    writeln!(f, "Inverse Dynamics Generalized Forces\nversion=1\nnRows={}\nnColumns={}\ninDegrees=no\nendheader", id.time.len(), id.labels.len() + 1)?;
    writeln!(f, "time\t{}", id.labels.join("\t"))?;
    for k in 0..id.time.len() {
        write!(f, "{:.10}", id.time[k])?;
        for c in &id.columns {
            write!(f, "\t{:.12e}", c[k])?;
        }
        writeln!(f)?;
    }
    Ok(())
}
