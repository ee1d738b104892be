//! Tractograms of the size people have: memory that grows with the points
//! as stated (docs/BENCHMARKS.md), checked on the process's peak RSS.

mod common;

use std::time::Duration;

use common::process::run_with;

/// `render` keeps one copy of the points (12 bytes a point), the device's
/// (16 bytes a point: on lavapipe device memory is host memory) and bounded
/// staging; its peak RSS is at most 3 x 12 bytes a point plus 300 MiB.
///
/// Measured with lavapipe rasterising on the submitting thread
/// (LP_NUM_THREADS=0: 287 to 288 MiB, run after run). With its rasteriser
/// threads, lavapipe holds binned scenes in flight as long as rasterising
/// lags behind binning, so the same render peaked anywhere from about 390
/// to 650 MiB in runs on a 2-core machine: the driver's timing, not the
/// renderer's memory, and it made the bound fail now and then.
#[test]
fn a_render_of_100000_fibers_of_50_points_stays_within_its_memory_bound() {
    let out = std::env::temp_dir().join(format!("fiberpencil-scale-{}.png", std::process::id()));
    let args =
        ["render", "--model", "synthetic:100000x50", "--size", "500x500", "-o", out.to_str().unwrap(), "--overwrite"];
    let run =
        run_with(env!("CARGO_BIN_EXE_fiberpencil"), &args, &[("LP_NUM_THREADS", "0")], false, Duration::from_secs(600));
    let points = 100_000.0 * 50.0;
    let bound = 3.0 * 12.0 * points / (1 << 20) as f64 + 300.0;
    run.succeeded().under_mib(bound);
    assert!(run.stdout.contains("100000 fibers, 39600000 triangles"), "{}", run.stdout);
    std::fs::remove_file(&out).unwrap();
}
