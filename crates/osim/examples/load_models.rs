//! Loads each `.osim` named on the command line and prints one line per model:
//! `loaded` (with counts of warnings and of elements that refuse ID / SO),
//! `refused-by-name` (an element the reader does not support, with the message) or
//! `other-error`. Used by bench/opensim/load_all_models.sh. Exit status 1 if any model
//! gave an other-error (a panic also counts: each model is loaded under catch_unwind).
use myodyn_osim::{Analysis, OsimError, OsimModel};

fn main() {
    let mut bad = 0;
    for path in std::env::args().skip(1) {
        let r = std::panic::catch_unwind(|| OsimModel::from_file(&path));
        match r {
            Ok(Ok(m)) => {
                let id = m.check_supported(Analysis::InverseDynamics).err();
                let so = m.check_supported(Analysis::StaticOptimization).err();
                println!(
                    "{path}\tloaded\t{} bodies, {} coordinates, {} muscles, {} couplers, {} coordinate actuators, {} warnings; ID: {}; SO: {}",
                    m.bodies.len() - 1,
                    m.coordinates.len(),
                    m.muscles.len(),
                    m.couplers.len(),
                    m.coordinate_actuators.len(),
                    m.warnings.len(),
                    id.map_or("ok".to_string(), |e| format!("refused: {e}")),
                    so.map_or("ok".to_string(), |e| format!("refused: {e}")),
                );
            }
            Ok(Err(e @ OsimError::Unsupported { .. })) => {
                println!("{path}\trefused-by-name\t{e}")
            }
            Ok(Err(e)) => {
                bad += 1;
                println!("{path}\tother-error\t{e}")
            }
            Err(_) => {
                bad += 1;
                println!("{path}\tother-error\tpanic")
            }
        }
    }
    std::process::exit(if bad > 0 { 1 } else { 0 });
}
