//! Any bytes given to the loader, as a file's content (gzipped or not, any
//! format), give fibers or an error: never a panic, and never more memory
//! than the loading budget allows (scripts/fuzz.sh sets libFuzzer's RSS
//! limit to 1 GiB).
#![no_main]

use std::path::Path;

use fiberpencil::fibers;
use libfuzzer_sys::fuzz_target;

/// The memory budget every run loads within; scripts/fuzz.sh's RSS limit
/// is 4 times it, the most loading within it may take (docs/RELIABILITY.md).
const BUDGET: u64 = 256 << 20;

fuzz_target!(|data: &[u8]| {
    fibers::budget::set_cap(BUDGET);
    let _ = fibers::load_bytes(Path::new("fuzz.bin"), data);
});
