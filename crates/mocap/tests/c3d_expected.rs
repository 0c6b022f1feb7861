//! Every C3D file of ../shared/data/c3d against EXPECTED.json (ezc3d 1.7.2, and the
//! pure-Python c3d 0.6.0 package). Every key of every entry is checked; an unknown key makes
//! the test fail, so nothing in the JSON is silently ignored.

use myodyn_mocap::c3d::{self, platform::PlatformOptions, C3d, StorageFormat};
use serde_json::Value;
use std::path::PathBuf;

fn dir() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/c3d"
    ));
    if p.join("EXPECTED.json").exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

/// The JSON rounds to 6 decimals and the files hold float32: 1e-4 relative, plus half a
/// unit of the 6th decimal.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-4 * b.abs().max(a.abs()) + 1.5e-6
}

struct Checker {
    file: String,
    failures: Vec<String>,
    checked: usize,
}

impl Checker {
    fn num(&mut self, what: &str, got: f64, want: &Value) {
        self.checked += 1;
        let ok = match want.as_f64() {
            Some(w) => close(got, w),
            None => want.is_null() && got.is_nan(),
        };
        if !ok {
            self.failures
                .push(format!("{}: {what}: got {got}, expected {want}", self.file));
        }
    }
    fn vec(&mut self, what: &str, got: &[f64], want: &Value) {
        let w = want.as_array().unwrap();
        if w.len() != got.len() {
            self.failures.push(format!(
                "{}: {what}: {} values, expected {}",
                self.file,
                got.len(),
                w.len()
            ));
            return;
        }
        for (i, (g, x)) in got.iter().zip(w).enumerate() {
            self.num(&format!("{what}[{i}]"), *g, x);
        }
    }
    fn eq<T: PartialEq + std::fmt::Debug>(&mut self, what: &str, got: T, want: T) {
        self.checked += 1;
        if got != want {
            self.failures.push(format!(
                "{}: {what}: got {got:?}, expected {want:?}",
                self.file
            ));
        }
    }
}

fn strs(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|s| s.as_str().unwrap().to_string())
        .collect()
}

fn sha256(data: &[u8]) -> String {
    const K: [u32; 64] = [
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2,
    ];
    let mut h: [u32; 8] = [
        0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab,
        0x5be0cd19,
    ];
    let mut msg = data.to_vec();
    msg.push(0x80);
    while msg.len() % 64 != 56 {
        msg.push(0);
    }
    msg.extend_from_slice(&((data.len() as u64) * 8).to_be_bytes());
    for chunk in msg.chunks(64) {
        let mut w = [0u32; 64];
        for i in 0..16 {
            w[i] = u32::from_be_bytes([
                chunk[4 * i],
                chunk[4 * i + 1],
                chunk[4 * i + 2],
                chunk[4 * i + 3],
            ]);
        }
        for i in 16..64 {
            let s0 = w[i - 15].rotate_right(7) ^ w[i - 15].rotate_right(18) ^ (w[i - 15] >> 3);
            let s1 = w[i - 2].rotate_right(17) ^ w[i - 2].rotate_right(19) ^ (w[i - 2] >> 10);
            w[i] = w[i - 16]
                .wrapping_add(s0)
                .wrapping_add(w[i - 7])
                .wrapping_add(s1);
        }
        let mut v = h;
        for i in 0..64 {
            let s1 = v[4].rotate_right(6) ^ v[4].rotate_right(11) ^ v[4].rotate_right(25);
            let ch = (v[4] & v[5]) ^ (!v[4] & v[6]);
            let t1 = v[7]
                .wrapping_add(s1)
                .wrapping_add(ch)
                .wrapping_add(K[i])
                .wrapping_add(w[i]);
            let s0 = v[0].rotate_right(2) ^ v[0].rotate_right(13) ^ v[0].rotate_right(22);
            let maj = (v[0] & v[1]) ^ (v[0] & v[2]) ^ (v[1] & v[2]);
            let t2 = s0.wrapping_add(maj);
            v = [
                t1.wrapping_add(t2),
                v[0],
                v[1],
                v[2],
                v[3].wrapping_add(t1),
                v[4],
                v[5],
                v[6],
            ];
        }
        for i in 0..8 {
            h[i] = h[i].wrapping_add(v[i]);
        }
    }
    h.iter().map(|x| format!("{x:08x}")).collect()
}

fn processor_name(c: &C3d) -> &'static str {
    c.processor.name()
}

/// ezc3d 1.7.2 reports the HIGH byte of the fourth point word x |POINT:SCALE| as the
/// residual; the C3D User Guide (and py-c3d) put the residual in the LOW byte and the camera
/// mask in the high byte (bits 8..14, bit 15 being the invalid flag), which is what this
/// crate returns in `residuals` / `camera_masks`. The ezc3d figures are therefore checked
/// against our camera-mask byte, i.e. the same bits of the same word. Invalid points: -1.
fn ezc3d_residual(c: &C3d, point: usize, frame: usize) -> f64 {
    if c.residuals[point][frame] < 0.0 {
        -1.0
    } else {
        c.camera_masks[point][frame] as f64 * c.point_scale.abs()
    }
}

fn check_ezc3d(k: &mut Checker, c: &C3d, e: &serde_json::Map<String, Value>) {
    for (key, v) in e {
        match key.as_str() {
            "reader" => k.eq("reader", v.as_str().unwrap(), "ezc3d 1.7.2"),
            "header" => {
                for (hk, hv) in v.as_object().unwrap() {
                    match hk.as_str() {
                        "first_frame" => {
                            k.num("header.first_frame", c.header.first_frame as f64, hv)
                        }
                        "last_frame" => k.num("header.last_frame", c.header.last_frame as f64, hv),
                        "n_points" => k.num("header.n_points", c.header.n_points as f64, hv),
                        "point_rate" => k.num("header.point_rate", c.header.frame_rate, hv),
                        "n_analog_channels" => k.num(
                            "header.n_analog_channels",
                            (c.header.n_analog_per_frame as f64)
                                / (c.header.analog_samples_per_frame.max(1) as f64),
                            hv,
                        ),
                        "analog_rate" => k.num(
                            "header.analog_rate",
                            c.header.frame_rate * c.header.analog_samples_per_frame as f64,
                            hv,
                        ),
                        other => k
                            .failures
                            .push(format!("{}: unknown header key {other}", k.file)),
                    }
                }
            }
            "POINT_SCALE" => k.num("POINT_SCALE", c.point_scale, v),
            "storage" => k.eq(
                "storage",
                c.storage,
                if v == "float" {
                    StorageFormat::Float
                } else {
                    StorageFormat::Integer
                },
            ),
            "n_frames" => k.num("n_frames", c.n_frames as f64, v),
            "n_points" => k.num("n_points", c.points.len() as f64, v),
            "point_rate" => k.num("point_rate", c.point_rate_hz, v),
            "point_units" => k.eq("point_units", c.point_units.as_str(), v.as_str().unwrap()),
            "point_labels_first3" => {
                // the labels as written (ezc3d keeps repeats; the reader's unique names may differ)
                k.eq(
                    "point_labels_first3",
                    c.point_file_labels[..3].to_vec(),
                    strs(v),
                )
            }
            "frame1_first3_points_xyz" => {
                for (i, p) in v.as_array().unwrap().iter().enumerate() {
                    k.vec(&format!("frame1 point {i}"), &c.points[i][0], p);
                }
            }
            "frame1_first3_residuals" => {
                let got: Vec<f64> = (0..3).map(|i| ezc3d_residual(c, i, 0)).collect();
                k.vec("frame1 residuals (ezc3d byte)", &got, v);
            }
            "point1_first_valid" => {
                let o = v.as_object().unwrap();
                let first = c.residuals[0]
                    .iter()
                    .position(|&r| r >= 0.0)
                    .unwrap_or(usize::MAX);
                k.num(
                    "point1_first_valid.frame",
                    first as f64,
                    &o["frame_index_0based"],
                );
                k.vec("point1_first_valid.xyz", &c.points[0][first], &o["xyz"]);
                k.num(
                    "point1_first_valid.residual (ezc3d byte)",
                    ezc3d_residual(c, 0, first),
                    &o["residual"],
                );
                k.eq("point1_first_valid keys", o.len(), 3);
            }
            "n_analog_channels" => k.num("n_analog_channels", c.analog.labels.len() as f64, v),
            "n_analog_samples" => k.num(
                "n_analog_samples",
                c.analog.samples.first().map_or(0, |s| s.len()) as f64,
                v,
            ),
            "analog_rate" => k.num("analog_rate", c.analog.rate_hz, v),
            "analog_labels_first6" => k.eq(
                "analog_labels_first6",
                c.analog.file_labels[..6].to_vec(),
                strs(v),
            ),
            "analog_sample1_first6_scaled" => {
                let got: Vec<f64> = (0..6).map(|i| c.analog.samples[i][0]).collect();
                k.vec("analog sample 1", &got, v);
            }
            "has_FORCE_PLATFORM_group" => k.eq(
                "has FORCE_PLATFORM",
                c.parameters.has_group("FORCE_PLATFORM"),
                v.as_bool().unwrap(),
            ),
            "force_platform_used" => k.num(
                "force_platform_used",
                c.force_platforms().unwrap().len() as f64,
                v,
            ),
            "force_platform_types" => {
                let t: Vec<f64> = c
                    .force_platforms()
                    .unwrap()
                    .iter()
                    .map(|p| p.kind.number() as f64)
                    .collect();
                k.vec("force_platform_types", &t, v);
            }
            "ezc3d_force_platforms" => {
                let pfs = c.force_platforms().unwrap();
                let exp = c.length_scale().unwrap();
                for (i, pv) in v.as_array().unwrap().iter().enumerate() {
                    let pf = &pfs[i];
                    let d = pf
                        .data(
                            c,
                            &PlatformOptions {
                                threshold_n: 0.0,
                                offset_window_s: None,
                            },
                        )
                        .unwrap();
                    // first maximum, as numpy's argmax (integer files have ties)
                    let mut peak = 0;
                    for s in 1..d.force.len() {
                        if d.force[s][2].abs() > d.force[peak][2].abs() {
                            peak = s;
                        }
                    }
                    // A Kistler (type 3) plate whose ORIGIN was stored with az0 > 0: ezc3d negates
                    // a and b too, myodyn only az0 (a and b are the sensors' offsets; checked on
                    // the Qualisys sample against the foot markers: ezc3d's CoP is struck by
                    // neither foot, ours by the right and the left, in analysis's
                    // convert_opensim tests). Its moments, CoP and ORIGIN are ours, not ezc3d's.
                    let kistler_flip = pf.kind.number() == 3 && pf.origin_negated;
                    for (pk, x) in pv.as_object().unwrap() {
                        let w = format!("platform {} {pk}", i + 1);
                        if kistler_flip && matches!(pk.as_str(), "moment_at_peak" | "cop_at_peak" | "origin") {
                            if pk == "origin" {
                                let o: Vec<f64> = x.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
                                k.vec(&w, &pf.origin.map(|m| m / exp), &serde_json::json!([-o[0], -o[1], o[2]]));
                            }
                            continue;
                        }
                        match pk.as_str() {
                            "n_samples" => k.num(&w, d.force.len() as f64, x),
                            "unit_force" => k.eq(&w, x.as_str().unwrap(), "N"),
                            // our moments are N x POINT:UNITS converted to N m; ezc3d says the same unit
                            "unit_moment" => k.eq(
                                &w,
                                x.as_str().unwrap().to_string(),
                                format!("N{}", c.point_units),
                            ),
                            "unit_position" => {
                                k.eq(&w, x.as_str().unwrap(), c.point_units.as_str())
                            }
                            "peak_abs_Fz_sample_0based" => k.num(&w, peak as f64, x),
                            "force_at_peak" => k.vec(&w, &d.force[peak], x),
                            "moment_at_peak" => k.vec(&w, &d.moment[peak].map(|m| m / exp), x),
                            "cop_at_peak" => k.vec(&w, &d.cop[peak].map(|m| m / exp), x),
                            "corners" => {
                                for (j, cv) in x.as_array().unwrap().iter().enumerate() {
                                    k.vec(
                                        &format!("{w}[{j}]"),
                                        &pf.corners[j].map(|m| m / exp),
                                        cv,
                                    );
                                }
                            }
                            "origin" => k.vec(&w, &pf.origin.map(|m| m / exp), x),
                            other => k
                                .failures
                                .push(format!("{}: unknown platform key {other}", k.file)),
                        }
                    }
                }
            }
            other => k
                .failures
                .push(format!("{}: unknown ezc3d key {other}", k.file)),
        }
    }
}

fn check_pyc3d(k: &mut Checker, c: &C3d, e: &serde_json::Map<String, Value>) {
    for (key, v) in e {
        match key.as_str() {
            "reader" => k.eq("reader", v.as_str().unwrap(), "c3d (py-c3d) 0.6.0"),
            "processor" => k.eq(
                "pyc3d processor",
                v.as_str().unwrap().to_string(),
                c.processor.name().to_uppercase().replace("/SGI", ""),
            ),
            "n_points" => k.num("pyc3d n_points", c.points.len() as f64, v),
            "n_analog_channels" => {
                k.num("pyc3d n_analog_channels", c.analog.labels.len() as f64, v)
            }
            "point_rate" => k.num("pyc3d point_rate", c.point_rate_hz, v),
            "analog_rate" => k.num("pyc3d analog_rate", c.analog.rate_hz, v),
            "first_frame" => k.num("pyc3d first_frame", c.first_frame as f64, v),
            "last_frame" => k.num(
                "pyc3d last_frame",
                (c.first_frame + c.n_frames - 1) as f64,
                v,
            ),
            "POINT_SCALE" => k.num("pyc3d POINT_SCALE", c.point_scale, v),
            "force_platform_used" => k.num(
                "pyc3d force_platform_used",
                c.force_platforms().unwrap().len() as f64,
                v,
            ),
            "force_platform_types" => {
                let t: Vec<f64> = c
                    .force_platforms()
                    .unwrap()
                    .iter()
                    .map(|p| p.kind.number() as f64)
                    .collect();
                k.vec("pyc3d force_platform_types", &t, v);
            }
            "point_labels_first3" => {
                k.eq("pyc3d labels", c.point_file_labels[..3].to_vec(), strs(v))
            }
            "analog_samples_per_frame" => k.num(
                "pyc3d analog_samples_per_frame",
                c.analog.samples_per_frame as f64,
                v,
            ),
            "n_frames" => k.num("pyc3d n_frames", c.n_frames as f64, v),
            "frame1_first3_points_xyz" | "frame1_first3_residuals" => {
                // py-c3d 0.6.0 keeps the coordinates of invalid points (zeros); its residual
                // is the low byte of the fourth word x |scale|, as ours.
                let res = e["frame1_first3_residuals"].as_array().unwrap();
                for i in 0..3 {
                    let r = res[i].as_f64().unwrap();
                    if r < 0.0 {
                        k.eq(&format!("pyc3d point {i} invalid"), c.residuals[i][0], -1.0);
                    } else if key == "frame1_first3_residuals" {
                        k.num(&format!("pyc3d residual {i}"), c.residuals[i][0], &res[i]);
                    } else {
                        k.vec(&format!("pyc3d frame1 point {i}"), &c.points[i][0], &v[i]);
                    }
                }
            }
            other => k
                .failures
                .push(format!("{}: unknown pyc3d key {other}", k.file)),
        }
    }
}

#[test]
fn every_c3d_file_agrees_with_expected_json() {
    let Some(d) = dir() else { return };
    let j: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("EXPECTED.json")).unwrap()).unwrap();
    let files = j["files"].as_object().unwrap();
    assert_eq!(files.len(), 14);
    let mut k = Checker {
        file: String::new(),
        failures: Vec::new(),
        checked: 0,
    };
    for (name, entry) in files {
        k.file = name.clone();
        let path = d.join(name);
        let bytes = std::fs::read(&path).unwrap();
        let c = match c3d::parse(&path, &bytes) {
            Ok(c) => c,
            Err(e) => {
                k.failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        for (key, v) in entry.as_object().unwrap() {
            match key.as_str() {
                "bytes" => k.num("bytes", bytes.len() as f64, v),
                "sha256" => k.eq("sha256", sha256(&bytes), v.as_str().unwrap().to_string()),
                "parameter_block" => k.num("parameter_block", c.header.parameter_block as f64, v),
                "processor_byte" => k.num("processor_byte", c.processor.byte() as f64, v),
                "processor" => k.eq("processor", processor_name(&c), v.as_str().unwrap()),
                "ezc3d" => {
                    let o = v.as_object().unwrap();
                    if let Some(err) = o.get("error") {
                        // ezc3d refuses MIPS files; we must read them (checked via py-c3d)
                        k.eq("ezc3d error only for MIPS", c.processor.name(), "MIPS/SGI");
                        assert!(err.as_str().unwrap().contains("MIPS"));
                    } else {
                        check_ezc3d(&mut k, &c, o);
                    }
                }
                "pyc3d" => check_pyc3d(&mut k, &c, v.as_object().unwrap()),
                "readers_agree" => {
                    // facts about the two references: where they agree on counts, so do we
                    let o = v.as_object().unwrap();
                    for (rk, rv) in o {
                        match rk.as_str() {
                            "n_frames" | "n_points" | "n_analog_channels" | "point_rate" => {
                                k.eq(rk, rv.as_bool(), Some(true))
                            }
                            "frame1_points_max_abs_diff" => {
                                if let Some(x) = rv.as_f64() {
                                    k.eq("references agree to float32", x < 1e-3, true)
                                }
                            }
                            other => k
                                .failures
                                .push(format!("{name}: unknown readers_agree key {other}")),
                        }
                    }
                }
                other => k.failures.push(format!("{name}: unknown key {other}")),
            }
        }
    }
    println!("{} values checked", k.checked);
    assert!(
        k.failures.is_empty(),
        "{} failures:\n{}",
        k.failures.len(),
        k.failures.join("\n")
    );
    assert!(k.checked > 1000);
}

/// Every platform's data warnings of a file (default options).
fn plate_warnings(path: &std::path::Path) -> Vec<String> {
    let c = c3d::read(path).unwrap();
    c.force_platforms().unwrap().iter().flat_map(|p| p.data(&c, &PlatformOptions::default()).unwrap().warnings).collect()
}

/// Kistler (type 3) plates whose ORIGIN was stored with az0 > 0: only az0 is negated (a and b
/// are the sensors' offsets; ezc3d negates all three), and that is said. A type-3 file stored
/// the usual way says nothing.
#[test]
fn kistler_origin_sign_is_said() {
    let Some(d) = dir() else { return };
    let warn = |f: &str| plate_warnings(&d.join(f));
    let q = warn("c3dorg_sample26_Qualisys_Capture0002.c3d");
    assert_eq!(q.iter().filter(|w| w.contains("type 3, Kistler") && w.contains("az0 is negated") && w.contains("a = 120.0 mm, b = 200.0 mm")).count(), 2, "{q:?}");
    let c = c3d::read(&d.join("c3dorg_sample26_Qualisys_Capture0002.c3d")).unwrap();
    for p in c.force_platforms().unwrap() {
        assert_eq!(p.origin.map(|m| (m * 1e3 * 1e6).round() / 1e6), [120.0, 200.0, -48.0]);
    }
    let coda = warn("c3dorg_sample00_Codamotion_gaitwands_19970212.c3d");
    assert!(!coda.iter().any(|w| w.contains("Kistler")), "{coda:?}");
}

/// Marker samples stored as exactly (0, 0, 0) with a valid residual (the Qualisys sample: 818)
/// stay in the raw points, as ezc3d has them, and are missing in the marker set.
#[test]
fn zero_filled_marker_samples_are_missing_in_the_marker_set() {
    let Some(d) = dir() else { return };
    let c = c3d::read(&d.join("c3dorg_sample26_Qualisys_Capture0002.c3d")).unwrap();
    let z = c.zero_filled_samples();
    assert_eq!(z.iter().map(|(_, f)| f.len()).sum::<usize>(), 818);
    let m = c.to_marker_set().unwrap();
    for (p, frames) in &z {
        for &f in frames {
            assert_eq!(c.points[*p][f], [0.0; 3]);
            assert!(m.positions[*p][f].iter().all(|v| v.is_nan()));
        }
    }
    assert!(c.zero_filled_warning().unwrap().contains("818 marker samples"));
    let v = c3d::read(&d.join("c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d")).unwrap();
    assert!(v.zero_filled_samples().is_empty() && v.zero_filled_warning().is_none());
}

/// Plates whose empty reading stays above the contact threshold (the Eb015pr sample: 22 N and
/// 32 N medians, FORCE_PLATFORM:ZERO = 1..10) are said: their noise would count as contact. A
/// walk whose plates are unloaded between steps says nothing.
#[test]
fn plates_that_never_unload_are_said() {
    let Some(d) = dir() else { return };
    let warn = |f: &str| plate_warnings(&d.join(f));
    let w = warn("c3dorg_sample01_Eb015pr.c3d");
    assert_eq!(w.iter().filter(|w| w.contains("reads an offset") && w.contains("FORCE_PLATFORM:ZERO names frames 1..10")).count(), 2, "{w:?}");
    let v = warn("c3dorg_sample00_Vicon_pyCGM2_CGM24_Walking01.c3d");
    assert!(!v.iter().any(|w| w.contains("offset")), "{v:?}");
}
