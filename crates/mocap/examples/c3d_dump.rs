//! Dumps what the C3D reader reads from a file as one JSON document on stdout, for peer
//! comparisons (bench/c3d/compare_ezc3d.py): frame count, rates, labels (unique names and as
//! written), points in the file's units (`null` for missing), analog samples, every force
//! platform's force, moment about the surface centre, CoP and free moment at the analog rate
//! (file units: N, N·unit, unit, as ezc3d gives them), and the reader's warnings.
//!
//! `cargo run --release -p myodyn-mocap --example c3d_dump -- FILE.c3d [--no-data]`
//! On a read error it prints `{"error": "..."}` and exits 1.

use myodyn_mocap::c3d::{self, platform::PlatformOptions};
use serde_json::{json, Value};

fn num(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn v3(v: &[[f64; 3]], k: f64) -> Value {
    Value::Array(
        v.iter()
            .map(|p| json!([num(p[0] * k), num(p[1] * k), num(p[2] * k)]))
            .collect(),
    )
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!("usage: c3d_dump FILE.c3d [--no-data]");
        std::process::exit(2);
    };
    let with_data = !args.iter().any(|a| a == "--no-data");
    let c = match c3d::read(std::path::Path::new(path)) {
        Ok(c) => c,
        Err(e) => {
            println!("{}", json!({"error": e.to_string()}));
            std::process::exit(1);
        }
    };
    let mut plates = Vec::new();
    let plate_err = match c.force_platforms() {
        Ok(pfs) => {
            // back to the file's units (ezc3d reports positions in POINT:UNITS)
            let k = 1.0 / c.length_scale().unwrap_or(1.0);
            for pf in &pfs {
                match pf.data(
                    &c,
                    &PlatformOptions {
                        threshold_n: 0.0,
                        offset_window_s: None,
                    },
                ) {
                    Ok(d) => plates.push(json!({
                        "type": pf.kind.number(),
                        "force": if with_data { v3(&d.force, 1.0) } else { Value::Null },
                        "moment": if with_data { v3(&d.moment, k) } else { Value::Null },
                        "cop": if with_data { v3(&d.cop, k) } else { Value::Null },
                        "free_moment": if with_data { v3(&d.free_moment, k) } else { Value::Null },
                        "warnings": d.warnings,
                    })),
                    Err(e) => plates.push(json!({"error": e.to_string()})),
                }
            }
            Value::Null
        }
        Err(e) => json!(e.to_string()),
    };
    let points: Value = if with_data {
        Value::Array(c.points.iter().map(|p| v3(p, 1.0)).collect())
    } else {
        Value::Null
    };
    let analogs: Value = if with_data {
        Value::Array(
            c.analog
                .samples
                .iter()
                .map(|ch| Value::Array(ch.iter().map(|&x| num(x)).collect()))
                .collect(),
        )
    } else {
        Value::Null
    };
    let out = json!({
        "file": path,
        "first_frame": c.first_frame,
        "n_frames": c.n_frames,
        "point_rate_hz": c.point_rate_hz,
        "point_units": c.point_units,
        "point_labels": c.point_labels,
        "point_file_labels": c.point_file_labels,
        "analog_rate_hz": c.analog.rate_hz,
        "samples_per_frame": c.analog.samples_per_frame,
        "analog_labels": c.analog.labels,
        "points": points,
        "analogs": analogs,
        "platforms": plates,
        "platform_error": plate_err,
        "warnings": c.warnings,
    });
    println!("{out}");
}
