//! The c3d.org Vicon walk (issue 13): Z-up lab, walking along −Y, one plate struck by the left
//! foot (event `Left-FP`), PROCESSING:Bodymass 77.625 kg, Plug-in Gait moments stored.
use crate::common;
use common::*;
use myodyn_lab::feet::ContactSide;
use myodyn_lab::frame::{resolve_lab_frame, AxisSource, AxisSpec, FrameOptions, FrameSource};
use myodyn_lab::mass::body_mass_from_file;
use myodyn_lab::presets::Side;
use myodyn_mocap::c3d::platform::PlatformOptions;

#[test]
fn walk_lab_frame_is_forward_minus_y_up_z() {
    let Some(t) = load(WALK) else { return };
    assert_eq!(t.preset.name, "CGM 2.4");
    let f = t.frame(&FrameOptions::default());
    assert_eq!(f.forward_lab, [0.0, -1.0, 0.0]);
    assert_eq!(f.vertical_lab, [0.0, 0.0, 1.0]);
    assert_eq!(f.right_lab, [-1.0, 0.0, 0.0]);
    assert_eq!(f.rotation, [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]]);
    assert_eq!((f.vertical_source, f.forward_source), (AxisSource::Plates, AxisSource::Progression));
    assert_eq!(f.source, FrameSource::Snapped);
    let h = f.heading_change_deg.expect("walking has a heading");
    assert!(h < 15.0, "heading change {h}");
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    println!("walk: {} ", f.describe());
}

#[test]
fn walk_explicit_axes_checked_against_the_data() {
    let Some(t) = load(WALK) else { return };
    let m = &t.markers;
    let opts = |v: &str, fw: &str| FrameOptions {
        vertical: AxisSpec::parse(v).unwrap(),
        forward: AxisSpec::parse(fw).unwrap(),
        ..FrameOptions::default()
    };
    // The data's own axes, explicitly: no warning.
    let f = resolve_lab_frame(m, &t.plates, Some(t.preset), &opts("+z", "-y")).unwrap();
    assert_eq!(f.source, FrameSource::Explicit);
    assert!(f.warnings.is_empty(), "{:?}", f.warnings);
    // vertical = +y on a Z-up file: used, with a warning naming both.
    let f = resolve_lab_frame(m, &t.plates, Some(t.preset), &opts("+y", "auto")).unwrap();
    assert_eq!(f.vertical_lab, [0.0, 1.0, 0.0]);
    let w = f.warnings.iter().find(|w| w.message.contains("vertical = +y")).expect("warning");
    assert!(w.message.contains("+z") && w.message.contains("90 deg"), "{w}");
    assert!(w.to_string().contains("Walking01.c3d"), "{w}");
    // forward = +x while walking along −y: a warning.
    let f = resolve_lab_frame(m, &t.plates, Some(t.preset), &opts("auto", "+x")).unwrap();
    assert_eq!(f.forward_lab, [1.0, 0.0, 0.0]);
    assert!(f.warnings.iter().any(|w| w.message.contains("forward = +x")), "{:?}", f.warnings);
    // Contradiction: forward parallel to vertical.
    let e = resolve_lab_frame(m, &t.plates, Some(t.preset), &opts("+z", "-z")).unwrap_err();
    assert!(e.message.contains("parallel") && e.message.contains("-z"), "{e}");
}

#[test]
fn walk_plate_goes_to_the_left_foot() {
    let Some(t) = load(WALK) else { return };
    let f = t.frame(&FrameOptions::default());
    let r = t.feet(&f);
    assert_eq!(r.contacts.len(), 1, "{:?}", r.contacts);
    let c = &r.contacts[0];
    assert_eq!((c.plate, c.side, c.event_side), (1, ContactSide::Left, Some(Side::Left)));
    assert!(c.confidence > 0.9 && c.distance_left_m.unwrap() < 0.02 && c.distance_right_m.unwrap() > 0.3, "{c:?}");
    // Starts within 10 ms of the file's left Foot Strike (2.732 s).
    assert!((c.start_s - 2.732).abs() < 0.01, "{c:?}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert!(r.right.contact.iter().all(|&x| !x) && r.right.force.iter().all(|f| *f == [0.0; 3]));
    // One plate: the left foot's reaction is the plate's, sample for sample, in the contact.
    let p = &t.plates[0].data;
    for s in c.samples.0..=c.samples.1 {
        assert!(r.left.contact[s]);
        assert_eq!(r.left.force[s], p.force[s]);
        assert_eq!(r.left.cop[s], p.cop[s]);
    }
    // At the marker frames: the reader's per-frame average (data_at_frames) inside the contact.
    let fp = myodyn_mocap::c3d::ForcePlatform::data_at_frames(
        &t.c3d.force_platforms().unwrap()[0],
        &t.c3d,
        &PlatformOptions::default(),
    )
    .unwrap();
    let lf = &r.left_at_frames;
    let (mut n, mut worst_f, mut worst_c) = (0, 0.0f64, 0.0f64);
    for k in 0..lf.time.len() {
        let all_in = (0..10).all(|j| r.left.contact.get(k * 10 + j).copied().unwrap_or(false));
        if !all_in {
            continue;
        }
        n += 1;
        for d in 0..3 {
            worst_f = worst_f.max((lf.force[k][d] - fp.force[k][d]).abs());
            worst_c = worst_c.max((lf.cop[k][d] - fp.cop[k][d]).abs());
        }
    }
    assert!(n > 55, "{n} frames fully in contact");
    assert!(worst_f < 1e-9 && worst_c < 1e-9, "force {worst_f} N, CoP {worst_c} m");
}

#[test]
fn walk_body_mass_from_processing_then_from_normalised_grf() {
    let Some(t) = load(WALK) else { return };
    let f = t.frame(&FrameOptions::default());
    let feet = t.feet(&f);
    let m = body_mass_from_file(&t.c3d, Some(&feet));
    let mass = m.mass.expect("mass");
    assert_eq!((mass.kg, mass.source.as_str()), (77.625, "PROCESSING:Bodymass"));
    assert!(m.warnings.is_empty(), "{:?}", m.warnings);
    // Without the parameter: |left plate force| / |LGroundReactionForce| (N/kg).
    let mut c = t.c3d.clone();
    c.parameters.params.retain(|p| !p.name.eq_ignore_ascii_case("Bodymass"));
    let m = body_mass_from_file(&c, Some(&feet)).mass.expect("mass from GRF");
    assert_eq!(m.source, "LGroundReactionForce vs plate");
    assert!((m.kg - 77.625).abs() / 77.625 < 0.01 && m.n_frames > 40, "{m:?}");
    println!("mass from LGroundReactionForce: {:.3} kg over {} frames", m.kg, m.n_frames);
    assert!(body_mass_from_file(&c, None).mass.is_none());
    // Without the normalised GRF too: Plug-in Gait's normalised ankle force (N/kg) against the
    // left plate, an estimate that says so
    let (kg, n, spread, _) = myodyn_lab::mass::from_normalised_ankle_force(&c, &feet, myodyn_lab::presets::Side::Left).expect("LAnkleForce");
    println!("mass from LAnkleForce: {kg:.3} kg over {n} frames (spread {:.3})", spread);
    assert!((kg - 77.625).abs() / 77.625 < 0.02 && n > 20 && spread < 0.10, "{kg} {n} {spread}");
    for p in c.point_labels.iter_mut().chain(c.point_file_labels.iter_mut()) {
        if p.contains("GroundReactionForce") {
            *p = p.replace("GroundReactionForce", "GRF_renamed");
        }
    }
    let m = body_mass_from_file(&c, Some(&feet));
    let mass = m.mass.expect("mass from the ankle force");
    assert!(mass.source.contains("AnkleForce") && (mass.kg - kg).abs() < 1e-9, "{mass:?}");
    assert!(m.warnings.iter().any(|w| w.to_string().contains("estimated")), "{:?}", m.warnings);
}

/// The same walk in turned labs: walking along +X, −X, +Y, and in a Y-up lab.
#[test]
fn walk_rotated_copies_give_the_same_frame_and_forces() {
    let Some(t) = load(WALK) else { return };
    let f0 = t.frame(&FrameOptions::default());
    let r0 = t.feet(&f0);
    let mut left0 = r0.left_at_frames.clone();
    left0.rotate(&f0);
    for (name, q) in [
        ("along +x", rot_z(90.0)),
        ("along +y", rot_z(180.0)),
        ("along -x", rot_z(270.0)),
        ("y-up", Z_TO_Y_UP),
        ("y-up, along +x", mat_mul(rot_z(90.0), Z_TO_Y_UP)),
    ] {
        let tq = t.rotated(q);
        let f = tq.frame(&FrameOptions::default());
        // R_q = R_0 Qᵀ: the analysis frame is the same.
        let expect = mat_mul(f0.rotation, transpose(q));
        assert_mat_close(f.rotation, expect, 1e-12, name);
        assert_eq!(f.source, FrameSource::Snapped, "{name}");
        let r = tq.feet(&f);
        assert_eq!(r.contacts.len(), 1);
        assert_eq!(r.contacts[0].side, ContactSide::Left, "{name}");
        assert_eq!(r.contacts[0].samples, r0.contacts[0].samples, "{name}");
        let mut left = r.left_at_frames.clone();
        left.rotate(&f);
        let df = max_abs_diff(&left.force, &left0.force);
        let dc = max_abs_diff(&left.cop, &left0.cop);
        let dt = max_abs_diff(&left.free_moment, &left0.free_moment);
        assert!(df < 1e-9 && dc < 1e-12 && dt < 1e-9, "{name}: force {df}, CoP {dc}, free moment {dt}");
    }
}

/// Diagonal walking (30° and 45° off the lab axes): without snapping the frame turns with the
/// lab exactly; with the default snapping the original is snapped (its raw heading is 0.13° off
/// −y) and the diagonal copy is not, so the two agree to that fraction of a degree.
#[test]
fn walk_diagonal_copies() {
    let Some(t) = load(WALK) else { return };
    let no_snap = FrameOptions { snap_deg: 0.0, ..FrameOptions::default() };
    let f0 = t.frame(&no_snap);
    let r0 = t.feet(&f0);
    let mut left0 = r0.left_at_frames.clone();
    left0.rotate(&f0);
    for deg in [30.0, 45.0, -135.0] {
        let tq = t.rotated(rot_z(deg));
        let f = tq.frame(&no_snap);
        let expect = mat_mul(f0.rotation, transpose(rot_z(deg)));
        assert_mat_close(f.rotation, expect, 1e-12, &format!("{deg} deg"));
        let r = tq.feet(&f);
        assert_eq!(r.contacts[0].side, ContactSide::Left);
        let mut left = r.left_at_frames.clone();
        left.rotate(&f);
        assert!(max_abs_diff(&left.force, &left0.force) < 1e-9);
        assert!(max_abs_diff(&left.cop, &left0.cop) < 1e-12);
        // Default options: the snapped original and the unsnapped diagonal differ by < 2°.
        let fd = tq.frame(&FrameOptions::default());
        let snapped = t.frame(&FrameOptions::default());
        let fwd_expect = {
            let q = rot_z(deg);
            let v = snapped.forward_lab;
            [q[0][0] * v[0] + q[0][1] * v[1], q[1][0] * v[0] + q[1][1] * v[1], 0.0]
        };
        let cosang: f64 = (0..3).map(|k| fd.forward_lab[k] * fwd_expect[k]).sum();
        assert!(cosang.clamp(-1.0, 1.0).acos().to_degrees() < 2.0, "{deg}: {:?}", fd.forward_lab);
        assert_eq!(fd.source, FrameSource::Auto);
    }
}

/// Markers lost (NaN, as the fixed C3D reader will give for implausible samples): the frame
/// and the assignment do not change.
#[test]
fn walk_robust_to_nan_markers() {
    let Some(mut t) = load(WALK) else { return };
    let f0 = t.frame(&FrameOptions::default());
    let c0 = t.feet(&f0).contacts[0].clone();
    for lab in ["LHEE", "LASI", "RPSI", "RTOE"] {
        let i = t.markers.index_of(lab).unwrap();
        for k in (0..t.markers.n_frames()).step_by(3) {
            t.markers.positions[i][k] = [f64::NAN; 3];
        }
    }
    let i = t.markers.index_of("LTOE").unwrap();
    for k in 220..240 {
        t.markers.positions[i][k] = [f64::NAN; 3];
    }
    let f = t.frame(&FrameOptions::default());
    assert_eq!(f.rotation, f0.rotation);
    let r = t.feet(&f);
    assert_eq!(r.contacts.len(), 1);
    assert_eq!((r.contacts[0].side, r.contacts[0].samples), (ContactSide::Left, c0.samples));
}

/// The walk bent into a 40° turn (markers of frame k turned about the vertical through the
/// pelvis start by 40°·k/n): the heading check warns, naming the frames; a short window
/// inside the turn does not.
#[test]
fn walk_turning_gives_a_heading_warning() {
    let Some(mut t) = load(WALK) else { return };
    let n = t.markers.n_frames();
    let c = t.markers.positions[t.markers.index_of("LASI").unwrap()][0];
    for tr in &mut t.markers.positions {
        for (k, p) in tr.iter_mut().enumerate() {
            let q = rot_z(40.0 * k as f64 / n as f64);
            let v = [p[0] - c[0], p[1] - c[1], p[2]];
            *p = [c[0] + q[0][0] * v[0] + q[0][1] * v[1], c[1] + q[1][0] * v[0] + q[1][1] * v[1], v[2]];
        }
    }
    let f = t.frame(&FrameOptions::default());
    let h = f.heading_change_deg.unwrap();
    assert!(h > 25.0, "{h}");
    let w = f.warnings.iter().find(|w| w.check == "heading").expect("heading warning");
    assert!(w.frames.is_some() && w.message.contains("turns by"), "{w}");
    let (t0, t1) = (t.markers.time[200], t.markers.time[280]);
    let f = t.frame(&FrameOptions { window_s: Some((t0, t1)), ..FrameOptions::default() });
    assert!(f.warnings.iter().all(|w| w.check != "heading"), "{:?}", f.warnings);
}
