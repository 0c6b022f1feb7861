#![no_main]
//! TRC reader: any text gives Ok or an error with a line.
use libfuzzer_sys::fuzz_target;
use myodyn_mocap::{trc, Location};

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.trc");
    let text = String::from_utf8_lossy(data);
    if let Err(e) = trc::parse(path, &text) {
        assert!(e.location != Location::None && e.file == path);
    }
});
