//! Plausibility checks on the real files.
use crate::common;
use common::*;
use myodyn_lab::checks::{require_above, rigid_length_variation, segment_length, time_overlap, SegmentMarkers, FOOT, SHANK, THIGH};

fn seg<'a>(t: &'a Trial, a: &'a str, b: &'a str) -> SegmentMarkers<'a> {
    let m = &t.markers;
    SegmentMarkers {
        file: &m.source,
        a,
        b,
        pa: &m.positions[m.index_of(a).unwrap()],
        pb: &m.positions[m.index_of(b).unwrap()],
        frame_numbers: &m.frame_numbers,
    }
}

#[test]
fn walk_segments_are_plausible_and_rigid() {
    let Some(t) = load(WALK) else { return };
    for (a, b, r) in [("LHJC_CGM_2.4", "LKJC_CGM_2.4", THIGH), ("LKJC_CGM_2.4", "LAJC_CGM_2.4", SHANK), ("LAJC_CGM_2.4", "LTOE", FOOT)] {
        assert_eq!(segment_length(&seg(&t, a, b), &r), Ok(None), "{a} {b}");
        assert_eq!(rigid_length_variation(&seg(&t, a, b), r.name, 0.05), Ok(None), "{a} {b}");
    }
    // The same file with its millimetres taken for metres: an error that says so.
    let mut tm = t.rotated(rot_z(0.0));
    for tr in &mut tm.markers.positions {
        for p in tr.iter_mut() {
            *p = [p[0] * 1000.0, p[1] * 1000.0, p[2] * 1000.0];
        }
    }
    let e = segment_length(&seg(&tm, "LHJC_CGM_2.4", "LKJC_CGM_2.4"), &THIGH).unwrap_err();
    assert!(e.message.contains("1000×") && e.to_string().contains("Walking01.c3d") && e.frames == Some((63, 555)), "{e}");
    // Markers and plate cover the same time.
    let p = &t.plates[0].data;
    let mt = (t.markers.time[0], *t.markers.time.last().unwrap());
    let span = (t.markers.frame_numbers[0], *t.markers.frame_numbers.last().unwrap());
    assert_eq!(time_overlap(&t.markers.source, mt, (p.time[0], *p.time.last().unwrap()), "plate 1", span), Ok(None));
    let fz: Vec<f64> = p.force.iter().map(|f| f[2]).collect();
    assert!(require_above(&t.markers.source, "plate 1 Fz", &fz, 500.0, Some(span)).is_ok());
    assert!(require_above(&t.markers.source, "plate 1 Fz", &fz, 5000.0, Some(span)).is_err());
}
