//! Path geometry: moment arms vs finite differences, B-column virtual power, velocities.
use crate::common;
use common::Rng;
use myodyn_muscle::{BodyPose, BodyVel, MusclePath, PathPoint};

fn random_chain(rng: &mut Rng, n: usize) -> Vec<BodyPose> {
    (0..n)
        .map(|_| BodyPose {
            origin: [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)],
            angle: rng.uniform(-3.0, 3.0),
        })
        .collect()
}

fn random_path(rng: &mut Rng, n_bodies: usize) -> MusclePath {
    let np = 2 + (rng.next_u64() % 4) as usize;
    let mut pts: Vec<PathPoint> = (0..np)
        .map(|_| PathPoint {
            body: (rng.next_u64() % n_bodies as u64) as usize,
            local: [rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)],
        })
        .collect();
    pts.sort_by_key(|p| p.body);
    MusclePath::new("random", pts).unwrap()
}

#[test]
fn moment_arm_equals_minus_dl_dphi() {
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut worst: f64 = 0.0;
    for _ in 0..500 {
        let poses = random_chain(&mut rng, 4);
        let path = random_path(&mut rng, 4);
        let centre = [rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5)];
        let first = (rng.next_u64() % 4) as usize;
        let distal: Vec<usize> = (first..4).collect();
        let r = match path.moment_arm(&poses, centre, &distal) {
            Ok(r) => r,
            Err(_) => continue,
        };
        let h = 1e-5;
        let rot = |phi: f64| -> Vec<BodyPose> {
            poses
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    if distal.contains(&i) {
                        p.rotated_about(centre, phi)
                    } else {
                        *p
                    }
                })
                .collect()
        };
        let lp = path.length(&rot(h)).unwrap();
        let lm = path.length(&rot(-h)).unwrap();
        let fd = -(lp - lm) / (2.0 * h);
        worst = worst.max((fd - r).abs());
        assert!(
            (fd - r).abs() < 1e-7,
            "moment arm {r} vs finite difference {fd}"
        );
    }
    println!("worst |r − (−dℓ/dφ)_FD| = {worst:e} m");
}

#[test]
fn b_column_virtual_power_and_velocity() {
    let mut rng = Rng(42);
    for _ in 0..300 {
        let poses = random_chain(&mut rng, 4);
        let vels: Vec<BodyVel> = (0..4)
            .map(|_| BodyVel {
                origin: [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)],
                omega: rng.uniform(-10.0, 10.0),
            })
            .collect();
        let coms: Vec<[f64; 2]> = poses
            .iter()
            .map(|p| p.point([rng.uniform(-0.2, 0.2), rng.uniform(-0.2, 0.2)]))
            .collect();
        let path = random_path(&mut rng, 4);
        let kin = path.kinematics(&poses, &vels).unwrap();
        let mut col = [0.0; 12];
        path.b_column(&poses, &coms, &mut col).unwrap();
        // Virtual power with COM velocities v_C = v_O + ω × (C − O).
        let power = common::virtual_power(&col, &poses, &coms, &vels);
        assert!(
            (power + kin.velocity).abs() < 1e-12 * (1.0 + kin.velocity.abs()),
            "{power} vs {}",
            -kin.velocity
        );
        // Velocity vs finite difference of the length along the motion.
        let h = 1e-6;
        let step = |s: f64| -> Vec<BodyPose> {
            poses
                .iter()
                .zip(&vels)
                .map(|(p, v)| {
                    // Rigid motion: origin moves with v, frame turns with ω about the origin.
                    BodyPose {
                        origin: [p.origin[0] + s * v.origin[0], p.origin[1] + s * v.origin[1]],
                        angle: p.angle + s * v.omega,
                    }
                })
                .collect()
        };
        let fd = (path.length(&step(h)).unwrap() - path.length(&step(-h)).unwrap()) / (2.0 * h);
        assert!(
            (fd - kin.velocity).abs() < 1e-6,
            "velocity {} vs fd {fd}",
            kin.velocity
        );
        // Forces sum to zero (internal force): Σ F = 0 over bodies.
        let fx: f64 = (0..4).map(|i| col[3 * i]).sum();
        let fy: f64 = (0..4).map(|i| col[3 * i + 1]).sum();
        assert!(fx.abs() < 1e-12 && fy.abs() < 1e-12);
    }
}

#[test]
fn seed000_two_point_column_by_hand() {
    // One straight muscle from body 0 to body 1: the column is the unit vector pair and its
    // moments about the COMs (seed 000's four steps, worked by hand).
    let poses = [
        BodyPose {
            origin: [0.0, 0.0],
            angle: 0.0,
        },
        BodyPose {
            origin: [0.0, -0.4],
            angle: 0.0,
        },
    ];
    let path = MusclePath::new(
        "m",
        vec![
            PathPoint {
                body: 0,
                local: [0.05, 0.0],
            },
            PathPoint {
                body: 1,
                local: [0.05, -0.3],
            },
        ],
    )
    .unwrap();
    let coms = [[0.0, 0.1], [0.0, -0.6]];
    let mut col = [0.0; 6];
    path.b_column(&poses, &coms, &mut col).unwrap();
    // A = (0.05, 0), B = (0.05, −0.7): force on A points down (0, −1), on B up (0, 1).
    let expect = [0.0, -1.0, -0.05, 0.0, 1.0, 0.05];
    for (c, e) in col.iter().zip(expect) {
        assert!((c - e).abs() < 1e-15, "{col:?}");
    }
    assert!((path.length(&poses).unwrap() - 0.7).abs() < 1e-15);
}

#[test]
fn errors_are_reported() {
    let path = MusclePath::new(
        "m",
        vec![
            PathPoint {
                body: 0,
                local: [0.0, 0.0],
            },
            PathPoint {
                body: 2,
                local: [0.0, 0.0],
            },
        ],
    )
    .unwrap();
    let poses = [BodyPose::default(); 2];
    assert!(path.length(&poses).is_err());
    let poses = [BodyPose::default(); 3];
    let e = path.length(&poses).unwrap_err();
    assert!(e.to_string().contains("segment 0"), "{e}");
    assert!(MusclePath::new(
        "m",
        vec![PathPoint {
            body: 0,
            local: [0.0, 0.0]
        }]
    )
    .is_err());
    assert!(MusclePath::new(
        "m",
        vec![
            PathPoint {
                body: 0,
                local: [f64::NAN, 0.0]
            };
            2
        ]
    )
    .is_err());
    let mut col = [0.0; 2];
    let coms = [[0.0; 2]; 3];
    let poses = [
        BodyPose::default(),
        BodyPose::default(),
        BodyPose {
            origin: [1.0, 0.0],
            angle: 0.0,
        },
    ];
    assert!(path.b_column(&poses, &coms, &mut col).is_err());
}
