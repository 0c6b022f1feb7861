//! Kinematic consistency: constraint satisfaction and least-squares optimality checked against
//! independent solutions (reduced coordinates + Gauss–Newton for a planar chain, closed-form
//! Kabsch/Procrustes fit for a rigid cluster).

use myodyn_kinematics::*;
use nalgebra::{Matrix3, Vector3};

use crate::common;
use common::{legs_problem, Rng};

const L: [f64; 3] = [0.42, 0.40, 0.15];

fn chain(q: &[f64; 5]) -> [[f64; 2]; 4] {
    let mut p = [[q[0], q[1]]; 4];
    for s in 0..3 {
        p[s + 1] = [
            p[s][0] + L[s] * q[2 + s].cos(),
            p[s][1] + L[s] * q[2 + s].sin(),
        ];
    }
    p
}

/// Planar leg (hip, knee, ankle, toe) walking, with 5 mm white noise.
fn noisy_leg(nf: usize, seed: u64) -> Vec<Vec<[f64; 2]>> {
    let mut rng = Rng(seed);
    let mut pts: Vec<Vec<_>> = (0..4).map(|_| Vec::with_capacity(nf)).collect();
    for f in 0..nf {
        let t = f as f64 / 100.0;
        let w = 2.0 * std::f64::consts::PI * t;
        let q = [
            1.2 * t,
            0.9 + 0.02 * (2.0 * w).sin(),
            -1.57 + 0.4 * w.sin(),
            -1.6 + 0.5 * (w - 0.5).sin(),
            0.1 * w.cos(),
        ];
        for (j, p) in chain(&q).iter().enumerate() {
            pts[j].push([p[0] + 0.005 * rng.normal(), p[1] + 0.005 * rng.normal()]);
        }
    }
    pts
}

/// Independent solution: minimise Σ|chain(q) − m|² over q by Gauss–Newton in reduced coordinates.
fn reduced_solve(m: &[[f64; 2]; 4], lens: [f64; 3]) -> [[f64; 2]; 4] {
    let ang = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
    let mut q = [
        m[0][0],
        m[0][1],
        ang(m[0], m[1]),
        ang(m[1], m[2]),
        ang(m[2], m[3]),
    ];
    let pos = |q: &[f64; 5]| {
        let mut p = [[q[0], q[1]]; 4];
        for s in 0..3 {
            p[s + 1] = [
                p[s][0] + lens[s] * q[2 + s].cos(),
                p[s][1] + lens[s] * q[2 + s].sin(),
            ];
        }
        p
    };
    for _ in 0..100 {
        let p = pos(&q);
        // Jacobian (8 x 5) and residual
        let mut jt_j = nalgebra::SMatrix::<f64, 5, 5>::zeros();
        let mut jt_r = nalgebra::SVector::<f64, 5>::zeros();
        for j in 0..4 {
            for d in 0..2 {
                let mut row = [0.0; 5];
                row[d] = 1.0;
                for s in 0..j {
                    row[2 + s] = if d == 0 {
                        -lens[s] * q[2 + s].sin()
                    } else {
                        lens[s] * q[2 + s].cos()
                    };
                }
                let r = p[j][d] - m[j][d];
                for a in 0..5 {
                    jt_r[a] += row[a] * r;
                    for b in 0..5 {
                        jt_j[(a, b)] += row[a] * row[b];
                    }
                }
            }
        }
        let dq = jt_j.lu().solve(&(-jt_r)).unwrap();
        for a in 0..5 {
            q[a] += dq[a];
        }
        if dq.norm() < 1e-15 {
            break;
        }
    }
    pos(&q)
}

#[test]
fn planar_leg_consistency_is_exact_and_least_squares_optimal() {
    let meas = noisy_leg(200, 42);
    let links = [Link::new(0, 1), Link::new(1, 2), Link::new(2, 3)];
    let rep = make_consistent(&meas, &links, &[], &ConsistencyOptions::default()).unwrap();
    assert_eq!(rep.before.len(), 3);
    for (k, (b, a)) in rep.before.iter().zip(&rep.after).enumerate() {
        // default length = trial mean of the measured distance
        let mean = meas[k]
            .iter()
            .zip(&meas[k + 1])
            .map(|(p, q)| ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt())
            .sum::<f64>()
            / 200.0;
        assert!((a.length - mean).abs() < 1e-15);
        assert!(b.range > 0.01, "noisy data must vary (range {})", b.range);
        assert!(
            a.max_abs_deviation < 1e-10 && a.range < 2e-10,
            "link {k}: {a:?}"
        );
        eprintln!(
            "link {k}: before range {:.4e} max dev {:.4e}; after range {:.2e} max dev {:.2e}",
            b.range, b.max_abs_deviation, a.range, a.max_abs_deviation
        );
    }
    let lens = [
        rep.after[0].length,
        rep.after[1].length,
        rep.after[2].length,
    ];
    let mut worst: f64 = 0.0;
    for f in 0..200 {
        let m = [meas[0][f], meas[1][f], meas[2][f], meas[3][f]];
        let want = reduced_solve(&m, lens);
        for j in 0..4 {
            for d in 0..2 {
                worst = worst.max((rep.points[j][f][d] - want[j][d]).abs());
            }
        }
    }
    eprintln!(
        "max difference to the reduced-coordinate optimum: {worst:e} m; iterations {}",
        rep.max_iterations_used
    );
    assert!(worst < 1e-9, "not the least-squares optimum: {worst:e} m");
    // points moved by about the noise level
    for (j, d) in rep.displacement.iter().enumerate() {
        assert!(
            d.rms > 1e-4 && d.rms < 0.01 && d.max < 0.03,
            "point {j}: {d:?}"
        );
    }
}

fn kabsch(template: &[[f64; 3]], target: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let n = template.len() as f64;
    let ct = template
        .iter()
        .fold(Vector3::zeros(), |a, p| a + Vector3::from(*p))
        / n;
    let cm = target
        .iter()
        .fold(Vector3::zeros(), |a, p| a + Vector3::from(*p))
        / n;
    let mut h = Matrix3::zeros();
    for (p, q) in template.iter().zip(target) {
        h += (Vector3::from(*p) - ct) * (Vector3::from(*q) - cm).transpose();
    }
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
    let d = (vt.transpose() * u.transpose()).determinant().signum();
    let r = vt.transpose() * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    template
        .iter()
        .map(|p| {
            let x = r * (Vector3::from(*p) - ct) + cm;
            [x[0], x[1], x[2]]
        })
        .collect()
}

#[test]
fn rigid_cluster_matches_procrustes_fit() {
    let mut rng = Rng(7);
    let shape = [
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.01],
        [0.0, 0.08, 0.0],
        [0.03, 0.02, 0.06],
        [0.07, 0.06, -0.02],
    ];
    let nf = 60;
    let mut meas = vec![Vec::new(); shape.len()];
    for f in 0..nf {
        let a = 0.02 * f as f64;
        let rot = nalgebra::Rotation3::from_euler_angles(0.3 * a.sin(), a, 0.1 * a);
        let t = Vector3::new(0.5 + 0.01 * f as f64, 0.2, 1.0);
        for (j, s) in shape.iter().enumerate() {
            let p = rot * Vector3::from(*s) + t;
            meas[j].push([
                p[0] + 0.002 * rng.normal(),
                p[1] + 0.002 * rng.normal(),
                p[2] + 0.002 * rng.normal(),
            ]);
        }
    }
    let body = RigidBody {
        points: (0..shape.len()).collect(),
    };
    let rep = make_consistent(&meas, &[], &[body], &ConsistencyOptions::default()).unwrap();
    assert_eq!(rep.after.len(), 10);
    for a in &rep.after {
        assert!(a.max_abs_deviation < 1e-10, "{a:?}");
    }
    let template: Vec<[f64; 3]> = (0..shape.len()).map(|j| rep.points[j][0]).collect();
    let mut worst: f64 = 0.0;
    for f in 0..nf {
        let target: Vec<[f64; 3]> = (0..shape.len()).map(|j| meas[j][f]).collect();
        let want = kabsch(&template, &target);
        for j in 0..shape.len() {
            for d in 0..3 {
                worst = worst.max((rep.points[j][f][d] - want[j][d]).abs());
            }
        }
    }
    eprintln!("rigid cluster: max difference to Procrustes fit {worst:e} m");
    assert!(worst < 1e-9, "{worst:e}");
}

#[test]
fn chain_in_3d_and_given_lengths() {
    let mut rng = Rng(99);
    let nf = 30;
    let mut meas = vec![Vec::new(); 4];
    for f in 0..nf {
        let a = 0.1 * f as f64;
        let p = [
            [0.0, 0.0, 1.0],
            [0.1 * a.sin(), 0.0, 0.6],
            [0.2 * a.sin(), 0.05, 0.2],
            [0.35, 0.05 + 0.01 * a, 0.15],
        ];
        for j in 0..4 {
            meas[j].push([
                p[j][0] + 0.003 * rng.normal(),
                p[j][1] + 0.003 * rng.normal(),
                p[j][2] + 0.003 * rng.normal(),
            ]);
        }
    }
    let links = [
        Link::with_length(0, 1, 0.41),
        Link::with_length(1, 2, 0.40),
        Link::new(2, 3),
    ];
    let rep = make_consistent(&meas, &links, &[], &ConsistencyOptions::default()).unwrap();
    assert_eq!(rep.after[0].length, 0.41);
    for a in &rep.after {
        assert!(a.max_abs_deviation < 1e-10, "{a:?}");
    }
}

#[test]
fn consistency_errors() {
    let meas = noisy_leg(10, 1);
    let o = ConsistencyOptions::default();
    assert!(matches!(
        make_consistent(&meas, &[Link::new(0, 4)], &[], &o),
        Err(KinError::InvalidConstraint {
            what: "link",
            index: 0,
            ..
        })
    ));
    assert!(matches!(
        make_consistent(&meas, &[Link::new(2, 2)], &[], &o),
        Err(KinError::InvalidConstraint { .. })
    ));
    assert!(matches!(
        make_consistent(&meas, &[Link::with_length(0, 1, -1.0)], &[], &o),
        Err(KinError::InvalidConstraint { .. })
    ));
    let mut bad = meas.clone();
    bad[2][7][1] = f64::NAN;
    let e = make_consistent(&bad, &[Link::new(0, 1)], &[], &o).unwrap_err();
    assert_eq!(e, KinError::NonFinite { point: 2, frame: 7 });
    let mut short = meas.clone();
    short[3].pop();
    assert!(matches!(
        make_consistent(&short, &[], &[], &o),
        Err(KinError::Shape(_))
    ));
    // contradictory lengths: a triangle 0-1-2 with 1 + 1 < 5 cannot close
    let tri = [
        Link::with_length(0, 1, 1.0),
        Link::with_length(1, 2, 1.0),
        Link::with_length(0, 2, 5.0),
    ];
    assert!(matches!(
        make_consistent(&meas, &tri, &[], &o),
        Err(KinError::NoConvergence { frame: 0, .. })
    ));
}

fn max_diff<const D: usize>(a: &[Vec<[f64; D]>], b: &[Vec<[f64; D]>]) -> f64 {
    let mut worst = 0.0f64;
    for (pa, pb) in a.iter().zip(b) {
        for (x, y) in pa.iter().zip(pb) {
            let d: f64 = x.iter().zip(y).map(|(u, v)| (u - v) * (u - v)).sum();
            worst = worst.max(d.sqrt());
        }
    }
    worst
}

// 40 frames of each noise level and seed (warm starts carried frame to frame): the dense
// reference takes ~25 ms a frame in the test profile, and this comparison was 24 of the suite's
// ~65 CPU-seconds at 120 frames. The criterion bench runs the long series.
#[test]
fn schur_route_equals_dense_reference_on_noisy_legs() {
    let dense = ConsistencyOptions {
        solver: ConsistencySolver::DensePinv,
        ..ConsistencyOptions::default()
    };
    let fast = ConsistencyOptions::default();
    for (sigma, seed, with_t12) in [
        (0.002, 1, true),
        (0.003, 4, true),
        (0.005, 2, true),
        (0.002, 5, false),
        (0.005, 6, false),
    ] {
        let (pts, links, bodies) = legs_problem(40, sigma, seed, with_t12);
        let t = std::time::Instant::now();
        let a = make_consistent(&pts, &links, &bodies, &fast).unwrap();
        let t_fast = t.elapsed().as_secs_f64() / 40.0;
        let t = std::time::Instant::now();
        let b = make_consistent(&pts, &links, &bodies, &dense).unwrap();
        let t_dense = t.elapsed().as_secs_f64() / 40.0;
        assert_eq!(a.after.len(), if with_t12 { 33 } else { 28 });
        let d = max_diff(&a.points, &b.points);
        eprintln!(
            "{} points, noise {sigma} m: max |fast − reference| {d:.3e} m; iterations {} vs {}; fallback frames {}; {:.1} µs vs {:.1} µs per frame",
            pts.len(), a.max_iterations_used, b.max_iterations_used, a.fallback_frames, t_fast * 1e6, t_dense * 1e6
        );
        // the same iterates: same iteration count; the dense step is borrowed only where the
        // Hessian is indefinite (large multipliers on the 5 cm axis-point links at high noise)
        assert_eq!(a.max_iterations_used, b.max_iterations_used);
        assert_eq!(b.fallback_frames, 0);
        if sigma <= 0.002 {
            assert_eq!(a.fallback_frames, 0);
        } else {
            assert!(a.fallback_frames <= 12, "{}", a.fallback_frames);
        }
        assert!(d <= 1e-10, "{d:e}");
        for s in &a.after {
            assert!(s.max_abs_deviation < 1e-10, "{s:?}");
        }
        // the same statistics (lengths from the same template frame)
        for (x, y) in a.before.iter().zip(&b.before) {
            assert_eq!(x, y);
        }
    }
}

#[test]
fn schur_route_equals_dense_reference_planar_and_clusters() {
    let dense = ConsistencyOptions {
        solver: ConsistencySolver::DensePinv,
        ..ConsistencyOptions::default()
    };
    // planar chain (D = 2), links only: no redundancy
    let meas = noisy_leg(200, 5);
    let links = [Link::new(0, 1), Link::new(1, 2), Link::new(2, 3)];
    let a = make_consistent(&meas, &links, &[], &ConsistencyOptions::default()).unwrap();
    let b = make_consistent(&meas, &links, &[], &dense).unwrap();
    let d = max_diff(&a.points, &b.points);
    eprintln!("planar chain: max |fast − reference| {d:.3e} m");
    assert!(d <= 1e-10 && a.fallback_frames == 0, "{d:e}");
    // planar rigid quadrilateral (6 distances for 5 degrees of freedom: one redundant) plus a link
    let mut rng = Rng(11);
    let shape = [[0.0, 0.0], [0.2, 0.0], [0.25, 0.1], [0.02, 0.12]];
    let mut pts = vec![Vec::new(); 5];
    for f in 0..100 {
        let (c, s) = ((0.03 * f as f64).cos(), (0.03 * f as f64).sin());
        for (j, q) in shape.iter().enumerate() {
            pts[j].push([
                c * q[0] - s * q[1] + 0.004 * rng.normal(),
                s * q[0] + c * q[1] + 0.004 * rng.normal(),
            ]);
        }
        let p2 = pts[2][f];
        pts[4].push([
            p2[0] + 0.3 + 0.004 * rng.normal(),
            p2[1] + 0.004 * rng.normal(),
        ]);
    }
    let body = [RigidBody {
        points: vec![0, 1, 2, 3],
    }];
    let l = [Link::new(2, 4)];
    let a = make_consistent(&pts, &l, &body, &ConsistencyOptions::default()).unwrap();
    let b = make_consistent(&pts, &l, &body, &dense).unwrap();
    let d = max_diff(&a.points, &b.points);
    eprintln!("planar rigid quadrilateral: max |fast − reference| {d:.3e} m");
    assert!(d <= 1e-10 && a.fallback_frames == 0, "{d:e}");
    // two rigid 3D clusters sharing a point (a spherical joint), 5 points each
    let mut rng = Rng(12);
    let s1 = [
        [0.0, 0.0, 0.0],
        [0.1, 0.0, 0.01],
        [0.0, 0.08, 0.0],
        [0.03, 0.02, 0.06],
        [0.0, -0.3, 0.0],
    ];
    let s2 = [[0.08, 0.0, 0.0], [0.0, 0.0, 0.07], [0.05, 0.05, 0.05], [0.0, -0.3, 0.02]];
    let mut pts = vec![Vec::new(); 9];
    for f in 0..80 {
        let a = 0.02 * f as f64;
        let r1 = nalgebra::Rotation3::from_euler_angles(0.3 * a.sin(), a, 0.1 * a);
        let r2 = r1 * nalgebra::Rotation3::from_euler_angles(0.0, 0.0, -0.5 - 0.4 * a.sin());
        let j = r1 * Vector3::from(s1[4]);
        let mut all: Vec<Vector3<f64>> = s1.iter().map(|p| r1 * Vector3::from(*p)).collect();
        all.extend(s2.iter().map(|p| j + r2 * Vector3::from(*p)));
        for (k, p) in all.iter().enumerate() {
            pts[k].push([
                p.x + 0.003 * rng.normal(),
                p.y + 0.003 * rng.normal(),
                p.z + 0.003 * rng.normal(),
            ]);
        }
    }
    let bodies = [
        RigidBody {
            points: vec![0, 1, 2, 3, 4],
        },
        RigidBody {
            points: vec![4, 5, 6, 7, 8],
        },
    ];
    let a = make_consistent(&pts, &[], &bodies, &ConsistencyOptions::default()).unwrap();
    let b = make_consistent(&pts, &[], &bodies, &dense).unwrap();
    let d = max_diff(&a.points, &b.points);
    eprintln!(
        "two 3D clusters with a shared point: max |fast − reference| {d:.3e} m, iterations {} vs {}",
        a.max_iterations_used, b.max_iterations_used
    );
    assert!(d <= 1e-10 && a.fallback_frames == 0, "{d:e}");
}

#[test]
fn progress_is_reported_per_frame() {
    let meas = noisy_leg(25, 3);
    let links = [Link::new(0, 1), Link::new(1, 2), Link::new(2, 3)];
    let mut calls = Vec::new();
    make_consistent_with_progress(
        &meas,
        &links,
        &[],
        &ConsistencyOptions::default(),
        &mut |done, total| calls.push((done, total)),
    )
    .unwrap();
    assert_eq!(calls, (1..=25).map(|d| (d, 25)).collect::<Vec<_>>());
}
