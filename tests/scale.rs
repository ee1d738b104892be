//! Tractograms of the size people have: memory that grows with the points
//! as stated (docs/BENCHMARKS.md), checked on the process's peak RSS.

mod common;

use std::time::Duration;

use common::process::run_with;

/// `render` keeps one copy of the points (12 bytes a point), the device's
/// (16 bytes a point: on lavapipe device memory is host memory) and bounded
/// staging; its peak RSS is at most 3 x 12 bytes a point plus 330 MiB, at
/// 1380x900 on lavapipe with its rasteriser threads (the default, and one
/// thread, where binned triangles pile up most while rasterising lags).
/// The tube passes end their render pass every 2^19 triangles on a CPU
/// device (src/frame/record.rs); before they did, the same render peaked at
/// 1.0 to 1.2 GB with two threads and 2.2 GB with one. The validation layer
/// is on and counted: 472 MiB measured (454 MiB without it; 451 MiB for the
/// build before pass 2's kernel size was specialised, whose 5x5 and 7x7
/// pipelines lavapipe compiles at start; 397 MiB without it on this machine
/// when the bound was set, lavapipe's own share having grown since).
#[test]
fn a_render_of_100000_fibers_of_50_points_stays_within_its_memory_bound() {
    let out = std::env::temp_dir().join(format!("fiberpencil-scale-{}.png", std::process::id()));
    let args =
        ["render", "--model", "synthetic:100000x50", "--size", "1380x900", "-o", out.to_str().unwrap(), "--overwrite"];
    let points = 100_000.0 * 50.0;
    let bound = 3.0 * 12.0 * points / (1 << 20) as f64 + 330.0;
    for threads in [None, Some("1")] {
        let env: Vec<(&str, &str)> = threads.map(|t| ("LP_NUM_THREADS", t)).into_iter().collect();
        let run = run_with(env!("CARGO_BIN_EXE_fiberpencil"), &args, &env, false, Duration::from_secs(600));
        run.succeeded().under_mib(bound);
        assert!(run.stdout.contains("100000 fibers, 39600000 triangles"), "{}", run.stdout);
    }
    std::fs::remove_file(&out).unwrap();
}
