//! `cargo bench --bench loading [-- FILE...]`: how fast each file loads
//! (median of 5 loads), one JSON line per file. Without files: data/.
//! scripts/loading-bench.py runs it beside nibabel on the same files.

use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let mut files: Vec<PathBuf> =
        std::env::args().skip(1).filter(|a| !a.starts_with("--")).map(PathBuf::from).collect();
    if files.is_empty() {
        let data = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data");
        files = ["stroke.trk.gz", "ukf_seeds_tc.vtk", "afq_arcuate.trx"].iter().map(|f| data.join(f)).collect();
    }
    for file in files {
        let bytes = std::fs::metadata(&file).map(|m| m.len()).unwrap_or(0);
        let mut seconds = Vec::new();
        let mut counts = (0, 0);
        for _ in 0..5 {
            let start = Instant::now();
            let f = fiberpencil::fibers::load(&file).unwrap_or_else(|e| panic!("{e}"));
            seconds.push(start.elapsed().as_secs_f64());
            counts = (f.len(), f.points.len());
        }
        seconds.sort_by(f64::total_cmp);
        println!(
            "{{\"file\": {:?}, \"bytes\": {bytes}, \"fibers\": {}, \"points\": {}, \"seconds\": {}}}",
            file.display().to_string(),
            counts.0,
            counts.1,
            seconds[2]
        );
    }
}
