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

use myodyn_lab::feet::{assign_plates, FeetOptions, FeetResult};
use myodyn_lab::frame::{resolve_lab_frame, FrameOptions, LabFrame};
use myodyn_lab::plates::{plates_from_c3d, Plate};
use myodyn_lab::presets::{best_preset, Preset, Side};
use myodyn_mocap::c3d::platform::PlatformOptions;
use myodyn_mocap::c3d::C3d;
use myodyn_mocap::MarkerSet;

pub struct Trial {
    pub c3d: C3d,
    pub markers: MarkerSet,
    pub plates: Vec<Plate>,
    pub preset: &'static Preset,
}

pub fn load(rel: &str) -> Option<Trial> {
    let p = data(rel)?;
    let c3d = myodyn_mocap::c3d::read(&p).expect("read c3d");
    let markers = c3d.to_marker_set().expect("markers");
    let plates = plates_from_c3d(&c3d, &PlatformOptions::default()).expect("plates");
    let preset = best_preset(&markers.labels).expect("a preset fits");
    Some(Trial { c3d, markers, plates, preset })
}

impl Trial {
    pub fn frame(&self, opts: &FrameOptions) -> LabFrame {
        resolve_lab_frame(&self.markers, &self.plates, Some(self.preset), opts).expect("lab frame")
    }

    pub fn feet(&self, frame: &LabFrame) -> FeetResult {
        assign_plates(
            &self.markers,
            &self.plates,
            frame,
            &self.preset.foot_markers(Side::Left, &self.markers.labels),
            &self.preset.foot_markers(Side::Right, &self.markers.labels),
            &self.c3d.events,
            &FeetOptions::default(),
        )
        .expect("feet")
    }

    /// A copy of markers and plates rotated by `q` (row-major, v' = q v) about the lab origin:
    /// the same trial recorded in a lab whose axes are turned.
    pub fn rotated(&self, q: [[f64; 3]; 3]) -> Trial {
        let rot = |v: [f64; 3]| -> [f64; 3] {
            std::array::from_fn(|i| q[i][0] * v[0] + q[i][1] * v[1] + q[i][2] * v[2])
        };
        let mut markers = self.markers.clone();
        for tr in &mut markers.positions {
            for p in tr.iter_mut() {
                *p = rot(*p);
            }
        }
        let mut plates = self.plates.clone();
        for p in &mut plates {
            for c in &mut p.corners {
                *c = rot(*c);
            }
            let d = &mut p.data;
            for s in [&mut d.force, &mut d.moment, &mut d.moment_origin, &mut d.cop, &mut d.free_moment] {
                for v in s.iter_mut() {
                    *v = rot(*v);
                }
            }
        }
        Trial { c3d: self.c3d.clone(), markers, plates, preset: self.preset }
    }
}

pub fn rot_z(deg: f64) -> [[f64; 3]; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// Z-up lab → Y-up lab (x stays, old +z becomes +y, old +y becomes −z).
pub const Z_TO_Y_UP: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]];

pub fn mat_mul(a: [[f64; 3]; 3], b: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

pub fn transpose(a: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

pub fn max_abs_diff(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| (0..3).map(move |d| (x[d], y[d])))
        .filter(|(x, y)| !(x.is_nan() && y.is_nan()))
        .map(|(x, y)| if x.is_nan() || y.is_nan() { f64::INFINITY } else { (x - y).abs() })
        .fold(0.0, f64::max)
}

pub fn assert_mat_close(a: [[f64; 3]; 3], b: [[f64; 3]; 3], tol: f64, what: &str) {
    for (ra, rb) in a.iter().zip(&b) {
        for (x, y) in ra.iter().zip(rb) {
            assert!((x - y).abs() < tol, "{what}: {a:?} vs {b:?}");
        }
    }
}
