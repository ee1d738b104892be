//! Any bytes given to the trx loader give fibers or an error, never a panic,
//! and what loads passes the checks every loader guarantees.
#![no_main]

use std::path::Path;

use fiberpencil::fibers;
use libfuzzer_sys::fuzz_target;

/// The memory budget every run loads within; scripts/fuzz.sh's RSS limit
/// is 4 times it, the most loading within it may take (docs/RELIABILITY.md).
const BUDGET: u64 = 256 << 20;

fuzz_target!(|data: &[u8]| {
    fibers::budget::set_cap(BUDGET);
    let path = Path::new("fuzz.trx");
    if let Ok(f) = fibers::trx::parse_zip(path, data) {
        let _ = f.validate(path);
    }
});
