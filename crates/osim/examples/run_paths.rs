//! Muscle–tendon lengths and moment arms along a motion with the library (no filtering):
//! `run_paths MODEL.osim COORDINATES.mot OUT.csv` writes `frame,time,muscle,quantity,value`
//! (quantity `length` or a coordinate name, moment arms with |r| ≥ 1e-9 only). Used by
//! bench/opensim/compare_paths.py beside OpenSim's `getLength` / `computeMomentArm`.
use myodyn_osim::{CoordinateTable, MuscleAnalysis, OsimModel};
use std::io::Write;

fn main() {
    if let Err(e) = run() {
        eprintln!("run_paths: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() != 3 {
        return Err("usage: run_paths MODEL COORDS OUT.csv".into());
    }
    let model = OsimModel::from_file(&a[0])?;
    let st = myodyn_mocap::sto::read(std::path::Path::new(&a[1]))?;
    let (coords, _) = CoordinateTable::from_storage(&model, &st)?;
    let ma = MuscleAnalysis::run(&model, &coords.time, &coords.values, None)?;
    let mut f = std::io::BufWriter::new(std::fs::File::create(&a[2])?);
    writeln!(f, "frame,time,muscle,quantity,value")?;
    for (k, t) in ma.time.iter().enumerate() {
        for (m, name) in ma.muscles.iter().enumerate() {
            writeln!(f, "{k},{t},{name},length,{:.15e}", ma.length[m][k])?;
            for (c, cn) in ma.coordinates.iter().enumerate() {
                let r = ma.moment_arm[m][c][k];
                if r.abs() >= 1e-9 {
                    writeln!(f, "{k},{t},{name},{cn},{r:.15e}")?;
                }
            }
        }
    }
    Ok(())
}
