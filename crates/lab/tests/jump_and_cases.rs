//! The Motion Analysis vertical jump (Z up; plate 1 = left foot, plate 2 = right foot; its
//! right-foot markers RHEE / R.TO move with the shank), and constructed both-feet / neither /
//! event-disagreement cases on the Vicon walk.
use crate::common;
use common::*;
use myodyn_lab::feet::ContactSide;
use myodyn_lab::frame::{AxisSource, FrameOptions};
use myodyn_lab::mass::body_mass_from_file;

#[test]
fn jump_frame_and_plates_to_feet() {
    let Some(t) = load(JUMP) else { return };
    assert_eq!(t.preset.name, "Helen Hayes");
    let f = t.frame(&FrameOptions::default());
    assert_eq!(f.vertical_lab, [0.0, 0.0, 1.0]);
    // The subject does not travel: forward is the pelvis facing, and the right side points
    // along +x (plate 2, x 511..1009 mm, is the right foot's).
    assert_eq!(f.forward_source, AxisSource::PelvisFacing);
    assert!(f.right_lab[0] > 0.9, "{:?}", f.right_lab);
    assert_eq!(f.heading_change_deg, None);
    println!("jump: {}", f.describe());
    let r = t.feet(&f);
    assert_eq!(r.contacts.len(), 4, "{:?}", r.contacts);
    for c in &r.contacts {
        let want = if c.plate == 1 { ContactSide::Left } else { ContactSide::Right };
        assert_eq!(c.side, want, "{c:?}");
        assert!(c.confidence > 0.9, "{c:?}");
        println!(
            "  plate {} {:.3}..{:.3} s -> {:?} (left {:.3} m, right {:.3} m)",
            c.plate,
            c.start_s,
            c.end_s,
            c.side,
            c.distance_left_m.unwrap(),
            c.distance_right_m.unwrap()
        );
    }
    // Take-off 0.6917 s and landing 1.1833 s (the file's events) bound the flight.
    let last_push = r.contacts.iter().filter(|c| c.start_s < 0.5).map(|c| c.end_s).fold(0.0, f64::max);
    let first_land = r.contacts.iter().filter(|c| c.start_s > 0.5).map(|c| c.start_s).fold(9.0, f64::min);
    assert!((last_push - 0.6917).abs() < 0.03 && (first_land - 1.1833).abs() < 0.03, "{last_push} {first_land}");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // No mass stored in this file.
    let m = body_mass_from_file(&t.c3d, Some(&r));
    assert!(m.mass.is_none() && m.warnings.is_empty(), "{m:?}");
}

#[test]
fn jump_rotated_copy_is_assigned_alike() {
    let Some(t) = load(JUMP) else { return };
    let f0 = t.frame(&FrameOptions::default());
    let r0 = t.feet(&f0);
    let tq = t.rotated(mat_mul(rot_z(-90.0), Z_TO_Y_UP));
    let f = tq.frame(&FrameOptions::default());
    let expect = mat_mul(f0.rotation, transpose(mat_mul(rot_z(-90.0), Z_TO_Y_UP)));
    assert_mat_close(f.rotation, expect, 1e-9, "rotated copy");
    let r = tq.feet(&f);
    let sides = |r: &myodyn_lab::feet::FeetResult| r.contacts.iter().map(|c| (c.plate, c.side, c.samples)).collect::<Vec<_>>();
    assert_eq!(sides(&r), sides(&r0));
    let (mut a, mut b) = (r.right.clone(), r0.right.clone());
    a.rotate(&f);
    b.rotate(&f0);
    assert!(max_abs_diff(&a.force, &b.force) < 1e-9 && max_abs_diff(&a.cop, &b.cop) < 1e-12);
}

#[test]
fn walk_both_feet_on_the_plate_is_reported_not_used() {
    let Some(mut t) = load(WALK) else { return };
    // Put the right foot beside the left one (5 cm to its side) for the whole trial.
    for (l, r) in [("LHEE", "RHEE"), ("LTOE", "RTOE"), ("LANK", "RANK")] {
        let (il, ir) = (t.markers.index_of(l).unwrap(), t.markers.index_of(r).unwrap());
        let src = t.markers.positions[il].clone();
        t.markers.positions[ir] = src.iter().map(|p| [p[0] + 0.05, p[1], p[2]]).collect();
    }
    let f = t.frame(&FrameOptions::default());
    let r = t.feet(&f);
    assert_eq!(r.contacts[0].side, ContactSide::Both, "{:?}", r.contacts[0]);
    assert!(!r.contacts[0].used());
    assert!(r.left.contact.iter().chain(&r.right.contact).all(|&c| !c));
    let w: Vec<String> = r.warnings.iter().map(|w| w.to_string()).collect();
    assert!(w.iter().any(|w| w.contains("both feet") && w.contains("plate 1") && w.contains("frames 275..338")), "{w:?}");
    // The file's events still say left: that disagreement is reported too.
    assert!(w.iter().any(|w| w.contains("events say the left foot")), "{w:?}");
}

#[test]
fn walk_neither_foot_and_event_disagreement() {
    let Some(t) = load(WALK) else { return };
    // Feet markers moved 1 m sideways: the CoP is under neither foot.
    let mut tn = t.rotated(rot_z(0.0));
    for lab in ["LHEE", "LTOE", "LANK", "RHEE", "RTOE", "RANK"] {
        let i = tn.markers.index_of(lab).unwrap();
        for p in tn.markers.positions[i].iter_mut() {
            p[0] += 1.0;
        }
    }
    let f = tn.frame(&FrameOptions::default());
    let r = tn.feet(&f);
    assert_eq!(r.contacts[0].side, ContactSide::Neither);
    assert!(r.warnings.iter().any(|w| w.message.contains("neither foot")), "{:?}", r.warnings);
    // Events relabelled to the right side: the markers still say left, with a warning.
    let mut te = t.rotated(rot_z(0.0));
    for e in &mut te.c3d.events {
        if e.label == "Left-FP" {
            e.label = "Right-FP".into();
        }
        if e.label == "Foot Strike" && (e.time_s - 2.732).abs() < 0.01 {
            e.context = "Right".into();
        }
    }
    let f = te.frame(&FrameOptions::default());
    let r = te.feet(&f);
    assert_eq!(r.contacts[0].side, ContactSide::Left);
    assert!(r.warnings.iter().any(|w| w.message.contains("events say the right foot, the markers say Left")), "{:?}", r.warnings);
}
