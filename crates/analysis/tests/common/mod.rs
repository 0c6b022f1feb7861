//! Helpers shared by this crate's integration tests (each test file is its own crate and uses
//! what it needs).
#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// `../shared/data` of the workspace.
pub const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data");

/// A file under `../shared/data`, or `None` (and a SKIPPED line) where the data are absent.
pub fn data(rel: &str) -> Option<PathBuf> {
    let p = Path::new(DATA).join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

/// Runs a study given as text (written to a temporary `study.toml`, outputs in its `out/`).
pub fn run_text(text: &str) -> (tempfile::TempDir, myodyn_analysis::runner::RunOutcome) {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("study.toml");
    std::fs::write(&p, text).unwrap();
    let s = myodyn_analysis::study::Study::load(&p).unwrap();
    let r = myodyn_analysis::runner::run(&s, &p, &dir.path().join("out"), None).unwrap();
    (dir, r)
}
