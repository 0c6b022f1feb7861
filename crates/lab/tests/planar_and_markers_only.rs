//! Labs already in the analysis axes (Winter's walk, the ISB running benchmark: x forward,
//! y up, planar) keep them exactly; without plates the vertical comes from the markers.
use crate::common;
use common::*;
use myodyn_lab::frame::{resolve_lab_frame, AxisSource, FrameOptions, FrameSource};
use myodyn_lab::presets::{best_preset, PLANAR_RIGHT_LEG};

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[test]
fn winter_and_isb_do_not_move() {
    for rel in ["winter-gait/walk.trc", "isb-running/running.trc"] {
        let Some(p) = data(rel) else { continue };
        let m = myodyn_mocap::trc::read(&p).unwrap();
        let preset = best_preset(&m.labels);
        assert_eq!(preset, Some(&PLANAR_RIGHT_LEG), "{rel}");
        let f = resolve_lab_frame(&m, &[], preset, &FrameOptions::default()).unwrap();
        assert_eq!(f.rotation, IDENTITY, "{rel}: {}", f.describe());
        assert_eq!(f.source, FrameSource::Snapped);
        assert_eq!((f.vertical_source, f.forward_source), (AxisSource::Markers, AxisSource::Progression));
        let mut moved = m.clone();
        f.rotate_markers(&mut moved);
        assert_eq!(moved.positions, m.positions, "{rel}: the markers must not move by a bit");
        println!("{rel}: {}", f.describe());
    }
}

#[test]
fn walk_without_plates_uses_the_markers() {
    let Some(t) = load(WALK) else { return };
    let with = t.frame(&FrameOptions::default());
    let f = resolve_lab_frame(&t.markers, &[], Some(t.preset), &FrameOptions::default()).unwrap();
    assert_eq!(f.vertical_source, AxisSource::Markers);
    assert_eq!(f.rotation, with.rotation);
    // In a Y-up copy, too.
    let ty = t.rotated(Z_TO_Y_UP);
    let f = resolve_lab_frame(&ty.markers, &[], Some(t.preset), &FrameOptions::default()).unwrap();
    assert_eq!(f.vertical_lab, [0.0, 1.0, 0.0]);
    assert_eq!(f.forward_lab, [0.0, 0.0, 1.0]); // old −y is new +z
    // No plate and no preset: the vertical cannot be found, and the error says what to give.
    let e = resolve_lab_frame(&t.markers, &[], None, &FrameOptions::default()).unwrap_err();
    assert!(e.message.contains("vertical = \"+z\"") && e.to_string().contains("Walking01.c3d"), "{e}");
}

#[test]
fn empty_window_is_an_error() {
    let Some(t) = load(WALK) else { return };
    let o = FrameOptions { window_s: Some((100.0, 101.0)), ..FrameOptions::default() };
    let e = resolve_lab_frame(&t.markers, &t.plates, Some(t.preset), &o).unwrap_err();
    assert!(e.message.contains("no marker frame inside the analysed window"), "{e}");
}

#[test]
fn hand_built_axes_are_normalised_or_rejected() {
    use myodyn_lab::frame::AxisSpec;
    let Some(t) = load(WALK) else { return };
    let o = FrameOptions { vertical: AxisSpec::Lab([0.0, 0.0, 5.0]), forward: AxisSpec::Lab([0.0, -2.0, 0.0]), ..FrameOptions::default() };
    let f = resolve_lab_frame(&t.markers, &t.plates, Some(t.preset), &o).unwrap();
    assert_eq!((f.vertical_lab, f.forward_lab), ([0.0, 0.0, 1.0], [0.0, -1.0, 0.0]));
    let o = FrameOptions { vertical: AxisSpec::Lab([0.0; 3]), ..FrameOptions::default() };
    let e = resolve_lab_frame(&t.markers, &t.plates, Some(t.preset), &o).unwrap_err();
    assert!(e.message.contains("no direction"), "{e}");
}

/// Winter's walk with its ground reaction table (`walk_grf.mot`, no corners): the vertical
/// from the mean loaded force snaps to +y, and the plate goes to the right foot (the only
/// foot with markers) over frames 28..69 (the book: foot on the plate for frames 28..69).
#[test]
fn winter_with_its_grf_table() {
    use myodyn_lab::feet::{assign_plates, ContactSide, FeetOptions};
    use myodyn_lab::plates::{GrfColumns, Plate};
    use myodyn_lab::presets::Side;
    let (Some(trc), Some(mot)) = (data("winter-gait/walk.trc"), data("winter-gait/walk_grf.mot")) else { return };
    let m = myodyn_mocap::trc::read(&trc).unwrap();
    let st = myodyn_mocap::sto::read(&mot).unwrap();
    let plate = Plate::from_storage(&st, &GrfColumns::opensim(""), 1, 20.0).unwrap();
    let p = best_preset(&m.labels).unwrap();
    let f = resolve_lab_frame(&m, std::slice::from_ref(&plate), Some(p), &FrameOptions::default()).unwrap();
    assert_eq!(f.rotation, IDENTITY, "{}", f.describe());
    assert_eq!(f.vertical_source, AxisSource::Plates);
    let left = p.foot_markers(Side::Left, &m.labels);
    assert_eq!(left.count(), 0);
    let r = assign_plates(&m, &[plate], &f, &left, &p.foot_markers(Side::Right, &m.labels), &[], &FeetOptions::default()).unwrap();
    assert_eq!(r.contacts.len(), 1, "{:?}", r.contacts);
    let c = &r.contacts[0];
    assert_eq!(c.side, ContactSide::Right, "{c:?}");
    let (a, b) = c.frames.unwrap();
    assert!((a - 28).abs() <= 1 && (b - 69).abs() <= 1, "{c:?}");
    // The table's missing columns are named.
    let e = Plate::from_storage(&st, &GrfColumns::opensim("1_"), 2, 20.0).unwrap_err();
    assert!(e.message.contains("'1_ground_force_vx'"), "{e}");
}
