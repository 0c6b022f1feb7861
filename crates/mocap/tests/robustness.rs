//! Deterministic robustness: mutate real files (bit flips, truncations, random bytes,
//! duplicated/removed lines) and check that every reader returns Ok or Err, never panics,
//! and that every Err names the file and a location. Fixed seed, a few thousand cases.

use myodyn_mocap::c3d::{self, platform::PlatformOptions};
use myodyn_mocap::{sto, trc, Location, MocapError};
use std::path::{Path, PathBuf};

fn data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/"
    ))
    .join(rel);
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// One mutation of `orig`; `hot` bytes at the start (header/parameters) get half the edits.
fn mutate(orig: &[u8], rng: &mut Rng, hot: usize, text: bool) -> Vec<u8> {
    let mut v = orig.to_vec();
    let pick = |rng: &mut Rng, len: usize| {
        if rng.below(2) == 0 {
            rng.below(hot.min(len))
        } else {
            rng.below(len)
        }
    };
    match rng.below(if text { 6 } else { 4 }) {
        0 => {
            for _ in 0..1 + rng.below(8) {
                let i = pick(rng, v.len());
                v[i] ^= 1 << rng.below(8);
            }
        }
        1 => {
            let n = pick(rng, v.len());
            v.truncate(n);
        }
        2 => {
            for _ in 0..1 + rng.below(16) {
                let i = pick(rng, v.len());
                v[i] = rng.next() as u8;
            }
        }
        3 => {
            let i = pick(rng, v.len());
            let n = 1 + rng.below(64);
            let end = (i + n).min(v.len());
            v.drain(i..end);
        }
        4 => {
            // replace one character by a character that matters to the parsers
            let chars = b"\t\n\r-.e+ aN0";
            let i = pick(rng, v.len());
            v[i] = chars[rng.below(chars.len())];
        }
        _ => {
            // duplicate a slice (repeated lines, rows out of order)
            let i = pick(rng, v.len());
            let n = 1 + rng.below(200);
            let end = (i + n).min(v.len());
            let s: Vec<u8> = v[i..end].to_vec();
            let j = rng.below(v.len());
            v.splice(j..j, s);
        }
    }
    v
}

fn check_err(e: &MocapError, path: &Path, what: &str) {
    assert_eq!(e.file, path, "{what}: error names another file: {e}");
    assert_ne!(
        e.location,
        Location::None,
        "{what}: error without a location: {e}"
    );
    assert!(!e.message.is_empty());
}

#[test]
fn mutated_c3d_files_never_panic() {
    let names = [
        "c3d/c3dorg_sample10_TYPE-4.c3d",
        "c3d/c3dorg_sample01_Eb015si.c3d",
        "c3d/c3dorg_sample01_Eb015vr.c3d",
        "c3d/c3dorg_sample26_Qualisys_Capture0002.c3d",
        "jump/vertical_jump_sample_jump2.c3d",
    ];
    let mut rng = Rng(0x5eed_c3d0);
    let (mut ok, mut err) = (0, 0);
    for name in names {
        let Some(p) = data(name) else { continue };
        let orig = std::fs::read(&p).unwrap();
        let fake = PathBuf::from(format!(
            "mutated/{}",
            p.file_name().unwrap().to_string_lossy()
        ));
        for case in 0..400 {
            let m = mutate(&orig, &mut rng, 4096, false);
            let what = format!("{name} case {case}");
            match c3d::parse(&fake, &m) {
                Ok(c) => {
                    ok += 1;
                    // derived products must not panic either
                    let _ = c.to_marker_set().map_err(|e| check_err(&e, &fake, &what));
                    let _ = c.analog_storage();
                    if let Ok(pfs) = c.force_platforms().map_err(|e| check_err(&e, &fake, &what)) {
                        for pf in pfs {
                            let _ = pf.data_at_frames(&c, &PlatformOptions::default());
                        }
                    }
                }
                Err(e) => {
                    err += 1;
                    check_err(&e, &fake, &what);
                }
            }
        }
    }
    println!("c3d mutations: {ok} read, {err} refused");
}

#[test]
fn mutated_text_files_never_panic() {
    let names = [
        ("winter-gait/walk.trc", true),
        (
            "opensim-gait10dof18musc/ExperimentalData/subject01_walk.trc",
            true,
        ),
        ("winter-gait/walk_grf.mot", false),
        (
            "opensim-gait10dof18musc/reference/IK/subject01_walk_IK.mot",
            false,
        ),
        (
            "opensim-gait10dof18musc/ExperimentalData/subject01_walk_grf.mot",
            false,
        ),
    ];
    let mut rng = Rng(0x5eed_7e47);
    let (mut ok, mut err) = (0, 0);
    for (name, is_trc) in names {
        let Some(p) = data(name) else { continue };
        let full = std::fs::read(&p).unwrap();
        // keep the cases fast: header plus the first rows
        let orig: Vec<u8> = full[..full.len().min(40_000)].to_vec();
        let orig = match orig.iter().rposition(|&b| b == b'\n') {
            Some(i) => orig[..=i].to_vec(),
            None => orig,
        };
        let fake = PathBuf::from(format!(
            "mutated/{}",
            p.file_name().unwrap().to_string_lossy()
        ));
        for case in 0..400 {
            let m = mutate(&orig, &mut rng, 600, true);
            let text = String::from_utf8_lossy(&m);
            let what = format!("{name} case {case}");
            let r = if is_trc {
                trc::parse(&fake, &text).map(|_| ())
            } else {
                sto::parse(&fake, &text).map(|_| ())
            };
            match r {
                Ok(()) => ok += 1,
                Err(e) => {
                    err += 1;
                    check_err(&e, &fake, &what);
                }
            }
        }
    }
    println!("text mutations: {ok} read, {err} refused");
    assert!(err > 0);
}
