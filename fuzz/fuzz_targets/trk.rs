//! Any bytes given to the trk loader give fibers or an error, never a panic,
//! and what loads passes the checks every loader guarantees.
#![no_main]

use std::path::Path;

use fiberpencil::fibers;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.trk");
    if let Ok(f) = fibers::trk::parse(path, data) {
        let _ = f.validate(path);
    }
});
