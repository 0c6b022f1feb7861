//! Muscle-tendon lengths and moment arms of Rajagopal2016 (80 muscles, 40 WrapCylinders,
//! 46 PathWraps) against OpenSim 4.6 on 12 poses (golden from `tools/golden/osim_paths.py`),
//! and moment arms of wrapped paths against central differences of myodyn's own length.
use myodyn_osim::{Dynamics, MuscleAnalysis, OsimModel, PathGeometry};
use std::collections::HashMap;
use std::path::PathBuf;

const RAJAGOPAL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../../shared/data/opensim-models/Models/Rajagopal/Rajagopal2016.osim"
);

/// Rajagopal2016 as it is (its wrist `UniversalJoint`s are supported).
fn rajagopal() -> Option<OsimModel> {
    let Ok(xml) = std::fs::read_to_string(RAJAGOPAL) else {
        println!("SKIPPED (data absent): {RAJAGOPAL}");
        return None;
    };
    // the wrists are UniversalJoints, supported since the joints work (no welding needed)
    Some(OsimModel::from_str_named(&xml, RAJAGOPAL).unwrap())
}

fn golden(name: &str) -> Vec<Vec<String>> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden")).join(name);
    std::fs::read_to_string(&p)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// The golden poses as myodyn coordinate vectors (coordinates absent from the model skipped).
fn poses(model: &OsimModel) -> Vec<Vec<f64>> {
    poses_of(model, "osim_paths")
}

fn poses_of(model: &OsimModel, stem: &str) -> Vec<Vec<f64>> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden")).join(format!("{stem}_poses.csv"));
    let text = std::fs::read_to_string(p).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let names: Vec<&str> = lines.next().unwrap().split(',').skip(1).collect();
    lines
        .map(|l| {
            let mut q = model.default_q();
            for (n, v) in names.iter().zip(l.split(',').skip(1)) {
                if let Some(c) = model.coordinate_index(n) {
                    q[c] = v.parse().unwrap();
                }
            }
            q
        })
        .collect()
}

/// Compares every muscle's length and moment arms at the golden poses `stem` with OpenSim's.
fn compare_with_opensim(model: &OsimModel, stem: &str) {
    let model = model.clone();
    let qs = poses_of(&model, stem);
    let mut dynm = Dynamics::new(&model);
    let mut geo = PathGeometry::new(&model);
    let zero = vec![0.0; model.coordinates.len()];
    let mut lengths = Vec::new();
    let mut arms = Vec::new();
    for q in &qs {
        dynm.kinematics(q, &zero, &zero);
        geo.update(&dynm, q, &zero).unwrap();
        lengths.push(geo.length.clone());
        arms.push(geo.moment_arm.clone());
    }
    let mi: HashMap<&str, usize> = model.muscles.iter().enumerate().map(|(i, m)| (m.name.as_str(), i)).collect();
    let mut seen: HashMap<(usize, usize, usize), f64> = HashMap::new();
    let (mut worst_l, mut worst_r) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut worst_off = 0.0f64;
    for row in golden(&format!("{stem}.csv")) {
        let k: usize = row[0].parse().unwrap();
        let m = mi[row[1].as_str()];
        let v: f64 = row[3].parse().unwrap();
        if row[2] == "length" {
            let e = (lengths[k][m] - v).abs();
            if e > worst_l.0 {
                worst_l = (e, format!("pose {k} {}: myodyn {} OpenSim {v}", row[1], lengths[k][m]));
            }
            continue;
        }
        let c = model.coordinate_index(&row[2]).unwrap();
        // OpenSim's knee moment arm includes the coupled patellar coordinate (beta = knee).
        let mut r = arms[k][m][c];
        if let Some(b) = model.coordinate_index(&format!("{}_beta", row[2])) {
            r += arms[k][m][b];
        }
        seen.insert((k, m, c), v);
        let e = (r - v).abs();
        // Where the muscle does not span the coordinate the true moment arm is 0; OpenSim's
        // gastrocnemii (two wraps) show artifacts there up to 4e-4 m (its tangent points' ground
        // positions are cached from an earlier pass), which myodyn reproduces only to 2e-4 m.
        let spans = v.abs() > 1e-3;
        if !spans {
            worst_off = worst_off.max(e);
            continue;
        }
        if e > worst_r.0 {
            worst_r = (e, format!("pose {k} {} {}: myodyn {r} OpenSim {v}", row[1], row[2]));
        }
    }
    println!("worst length error {:.3e} m ({})", worst_l.0, worst_l.1);
    println!("worst moment-arm error {:.3e} m ({})", worst_r.0, worst_r.1);
    println!("worst moment-arm error where |r| < 1 mm: {worst_off:.3e} m");
    assert!(worst_l.0 < 1e-9, "{}", worst_l.1);
    assert!(worst_r.0 < 1e-6, "{}", worst_r.1);
    assert!(worst_off < 2e-4, "{worst_off}");
    // Every moment arm OpenSim left out (|r| < 1e-9) is ~0 in myodyn too.
    for (k, a) in arms.iter().enumerate() {
        for (m, row) in a.iter().enumerate() {
            for (c, r) in row.iter().enumerate() {
                let name = &model.coordinates[c].name;
                // The coordinates the golden asked OpenSim about (see tools/golden/osim_paths.py).
                let limb = (name.ends_with("_r") || name.ends_with("_l"))
                    && !["arm", "elbow", "pro_sup", "wrist"].iter().any(|p| name.starts_with(p));
                let asked = limb || name.starts_with("lumbar") || name == "pelvis_tilt";
                if asked && !seen.contains_key(&(k, m, c)) {
                    assert!(r.abs() < 1e-6, "pose {k} {} {name}: myodyn {r}, OpenSim < 1e-9", model.muscles[m].name);
                }
            }
        }
    }
}

#[test]
fn rajagopal_lengths_and_moment_arms_match_opensim() {
    let Some(model) = rajagopal() else { return };
    assert_eq!(model.wrap_objects.len(), 40);
    assert_eq!(model.muscles.iter().map(|m| m.wraps.len()).sum::<usize>(), 46);
    compare_with_opensim(&model, "osim_paths");
}

/// gait2392 (Thelen muscles): no wrap objects, but ConditionalPathPoints and MovingPathPoints.
#[test]
fn gait2392_lengths_and_moment_arms_match_opensim() {
    let p = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/opensim-models/Models/Gait2392_Simbody/gait2392_thelen2003muscle.osim");
    if !std::path::Path::new(p).exists() {
        println!("SKIPPED (data absent): {p}");
        return;
    }
    let model = OsimModel::from_file(p).unwrap();
    compare_with_opensim(&model, "osim_paths_gait2392");
}

/// Moment arms of wrapped paths against central differences of the length (h = 1e-6 rad).
/// OpenSim's tangent points are not exactly those of the shortest path (its slide along the
/// cylinder is a construction, and with two wraps stops within 0.1°), so `r = Jᵀf` and
/// `−∂L/∂q` differ slightly; this bounds the difference.
#[test]
fn wrapped_moment_arms_match_length_derivatives() {
    let Some(model) = rajagopal() else { return };
    let qs = poses(&model);
    let mut dynm = Dynamics::new(&model);
    let mut geo = PathGeometry::new(&model);
    let zero = vec![0.0; model.coordinates.len()];
    let t = std::time::Instant::now();
    for q in qs.iter().cycle().take(600) {
        dynm.kinematics(q, &zero, &zero);
        geo.update(&dynm, q, &zero).unwrap();
    }
    println!("kinematics + 80 muscle paths (46 wraps): {:.1} µs per frame", t.elapsed().as_secs_f64() / 600.0 * 1e6);
    let (mut worst_single, mut worst_multi) = ((0.0f64, String::new()), (0.0f64, String::new()));
    let mut n = 0;
    let mut errs: [Vec<f64>; 2] = [vec![], vec![]];
    for q in &qs {
        dynm.kinematics(q, &zero, &zero);
        geo.update(&dynm, q, &zero).unwrap();
        let arms = geo.moment_arm.clone();
        for (c, coord) in model.coordinates.iter().enumerate() {
            if coord.joint == 0 || coord.name.contains("beta") {
                continue;
            }
            let h = 1e-6;
            let mut lq = [vec![], vec![]];
            for (s, sign) in [(0, 1.0), (1, -1.0)] {
                let mut qq = q.clone();
                qq[c] += sign * h;
                dynm.kinematics(&qq, &zero, &zero);
                geo.update(&dynm, &qq, &zero).unwrap();
                lq[s] = geo.length.clone();
            }
            for (m, mus) in model.muscles.iter().enumerate() {
                if mus.wraps.is_empty() || arms[m][c].abs() < 1e-3 {
                    continue;
                }
                let fd = -(lq[0][m] - lq[1][m]) / (2.0 * h);
                let e = (arms[m][c] - fd).abs();
                n += 1;
                errs[(mus.wraps.len() > 1) as usize].push(e);
                let w = if mus.wraps.len() == 1 { &mut worst_single } else { &mut worst_multi };
                if e > w.0 {
                    *w = (e, format!("{} {}: Jᵀf {} −dL/dq {fd}", mus.name, coord.name, arms[m][c]));
                }
            }
        }
    }
    println!("{n} wrapped (muscle, coordinate, pose) moment arms");
    println!("one wrap: worst |r + dL/dq| {:.3e} m ({})", worst_single.0, worst_single.1);
    println!("two wraps: worst |r + dL/dq| {:.3e} m ({})", worst_multi.0, worst_multi.1);
    for (i, e) in errs.iter_mut().enumerate() {
        e.sort_by(f64::total_cmp);
        let pct = |p: f64| e[((e.len() - 1) as f64 * p) as usize];
        println!("{} wrap(s): {} values, median {:.2e} m, 90 % {:.2e} m, 99 % {:.2e} m", i + 1, e.len(), pct(0.5), pct(0.9), pct(0.99));
        assert!(pct(0.5) < 1e-5 && pct(0.9) < 5e-4, "{} wrap(s)", i + 1);
    }
    assert!(worst_single.0 < 2e-3, "{}", worst_single.1);
}

/// A pendulum (`PinJoint` about z at the origin) with a muscle from ground over a cylinder
/// coaxial with the pin: wherever it wraps, the moment arm is the radius exactly and the length
/// is the two tangents plus the arc.
fn pendulum(wraps: &str, objects: &str) -> OsimModel {
    OsimModel::from_str_named(&pendulum_xml(wraps, objects), "pendulum.osim").unwrap()
}

fn pendulum_xml(wraps: &str, objects: &str) -> String {
    format!(
        r#"<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="pendulum">
<Ground name="ground"><WrapObjectSet><objects>{objects}</objects></WrapObjectSet></Ground>
<BodySet><objects><Body name="arm"><mass>1</mass><mass_center>0.1 0 0</mass_center><inertia>0.01 0.01 0.01 0 0 0</inertia></Body></objects></BodySet>
<JointSet><objects><PinJoint name="pin"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/arm</socket_child_frame>
<coordinates><Coordinate name="q"><default_value>0</default_value><range>-3 3</range></Coordinate></coordinates></PinJoint></objects></JointSet>
<ForceSet><objects><Thelen2003Muscle name="m"><GeometryPath name="path"><PathPointSet><objects>
<PathPoint name="o"><socket_parent_frame>/ground</socket_parent_frame><location>-0.2 0.03 0</location></PathPoint>
<PathPoint name="i"><socket_parent_frame>/bodyset/arm</socket_parent_frame><location>0.2 0.03 0</location></PathPoint>
</objects></PathPointSet><PathWrapSet><objects>{wraps}</objects></PathWrapSet></GeometryPath>
<max_isometric_force>100</max_isometric_force><optimal_fiber_length>0.1</optimal_fiber_length><tendon_slack_length>0.1</tendon_slack_length>
</Thelen2003Muscle></objects></ForceSet></Model></OpenSimDocument>"#
    )
}

const CYL: &str = r#"<WrapCylinder name="cyl"><radius>0.05</radius><length>0.2</length><quadrant>all</quadrant></WrapCylinder>"#;

#[test]
fn coaxial_cylinder_moment_arm_is_its_radius() {
    let m = pendulum(r#"<PathWrap name="pw"><wrap_object>cyl</wrap_object><method>hybrid</method><range>-1 -1</range></PathWrap>"#, CYL);
    let mut d = Dynamics::new(&m);
    let mut g = PathGeometry::new(&m);
    let r = 0.05f64;
    let (p1, d1) = (nalgebra::Vector2::new(-0.2, 0.03), (0.2f64 * 0.2 + 0.03 * 0.03).sqrt());
    let mut wrapped = 0;
    for k in 0..=40 {
        let q = -1.0 + 0.05 * k as f64;
        d.kinematics(&[q], &[1.0], &[0.0]);
        g.update(&d, &[q], &[1.0]).unwrap();
        // Insertion in ground; the line crosses the circle when its distance to the origin < r.
        let p2 = nalgebra::Rotation2::new(q) * nalgebra::Vector2::new(0.2, 0.03);
        let line_dist = (p1.x * p2.y - p1.y * p2.x).abs() / (p2 - p1).norm();
        if line_dist < r && p1.dot(&p2) < 0.0 {
            wrapped += 1;
            // Round the side of the origin the straight line passes: the angle p1–O–p2 less
            // the two tangency angles; rotating p2 away from p1 lengthens it at R per radian.
            let arc = p1.angle(&p2) - 2.0 * (r / d1).acos();
            let exact = 2.0 * (d1 * d1 - r * r).sqrt() + r * arc;
            let side = if p1.perp(&p2) < 0.0 { 1.0 } else { -1.0 };
            assert!((g.length[0] - exact).abs() < 1e-12, "q {q}: {} vs {exact}", g.length[0]);
            assert!((g.moment_arm[0][0] - side * r).abs() < 1e-12, "q {q}: moment arm {}", g.moment_arm[0][0]);
            assert!((g.speed[0] + side * r).abs() < 1e-12, "q {q}: speed {}", g.speed[0]);
        } else {
            assert!((g.length[0] - (p2 - p1).norm()).abs() < 1e-12, "q {q}: no wrap expected");
        }
    }
    assert!(wrapped > 5 && wrapped < 41, "{wrapped}");
    // `range` 2..2 leaves no segment to wrap; an inactive object does not wrap either.
    for m in [
        pendulum(r#"<PathWrap name="pw"><wrap_object>cyl</wrap_object><range>2 2</range></PathWrap>"#, CYL),
        pendulum(r#"<PathWrap name="pw"><wrap_object>cyl</wrap_object></PathWrap>"#, &CYL.replace("<quadrant>", "<active>false</active><quadrant>")),
    ] {
        let mut d = Dynamics::new(&m);
        let mut g = PathGeometry::new(&m);
        d.kinematics(&[0.0], &[0.0], &[0.0]);
        g.update(&d, &[0.0], &[0.0]).unwrap();
        assert!((g.length[0] - 0.4).abs() < 1e-12, "{}", g.length[0]);
    }
}

#[test]
fn unsupported_wrap_objects_are_refused_by_name() {
    let ell = r#"<WrapTorus name="ell"><inner_radius>0.01</inner_radius><outer_radius>0.05</outer_radius></WrapTorus>"#;
    let m = pendulum(r#"<PathWrap name="pw"><wrap_object>ell</wrap_object></PathWrap>"#, ell);
    assert!(m.warnings.iter().any(|w| w.element == "WrapTorus" && w.name == "ell"), "{:?}", m.warnings);
    let mut d = Dynamics::new(&m);
    let mut g = PathGeometry::new(&m);
    d.kinematics(&[0.0], &[0.0], &[0.0]);
    let e = g.update(&d, &[0.0], &[0.0]).unwrap_err().to_string();
    assert!(e.contains("<WrapTorus>") && e.contains("not supported") && e.contains("'ell'") && e.contains("'m'"), "{e}");
    // A PathWrap naming no wrap object, a bad quadrant and a bad method are errors.
    let cases = [
        (pendulum_err(r#"<PathWrap name="pw"><wrap_object>nothing</wrap_object></PathWrap>"#, CYL), "nothing"),
        (pendulum_err(r#"<PathWrap name="pw"><wrap_object>cyl</wrap_object><method>spiral</method></PathWrap>"#, CYL), "spiral"),
        (pendulum_err("", &CYL.replace("all", "up")), "'up'"),
        (pendulum_err(r#"<PathWrap name="pw"><wrap_object>cyl</wrap_object><range>1</range></PathWrap>"#, CYL), "range"),
    ];
    for (e, what) in cases {
        assert!(e.contains(what) && e.contains("pendulum.osim"), "{e}");
    }
}

fn pendulum_err(wraps: &str, objects: &str) -> String {
    OsimModel::from_str_named(&pendulum_xml(wraps, objects), "pendulum.osim").unwrap_err().to_string()
}

/// The MuscleAnalysis API over the golden poses taken as frames: lengths as OpenSim's
/// `getLength`, speeds as central differences of the length along a motion, size errors.
#[test]
fn muscle_analysis_matches_opensim_lengths_and_its_own_derivatives() {
    let Some(model) = rajagopal() else { return };
    let qs = poses(&model);
    let nc = model.coordinates.len();
    let nf = qs.len();
    let time: Vec<f64> = (0..nf).map(|k| 0.01 * k as f64).collect();
    let q: Vec<Vec<f64>> = (0..nc).map(|c| qs.iter().map(|p| p[c]).collect()).collect();
    // Speeds: a fixed pattern on every coordinate but the ground translations.
    let u: Vec<Vec<f64>> = (0..nc).map(|c| (0..nf).map(|k| 0.3 * ((c * 7 + k * 3) as f64).sin()).collect()).collect();
    let ma = MuscleAnalysis::run(&model, &time, &q, Some(&u)).unwrap();
    let mi: HashMap<&str, usize> = ma.muscles.iter().enumerate().map(|(i, m)| (m.as_str(), i)).collect();
    let mut worst = 0.0f64;
    for row in golden("osim_paths.csv").iter().filter(|r| r[2] == "length") {
        let k: usize = row[0].parse().unwrap();
        worst = worst.max((ma.length[mi[row[1].as_str()]][k] - row[3].parse::<f64>().unwrap()).abs());
    }
    println!("MuscleAnalysis worst length error vs OpenSim {worst:.2e} m");
    assert!(worst < 1e-9);
    // Lengthening speed = dL/dt along q + t·u (central difference, h = 1e-6 s).
    let h = 1e-6;
    let step = |s: f64| -> Vec<Vec<f64>> { (0..nc).map(|c| (0..nf).map(|k| q[c][k] + s * u[c][k]).collect()).collect() };
    let (ap, am) = (MuscleAnalysis::run(&model, &time, &step(h), None).unwrap(), MuscleAnalysis::run(&model, &time, &step(-h), None).unwrap());
    let mut worst_v = (0.0f64, String::new());
    let mut worst_plain = 0.0f64;
    for m in 0..ma.muscles.len() {
        // The two-wrap gastrocnemii are left out: OpenSim's (reproduced) iteration makes their
        // length only piecewise smooth.
        if model.muscles[m].wraps.len() > 1 {
            continue;
        }
        for k in 0..nf {
            let fd = (ap.length[m][k] - am.length[m][k]) / (2.0 * h);
            let e = (ma.speed[m][k] - fd).abs();
            if model.muscles[m].wraps.is_empty() {
                worst_plain = worst_plain.max(e);
            }
            if e > worst_v.0 {
                worst_v = (e, format!("{} frame {k}: {} vs {fd}", ma.muscles[m], ma.speed[m][k]));
            }
        }
    }
    println!("worst |speed − dL/dt| {:.2e} m/s ({}); unwrapped muscles {worst_plain:.2e} m/s", worst_v.0, worst_v.1);
    // OpenSim's speed is the tension-weighted sum over the straight segments (tangent points
    // held on their body), like its moment arm; it differs from dL/dt where the tangent points
    // are not those of the shortest path (see `wrapped_moment_arms_match_length_derivatives`).
    assert!(worst_plain < 1e-7, "{worst_plain}");
    assert!(worst_v.0 < 1e-3, "{}", worst_v.1);
    let spanned = ma.spanned(1e-6);
    let knee = model.coordinate_index("knee_angle_r").unwrap();
    assert!(spanned.contains(&(mi["vasint_r"], knee)) && !spanned.contains(&(mi["vasint_l"], knee)));
    // Size mismatches are errors naming what differs.
    let e = MuscleAnalysis::run(&model, &time[..3], &q, None).unwrap_err().to_string();
    assert!(e.contains("frames") && e.contains("time has 3"), "{e}");
    let e = MuscleAnalysis::run(&model, &time, &q[..5], None).unwrap_err().to_string();
    assert!(e.contains("coordinate columns"), "{e}");
}

/// The hand-written fixture of `tools/golden/osim_wrap_fixture.py` (spheres with quadrants all
/// and −y, cylinders with +x and all, one muscle over a sphere and a cylinder) against OpenSim.
#[test]
fn wrap_fixture_matches_opensim() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden"));
    let model = OsimModel::from_file(dir.join("wrap_fixture.osim")).unwrap();
    let mut d = Dynamics::new(&model);
    let mut g = PathGeometry::new(&model);
    let mut worst: std::collections::BTreeMap<String, (f64, f64, usize)> = Default::default();
    let (mut wrapped, mut rows) = (0, 0);
    for row in golden("osim_wrap_fixture.csv") {
        let q: f64 = row[0].parse().unwrap();
        let m = model.muscles.iter().position(|x| x.name == row[1]).unwrap();
        let (l, r): (f64, f64) = (row[2].parse().unwrap(), row[3].parse().unwrap());
        d.kinematics(&[q], &[0.0], &[0.0]);
        g.update(&d, &[q], &[0.0]).unwrap();
        let w = worst.entry(row[1].clone()).or_insert((0.0, 0.0, 0));
        w.0 = w.0.max((g.length[m] - l).abs());
        w.1 = w.1.max((g.moment_arm[m][0] - r).abs());
        // Wrapped where the path is longer than the straight line between its ends.
        let p = &model.muscles[m].path;
        let a = d.bodies[p[0].body].point(&p[0].location);
        let b = d.bodies[p[1].body].point(&p[1].location);
        let is_wrapped = (l - (b - a).norm()).abs() > 1e-9;
        wrapped += is_wrapped as usize;
        w.2 += is_wrapped as usize;
        rows += 1;
    }
    println!("{wrapped} of {rows} (q, muscle) wrapped");
    for (k, (el, er, n)) in &worst {
        println!("{k}: wrapped at {n} of 61 poses, max |ΔL| {el:.2e} m, max |Δr| {er:.2e} m");
    }
    assert!(wrapped < rows, "{wrapped} of {rows}");
    for (k, (el, er, n)) in &worst {
        assert!(*el < 1e-9 && *er < 1e-9, "{k}: {el} {er}");
        assert!(*n >= 5, "{k} wraps at only {n} poses");
    }
}

/// The WrapEllipsoid fixture of `tools/golden/osim_wrap_ellipsoid.py` (quadrants all, −y, +z;
/// methods hybrid, midpoint, axial; an ellipsoid on the moving body; an ellipsoid and a cylinder
/// on one path; three wraps and a via point on the arm) against OpenSim 4.6: lengths to 1e-9 m at
/// every pose, each muscle wrapped at several poses; moment arms against OpenSim's
/// MomentArmSolver (no force along a segment whose ends share a body) and its lengthening speed.
#[test]
fn wrap_ellipsoid_fixture_matches_opensim() {
    let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden"));
    let model = OsimModel::from_file(dir.join("wrap_ellipsoid.osim")).unwrap();
    let mut d = Dynamics::new(&model);
    let mut g = PathGeometry::new(&model);
    // muscle -> (max |ΔL|, max |Δr| vs MomentArmSolver, max |Δr| vs −speed, poses wrapped,
    // max |Δ lengthening speed| at q̇ = 1)
    let mut worst: std::collections::BTreeMap<String, (f64, f64, f64, usize, f64)> = Default::default();
    for row in golden("osim_wrap_ellipsoid.csv") {
        let q: f64 = row[0].parse().unwrap();
        let m = model.muscles.iter().position(|x| x.name == row[1]).unwrap();
        let (l, r, rs): (f64, f64, f64) = (row[2].parse().unwrap(), row[3].parse().unwrap(), row[4].parse().unwrap());
        d.kinematics(&[q], &[1.0], &[0.0]);
        g.update(&d, &[q], &[1.0]).unwrap();
        let w = worst.entry(row[1].clone()).or_insert((0.0, 0.0, 0.0, 0, 0.0));
        w.4 = w.4.max((g.speed[m] + rs).abs());
        w.0 = w.0.max((g.length[m] - l).abs());
        w.1 = w.1.max((g.moment_arm[m][0] - r).abs());
        // OpenSim's lengthening speed also sums along segments whose ends share a body, with
        // its cached ground positions, which lag a tangent point's final place after the
        // multi-wrap passes (m_three): compared only where its two routes agree.
        if (r - rs).abs() < 1e-9 {
            w.2 = w.2.max((g.moment_arm[m][0] - rs).abs());
        }
        // Wrapped where the path is longer than the polyline through its points.
        let p = &model.muscles[m].path;
        let at = |i: usize| d.bodies[p[i].body].point(&p[i].location);
        let straight: f64 = (1..p.len()).map(|i| (at(i) - at(i - 1)).norm()).sum();
        w.3 += ((l - straight).abs() > 1e-9) as usize;
    }
    for (k, (el, er, es, n, ev)) in &worst {
        println!("{k}: wrapped at {n} of 121 poses, max |ΔL| {el:.2e} m, max |Δr| {er:.2e} m (MomentArmSolver), {es:.2e} m (−speed); speed {ev:.2e} m/s");
    }
    assert_eq!(worst.len(), 8);
    for (k, (el, er, es, n, ev)) in &worst {
        assert!(*el < 1e-9 && *er < 1e-9 && *es < 1e-9 && *ev < 1e-9, "{k}: length {el}, moment arm {er} / {es}, speed {ev}");
        assert!(*n >= 5, "{k} wraps at {n} poses");
        assert!(*n < 121 || k == "m_three", "{k} wraps at every pose: no transition tested");
    }
}
