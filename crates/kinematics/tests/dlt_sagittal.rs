//! DLT with synthetic pinhole cameras, and the sagittal projection.

use myodyn_kinematics::*;
use nalgebra::{Matrix3, Rotation3, Vector3};

/// Pinhole camera: focal length f (pixels), principal point (cx, cy), pose R (world → camera), centre C.
struct Pinhole {
    f: f64,
    c: [f64; 2],
    r: Matrix3<f64>,
    centre: Vector3<f64>,
}
impl Pinhole {
    fn look_at(centre: [f64; 3], target: [f64; 3], f: f64) -> Self {
        let c = Vector3::from(centre);
        let z = (Vector3::from(target) - c).normalize();
        let x = z.cross(&Vector3::z()).normalize();
        let y = z.cross(&x);
        Self {
            f,
            c: [640.0, 480.0],
            r: Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]),
            centre: c,
        }
    }
    fn project(&self, p: [f64; 3]) -> [f64; 2] {
        let q = self.r * (Vector3::from(p) - self.centre);
        [
            self.c[0] + self.f * q[0] / q[2],
            self.c[1] + self.f * q[1] / q[2],
        ]
    }
}

fn control_volume() -> Vec<[f64; 3]> {
    let mut v = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..2 {
                v.push([
                    i as f64 * 0.5 + 0.03 * j as f64,
                    j as f64 * 0.4,
                    k as f64 * 0.8 + 0.05 * i as f64,
                ]);
            }
        }
    }
    v
}

#[test]
fn dlt3_calibrates_and_reconstructs_exactly_without_noise() {
    let cams = [
        Pinhole::look_at([3.0, -4.0, 1.5], [0.5, 0.4, 0.4], 1200.0),
        Pinhole::look_at([-3.0, -3.5, 2.0], [0.5, 0.4, 0.4], 900.0),
        Pinhole::look_at([0.5, 5.0, 1.0], [0.5, 0.4, 0.4], 1500.0),
    ];
    let world = control_volume();
    let dlts: Vec<Dlt3> = cams
        .iter()
        .map(|c| {
            let img: Vec<[f64; 2]> = world.iter().map(|p| c.project(*p)).collect();
            Dlt3::calibrate(&world, &img).unwrap()
        })
        .collect();
    for d in &dlts {
        assert!(
            d.rms_residual < 1e-8,
            "calibration residual {} px",
            d.rms_residual
        );
    }
    let mut worst: f64 = 0.0;
    for p in [
        [0.3, 0.2, 0.5],
        [1.1, 0.7, 0.1],
        [0.0, 0.0, 0.0],
        [0.9, -0.1, 1.2],
    ] {
        let obs: Vec<Option<[f64; 2]>> = cams.iter().map(|c| Some(c.project(p))).collect();
        let r = reconstruct(&dlts, &obs).unwrap();
        assert_eq!(r.cameras, 3);
        assert!(r.rms_residual < 1e-7);
        // two cameras suffice
        let r2 = reconstruct(&dlts, &[obs[0], None, obs[2]]).unwrap();
        for d in 0..3 {
            worst = worst
                .max((r.point[d] - p[d]).abs())
                .max((r2.point[d] - p[d]).abs());
        }
    }
    eprintln!("DLT reconstruction worst error {worst:e} m");
    assert!(worst < 1e-9, "{worst:e} m");
    // noise shows up in the residual
    let p = [0.4, 0.3, 0.6];
    let mut obs: Vec<Option<[f64; 2]>> = cams.iter().map(|c| Some(c.project(p))).collect();
    obs[1] = obs[1].map(|uv| [uv[0] + 2.0, uv[1]]);
    assert!(reconstruct(&dlts, &obs).unwrap().rms_residual > 0.1);
}

#[test]
fn dlt_errors() {
    let c = Pinhole::look_at([3.0, -4.0, 1.5], [0.5, 0.4, 0.4], 1200.0);
    let world = control_volume();
    let img: Vec<[f64; 2]> = world.iter().map(|p| c.project(*p)).collect();
    assert!(matches!(
        Dlt3::calibrate(&world[..5], &img[..5]),
        Err(KinError::TooFew {
            min: 6,
            found: 5,
            ..
        })
    ));
    assert!(matches!(
        Dlt3::calibrate(&world, &img[..7]),
        Err(KinError::Shape(_))
    ));
    let flat: Vec<[f64; 3]> = world.iter().map(|p| [p[0], p[1], 0.3]).collect();
    let flat_img: Vec<[f64; 2]> = flat.iter().map(|p| c.project(*p)).collect();
    let e = Dlt3::calibrate(&flat, &flat_img).unwrap_err();
    assert!(
        matches!(e, KinError::Degenerate(ref s) if s.contains("coplanar")),
        "{e}"
    );
    let d = Dlt3::calibrate(&world, &img).unwrap();
    assert!(matches!(
        reconstruct(&[d, d], &[Some([1.0, 2.0]), None]),
        Err(KinError::TooFew {
            min: 2,
            found: 1,
            ..
        })
    ));
    // the same camera twice cannot triangulate
    assert!(matches!(
        reconstruct(&[d, d], &[Some([600.0, 400.0]), Some([600.0, 400.0])]),
        Err(KinError::Degenerate(_))
    ));
    // planar DLT: too few / collinear
    let plane = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]];
    let pimg: Vec<[f64; 2]> = plane.iter().map(|p| c.project([p[0], p[1], 0.0])).collect();
    assert!(matches!(
        Dlt2::calibrate(&plane, &pimg),
        Err(KinError::Degenerate(_))
    ));
    assert!(matches!(
        Dlt2::calibrate(&plane[..3], &pimg[..3]),
        Err(KinError::TooFew { min: 4, .. })
    ));
}

#[test]
fn planar_dlt_round_trip() {
    let c = Pinhole::look_at([0.8, -3.0, 1.0], [0.8, 0.5, 0.0], 1000.0);
    let plane: Vec<[f64; 2]> = vec![
        [0.0, 0.0],
        [1.5, 0.0],
        [1.5, 1.0],
        [0.0, 1.0],
        [0.7, 0.4],
        [0.2, 0.8],
    ];
    let img: Vec<[f64; 2]> = plane.iter().map(|p| c.project([p[0], p[1], 0.0])).collect();
    let d = Dlt2::calibrate(&plane, &img).unwrap();
    assert!(d.rms_residual < 1e-8);
    for q in [[0.3, 0.3], [1.2, 0.9], [0.75, 0.05]] {
        let uv = c.project([q[0], q[1], 0.0]);
        let back = d.reconstruct(uv).unwrap();
        assert!(
            (back[0] - q[0]).abs() < 1e-9 && (back[1] - q[1]).abs() < 1e-9,
            "{back:?} vs {q:?}"
        );
        let uv2 = d.project(q);
        assert!((uv2[0] - uv[0]).abs() < 1e-7 && (uv2[1] - uv[1]).abs() < 1e-7);
    }
}

#[test]
fn sagittal_projection_finds_progression_direction() {
    // walking along direction 30° in the lab XY plane (Z up), with lateral sway
    let dir = Vector3::new(30f64.to_radians().cos(), 30f64.to_radians().sin(), 0.0);
    let lat = Vector3::new(-dir[1], dir[0], 0.0);
    let nf = 300;
    let mk = |f: usize, h: f64, fwd_off: f64| {
        let t = f as f64 / 100.0;
        let p = dir * (1.3 * t + fwd_off)
            + lat * (0.02 * (2.0 * std::f64::consts::PI * t).sin())
            + Vector3::new(2.0, -1.0, h + 0.03 * (4.0 * t).sin());
        [p[0], p[1], p[2]]
    };
    let sacrum: Vec<[f64; 3]> = (0..nf).map(|f| mk(f, 1.0, 0.0)).collect();
    let mut knee: Vec<[f64; 3]> = (0..nf).map(|f| mk(f, 0.5, 0.1)).collect();
    knee[5] = [f64::NAN; 3];
    let proj = sagittal_projection(&[sacrum.clone(), knee], 0, [0.0, 0.0, 1.0]).unwrap();
    let f = Vector3::from(proj.forward);
    assert!((f - dir).norm() < 5e-3, "forward {:?}", proj.forward);
    assert_eq!(proj.up, [0.0, 0.0, 1.0]);
    assert!((Vector3::from(proj.lateral) - f.cross(&Vector3::z())).norm() < 1e-15);
    // heights preserved, forward coordinate increases
    for i in 0..nf {
        assert!((proj.points[0][i][1] - sacrum[i][2]).abs() < 1e-15);
    }
    assert!(proj.points[0][nf - 1][0] > proj.points[0][0][0] + 3.0);
    assert!(proj.points[1][5][0].is_nan());
    // reversed walking flips the forward direction
    let rev: Vec<[f64; 3]> = sacrum.iter().rev().cloned().collect();
    let pr = sagittal_projection(&[rev], 0, [0.0, 0.0, 1.0]).unwrap();
    assert!((Vector3::from(pr.forward) + dir).norm() < 5e-3);
    // explicit basis: forward with a vertical component is orthogonalised
    let pe = sagittal_projection_with_basis(&[sacrum], [1.0, 0.0, 0.5], [0.0, 0.0, 2.0]).unwrap();
    assert_eq!(pe.forward, [1.0, 0.0, 0.0]);
    assert!(sagittal_projection_with_basis(&[], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]).is_err());
    let still = vec![vec![[1.0, 2.0, 3.0]; 10]];
    assert!(matches!(
        sagittal_projection(&still, 0, [0.0, 0.0, 1.0]),
        Err(KinError::Degenerate(_))
    ));
    assert!(sagittal_projection(&still, 3, [0.0, 0.0, 1.0]).is_err());
    let _ = Rotation3::<f64>::identity();
}
