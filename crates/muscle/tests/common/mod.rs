//! Shared test helpers (included with `mod common;`).
#![allow(dead_code)]

/// Deterministic xorshift64* generator.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

pub fn data_path(rel: &str) -> String {
    format!("{}/../../../shared/data/{rel}", env!("CARGO_MANIFEST_DIR"))
}

// ---------------------------------------------------------------------------------------------
// Shared checks of the built-in planar leg sets (tests/leg9.rs, tests/leg23.rs).

use myodyn_muscle::{BodyPose, BodyVel, MuscleSet};

/// Whitespace-separated floats (an .osim `<location>`, `<range>` or spline `<x>`/`<y>`).
pub fn parse_floats(s: &str) -> Vec<f64> {
    s.split_whitespace().map(|t| t.parse().unwrap()).collect()
}

/// Trimmed text of the first child element `tag` of `n`.
pub fn xml_child(n: roxmltree::Node, tag: &str) -> Option<String> {
    n.children()
        .find(|c| c.has_tag_name(tag))
        .and_then(|c| c.text())
        .map(|s| s.trim().to_string())
}

/// The `Millard2012EquilibriumMuscle` called `name` in an .osim document, after asserting its
/// `[max_isometric_force, optimal_fiber_length, tendon_slack_length, pennation_angle_at_optimal]`
/// equal the transcribed `params` (the pennation to 1e-8 rad: the file has more digits).
pub fn osim_muscle<'a, 'i>(
    doc: &'a roxmltree::Document<'i>,
    name: &str,
    params: [f64; 4],
) -> roxmltree::Node<'a, 'i> {
    let m = doc
        .descendants()
        .find(|n| {
            n.has_tag_name("Millard2012EquilibriumMuscle") && n.attribute("name") == Some(name)
        })
        .unwrap_or_else(|| panic!("{name} not in file"));
    let get = |tag: &str| xml_child(m, tag).unwrap().parse::<f64>().unwrap();
    let [f_max, l_opt, l_ts, alpha] = params;
    assert_eq!(get("max_isometric_force"), f_max, "{name}");
    assert_eq!(get("optimal_fiber_length"), l_opt, "{name}");
    assert_eq!(get("tendon_slack_length"), l_ts, "{name}");
    assert!(
        (get("pennation_angle_at_optimal") - alpha).abs() < 1e-8,
        "{name}"
    );
    m
}

/// Parent body name and (X, Y) location (m) of an .osim path-point element.
pub fn osim_point(p: roxmltree::Node) -> (String, [f64; 2]) {
    let frame = xml_child(p, "socket_parent_frame")
        .unwrap()
        .replace("/bodyset/", "");
    let loc = parse_floats(&xml_child(p, "location").unwrap());
    (frame, [loc[0], loc[1]])
}

/// The points kept from the file equal the transcribed fixed points, body and value, in order.
pub fn assert_points_equal(name: &str, kept: &[(String, [f64; 2])], table: &[(&str, [f64; 2])]) {
    assert_eq!(kept.len(), table.len(), "{name}: {kept:?}");
    for ((f, l), (b, q)) in kept.iter().zip(table) {
        assert_eq!(f, b, "{name}");
        assert!(l[0] == q[0] && l[1] == q[1], "{name}: {l:?} vs {q:?}");
    }
}

/// Moment-arm signs of `set` at `poses`. `expect`: (muscle, hip, knee, ankle) with 0 = does not
/// cross (exactly 0), +1 = CCW (hip flexion / knee extension / dorsiflexion) with
/// `min_abs < r < 0.12` m, −1 the opposite, 2 = crosses with either sign (`0 < |r| < 0.12` m).
pub fn assert_moment_arm_signs(
    set: &MuscleSet,
    poses: &[BodyPose],
    expect: &[(&str, i32, i32, i32)],
    min_abs: f64,
) {
    let m = set.len();
    let mut arms = vec![0.0; 3 * m];
    set.moment_arms(poses, &mut arms).unwrap();
    for &(name, h, k, a) in expect {
        let j = set.index_of(name).unwrap_or_else(|| panic!("{name}"));
        for (i, s) in [h, k, a].into_iter().enumerate() {
            let r = arms[i * m + j];
            match s {
                0 => assert_eq!(r, 0.0, "{name} joint {i}"),
                1 => assert!(r > min_abs && r < 0.12, "{name} joint {i}: {r}"),
                -1 => assert!(r < -min_abs && r > -0.12, "{name} joint {i}: {r}"),
                2 => assert!(r != 0.0 && r.abs() < 0.12, "{name} joint {i}: {r}"),
                _ => panic!("bad expectation {s}"),
            }
        }
    }
}

/// Moment arms of `set` vs central differences (step 1e-6 rad) of the muscle lengths over each
/// of the three joint angles, `poses(hip, knee, ankle)`, at every `(hip, knee, ankle)` of `grid`:
/// R = −∂ℓ/∂φ to 1e-7 m. Returns the worst difference (m).
pub fn assert_moment_arms_match_fd(
    set: &MuscleSet,
    poses: impl Fn(f64, f64, f64) -> [BodyPose; 4],
    grid: &[(f64, f64, f64)],
) -> f64 {
    let m = set.len();
    let mut worst: f64 = 0.0;
    for &(h, k, a) in grid {
        let p = poses(h, k, a);
        let mut arms = vec![0.0; 3 * m];
        set.moment_arms(&p, &mut arms).unwrap();
        let d = 1e-6;
        for (i, dq) in [[d, 0.0, 0.0], [0.0, d, 0.0], [0.0, 0.0, d]]
            .iter()
            .enumerate()
        {
            let pp = poses(h + dq[0], k + dq[1], a + dq[2]);
            let pm = poses(h - dq[0], k - dq[1], a - dq[2]);
            for (j, mu) in set.muscles.iter().enumerate() {
                let fd = -(mu.path.length(&pp).unwrap() - mu.path.length(&pm).unwrap()) / (2.0 * d);
                let e = (fd - arms[i * m + j]).abs();
                worst = worst.max(e);
                assert!(
                    e < 1e-7,
                    "{} joint {i}: {} vs fd {fd}",
                    mu.name,
                    arms[i * m + j]
                );
            }
        }
    }
    worst
}

/// Agreement of a set with an OpenSim golden file (`tools/golden/muscle_leg*_opensim.py`).
pub struct GoldenFit {
    /// Rows compared.
    pub rows: usize,
    /// Per muscle and joint (hip, knee, ankle): max |Δr| (m).
    pub worst: Vec<[f64; 3]>,
    /// Per muscle: max relative muscle–tendon length difference.
    pub worst_len: Vec<f64>,
    /// Per joint: RMS |Δr| (m) over the muscle-poses where OpenSim's moment arm is non-zero, and
    /// their count.
    pub rms: [(f64, usize); 3],
}

/// Compares `set` with the golden CSV `text` (rows `muscle,hip,knee,ankle,length,r_hip,r_knee,
/// r_ankle`; the muscle column holds the OpenSim names of `names`, `(name, OpenSim name)` in
/// column order), posing it with `poses(hip, knee, ankle)`. Also asserts that a muscle crosses a
/// joint exactly when OpenSim gives it a non-zero moment arm there, and prints the figures.
pub fn golden_fit(
    set: &MuscleSet,
    names: &[(&str, &str)],
    text: &str,
    poses: impl Fn(f64, f64, f64) -> [BodyPose; 4],
) -> GoldenFit {
    let m = set.len();
    let mut worst = vec![[0.0f64; 3]; m];
    let mut worst_len = vec![0.0f64; m];
    let mut sq = [(0.0f64, 0usize); 3];
    let mut rows = 0;
    for line in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let j = names
            .iter()
            .position(|n| n.1 == f[0])
            .unwrap_or_else(|| panic!("{}", f[0]));
        let v: Vec<f64> = f[1..].iter().map(|s| s.parse().unwrap()).collect();
        let p = poses(v[0], v[1], v[2]);
        let mut arms = vec![0.0; 3 * m];
        set.moment_arms(&p, &mut arms).unwrap();
        for i in 0..3 {
            let d = arms[i * m + j] - v[4 + i];
            assert_eq!(
                set.muscles[j].crosses(&set.joints[i]),
                v[4 + i].abs() > 1e-9,
                "{} joint {i}: {}",
                names[j].0,
                v[4 + i]
            );
            if v[4 + i].abs() > 1e-9 {
                sq[i].0 += d * d;
                sq[i].1 += 1;
            }
            worst[j][i] = worst[j][i].max(d.abs());
        }
        let l = set.muscles[j].path.length(&p).unwrap();
        worst_len[j] = worst_len[j].max(((l - v[3]) / v[3]).abs());
        rows += 1;
    }
    for j in 0..m {
        println!(
            "{:<18} max |Δr| hip {:.4} knee {:.4} ankle {:.4} m; max rel. length diff {:.3}",
            names[j].0, worst[j][0], worst[j][1], worst[j][2], worst_len[j]
        );
    }
    let rms = sq.map(|(s, n)| ((s / n as f64).sqrt(), n));
    for (i, jn) in ["hip", "knee", "ankle"].iter().enumerate() {
        let max = (0..m).map(|j| worst[j][i]).fold(0.0, f64::max);
        println!(
            "{jn}: RMS |Δr| {:.4} m over {} muscle-poses, max {:.4} m",
            rms[i].0, rms[i].1, max
        );
    }
    GoldenFit {
        rows,
        worst,
        worst_len,
        rms,
    }
}

/// `b` is `a` scaled by `force` (F_max) and `length` (l_opt, l_ts), and PCSA = F_max / 6·10⁵ Pa.
pub fn assert_scaled(a: &MuscleSet, b: &MuscleSet, force: f64, length: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.muscles.iter().zip(&b.muscles) {
        assert!((y.hill.max_isometric_force / x.hill.max_isometric_force - force).abs() < 1e-12);
        assert!((y.hill.optimal_fibre_length / x.hill.optimal_fibre_length - length).abs() < 1e-12);
        assert!((y.hill.tendon_slack_length / x.hill.tendon_slack_length - length).abs() < 1e-12);
        assert!((y.pcsa * 6e5 - y.hill.max_isometric_force).abs() < 1e-9);
        assert!((y.sigma_max - 6e5).abs() < 1e-6);
    }
}

/// Virtual power of a B column `col` (per body: F_x, F_y at the centre of mass, moment) on the
/// rigid body velocities `vels` (origin velocity, ω) with centres of mass `coms`:
/// Σ F·v_C + M ω, v_C = v_O + ω × (C − O).
pub fn virtual_power(col: &[f64], poses: &[BodyPose], coms: &[[f64; 2]], vels: &[BodyVel]) -> f64 {
    (0..vels.len())
        .map(|i| {
            let d = [
                coms[i][0] - poses[i].origin[0],
                coms[i][1] - poses[i].origin[1],
            ];
            let vc = [
                vels[i].origin[0] - vels[i].omega * d[1],
                vels[i].origin[1] + vels[i].omega * d[0],
            ];
            col[3 * i] * vc[0] + col[3 * i + 1] * vc[1] + col[3 * i + 2] * vels[i].omega
        })
        .sum()
}
