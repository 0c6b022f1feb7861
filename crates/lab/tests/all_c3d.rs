//! Every C3D sample with force plates: the lab frame found and the plate assignments (printed
//! for the report; asserted where the files' own documentation or events say the answer).
use crate::common;
use myodyn_lab::feet::{assign_plates, ContactSide, FeetOptions};
use myodyn_lab::frame::{resolve_lab_frame, FrameOptions};
use myodyn_lab::plates::plates_from_c3d;
use myodyn_lab::presets::{best_preset, Side};
use myodyn_mocap::c3d::platform::PlatformOptions;

#[test]
fn every_sample_with_plates() {
    let Some(dir) = common::data("c3d") else { return };
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "c3d"))
        .collect();
    files.sort();
    let mut seen = 0;
    for f in files {
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        let c = match myodyn_mocap::c3d::read(&f) {
            Ok(c) => c,
            Err(e) => {
                println!("{name}: not read: {e}");
                continue;
            }
        };
        let m = c.to_marker_set().unwrap();
        let plates = plates_from_c3d(&c, &PlatformOptions::default()).unwrap();
        if plates.is_empty() {
            continue;
        }
        seen += 1;
        let preset = best_preset(&m.labels);
        let fr = resolve_lab_frame(&m, &plates, preset, &FrameOptions::default());
        let fr = match fr {
            Ok(fr) => fr,
            Err(e) => {
                println!("{name}: no frame: {e}");
                continue;
            }
        };
        // Every sample lab here is Z-up.
        assert_eq!(fr.vertical_lab, [0.0, 0.0, 1.0], "{name}");
        println!("{name} [{}]: {}", preset.map_or("no preset", |p| p.name), fr.describe());
        for w in &fr.warnings {
            println!("    warning: {}", w.message);
        }
        let Some(p) = preset else {
            println!("    plates not assigned: no preset names the foot markers");
            continue;
        };
        let r = assign_plates(
            &m,
            &plates,
            &fr,
            &p.foot_markers(Side::Left, &m.labels),
            &p.foot_markers(Side::Right, &m.labels),
            &c.events,
            &FeetOptions::default(),
        )
        .unwrap();
        for k in &r.contacts {
            println!(
                "    plate {} {:.3}..{:.3} s: {:?} (confidence {:.2}; events {:?}; CoP to left {:.3} m, right {:.3} m)",
                k.plate,
                k.start_s,
                k.end_s,
                k.side,
                k.confidence,
                k.event_side,
                k.distance_left_m.unwrap_or(f64::NAN),
                k.distance_right_m.unwrap_or(f64::NAN)
            );
            // Where the file's events say the side, the markers agree.
            if let Some(es) = k.event_side {
                let want = if es == Side::Left { ContactSide::Left } else { ContactSide::Right };
                assert_eq!(k.side, want, "{name}: {k:?}");
            }
        }
    }
    if seen > 0 {
        assert!(seen >= 8, "{seen} files with plates");
    }
}
