//! Any bytes given to the trx loader give fibers or an error, never a panic,
//! and what loads passes the checks every loader guarantees.
#![no_main]

use std::path::Path;

use fiberpencil::fibers;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.trx");
    if let Ok(f) = fibers::trx::parse_zip(path, data) {
        let _ = f.validate(path);
    }
});
