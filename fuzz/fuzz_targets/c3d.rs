#![no_main]
//! C3D reader: any bytes give Ok or an error with a location; derived products never panic.
use libfuzzer_sys::fuzz_target;
use myodyn_mocap::c3d::{self, platform::PlatformOptions};
use myodyn_mocap::Location;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.c3d");
    match c3d::parse(path, data) {
        Ok(c) => {
            let _ = c.to_marker_set();
            let _ = c.analog_storage();
            if let Ok(pfs) = c.force_platforms() {
                for pf in pfs {
                    let _ = pf.data_at_frames(&c, &PlatformOptions::default());
                }
            }
        }
        Err(e) => assert!(e.location != Location::None && e.file == path),
    }
});
