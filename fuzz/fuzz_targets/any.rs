//! Any bytes given to the loader, as a file's content (gzipped or not, any
//! format), give fibers or an error: never a panic, and never more memory
//! than the loading budget allows (scripts/fuzz.sh sets libFuzzer's RSS
//! limit to 1 GiB).
#![no_main]

use std::path::Path;

use fiberpencil::fibers;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = fibers::load_bytes(Path::new("fuzz.bin"), data);
});
