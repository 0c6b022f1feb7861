#![no_main]
//! MOT/STO reader: any text gives Ok or an error with a line.
use libfuzzer_sys::fuzz_target;
use myodyn_mocap::{sto, Location};

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.mot");
    let text = String::from_utf8_lossy(data);
    if let Err(e) = sto::parse(path, &text) {
        assert!(e.location != Location::None && e.file == path);
    }
});
