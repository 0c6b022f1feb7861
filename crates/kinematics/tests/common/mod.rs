//! Synthetic problems shared by the consistency tests and the criterion bench.
#![allow(dead_code)]

use myodyn_kinematics::{Link, RigidBody};
use nalgebra::{Matrix3, Vector3};

/// xorshift64 with Box–Muller normals (deterministic).
pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform().max(1e-300);
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// Rotation about axis `k` (0 x, 1 y, 2 z) by `a` (rad).
fn rot(k: usize, a: f64) -> Matrix3<f64> {
    let axis = [Vector3::x_axis(), Vector3::y_axis(), Vector3::z_axis()][k];
    *nalgebra::Rotation3::from_axis_angle(&axis, a).matrix()
}

/// The consistency problem of the body44 jump's lower body (the largest group of
/// `myodyn_natural3d::jump`): a rigid pelvis of 6 points (3 pelvis markers, T12, both hip
/// centres); per leg a thigh triangle (hip, knee, knee axis point), a shank triangle (knee,
/// ankle, ankle axis point) and a rigid foot (ankle, heel, toe): 18 points, 33 distances.
/// `with_t12 = false` drops T12 from the pelvis: the structure of the body44 walk (17 points, 28
/// distances; the point indices after T12 shift down by one).
/// Returns the noisy points (`sigma` m white noise) over `nf` frames of a squat-like motion,
/// the links and the rigid bodies.
pub fn legs_problem(
    nf: usize,
    sigma: f64,
    seed: u64,
    with_t12: bool,
) -> (Vec<Vec<[f64; 3]>>, Vec<Link>, Vec<RigidBody>) {
    let mut rng = Rng(seed);
    let pelvis = [
        Vector3::new(0.02, 0.0, 0.12),   // RASI
        Vector3::new(0.02, 0.0, -0.12),  // LASI
        Vector3::new(-0.15, 0.02, 0.0),  // SACR
        Vector3::new(-0.08, 0.25, 0.0),  // T12
        Vector3::new(-0.03, -0.08, 0.08),  // right hip centre
        Vector3::new(-0.03, -0.08, -0.08), // left hip centre
    ];
    let mut pts: Vec<Vec<[f64; 3]>> = (0..18).map(|_| Vec::with_capacity(nf)).collect();
    for f in 0..nf {
        let t = f as f64 / 100.0;
        let w = 2.0 * std::f64::consts::PI * 0.8 * t;
        let rp = rot(1, 0.3 * w.sin()) * rot(2, 0.2 * (w + 0.3).sin());
        let o = Vector3::new(0.3 * t, 0.95 - 0.15 * (1.0 - w.cos()), 0.01 * w.sin());
        let mut p: Vec<Vector3<f64>> = pelvis.iter().map(|v| o + rp * v).collect();
        for s in 0..2 {
            let side = if s == 0 { 1.0 } else { -1.0 };
            let h = p[4 + s];
            let ph = 0.6 * (w + s as f64).sin();
            let rt = rp * rot(2, 0.4 + ph) * rot(0, 0.1 * side * w.cos());
            let k = h + rt * Vector3::new(0.0, -0.42, 0.0);
            let kax = k + rt * Vector3::new(0.0, 0.0, 0.05 * side);
            let rs = rt * rot(2, -0.8 - 0.5 * (w + s as f64).cos()) * rot(1, 0.1 * side);
            let a = k + rs * Vector3::new(0.0, -0.40, 0.0);
            let aax = a + rs * Vector3::new(0.0, 0.0, 0.05 * side);
            let rf = rs * rot(2, 0.3 * (w - 0.5).sin());
            let heel = a + rf * Vector3::new(-0.05, -0.06, 0.01 * side);
            let toe = a + rf * Vector3::new(0.16, -0.07, 0.02 * side);
            p.extend([h, k, a, heel, toe, kax, aax]);
        }
        // p: 0..6 pelvis, then per side 7 (a duplicate of the hip centre first)
        let order = [0, 1, 2, 3, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19];
        for (j, &i) in order.iter().enumerate() {
            let v = p[i];
            pts[j].push([
                v.x + sigma * rng.normal(),
                v.y + sigma * rng.normal(),
                v.z + sigma * rng.normal(),
            ]);
        }
    }
    // indices: 0 RASI 1 LASI 2 SACR 3 T12, per side base b = 4 + 7 s: h, k, a, heel, toe, kax, aax
    let mut links = Vec::new();
    let mut bodies = vec![RigidBody {
        points: vec![0, 1, 2, 3, 4, 11],
    }];
    for s in 0..2 {
        let b = 4 + 7 * s;
        let (h, k, a) = (b, b + 1, b + 2);
        links.extend([
            Link::new(h, k),
            Link::new(k, a),
            Link::new(h, b + 5),
            Link::new(k, b + 5),
            Link::new(k, b + 6),
            Link::new(a, b + 6),
        ]);
        bodies.push(RigidBody {
            points: vec![a, b + 3, b + 4],
        });
    }
    if with_t12 {
        return (pts, links, bodies);
    }
    let shift = |i: usize| if i > 3 { i - 1 } else { i };
    pts.remove(3);
    bodies[0].points.retain(|&i| i != 3);
    for b in &mut bodies {
        b.points.iter_mut().for_each(|i| *i = shift(*i));
    }
    let links = links
        .iter()
        .map(|l| Link::new(shift(l.a), shift(l.b)))
        .collect();
    (pts, links, bodies)
}

