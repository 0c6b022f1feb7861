#![allow(dead_code)]
use std::path::PathBuf;

pub const WALK: &str = "c3d/c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d";
pub const JUMP: &str = "jump/vertical_jump_sample_jump2.c3d";

/// Path of a file of the shared data folder, or None (the test then prints SKIPPED).
pub fn data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data")).join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}
