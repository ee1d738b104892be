//! `cargo bench --bench selection`: what `--include` and `--exclude` cost,
//! in seconds per million points (docs/BENCHMARKS.md, "Selection by region").

#[path = "../tests/common/mod.rs"]
mod common;

use common::Scratch;
use fiberpencil::fibers::selection::{Region, Selection};
use fiberpencil::fibers::Fibers;
use glam::DVec3;

fn embedded() -> Fibers {
    fiberpencil::fibers::load_default_scene().expect("the embedded scene")
}

/// The selection's cost in seconds per million points, apart from the
/// fixed cost of reading a mask (timed on no streamlines), with a sphere,
/// the MNI template as a mask (most streamlines pass at their first point)
/// and, excluded, a mask on the template's grid that none passes (every
/// sample tested),
/// on one thread and on all.
fn main() {
    let scratch = Scratch::new("selection-cost");
    let grid = [[1.0, 0.0, 0.0, -96.0], [0.0, 1.0, 0.0, -132.0], [0.0, 0.0, 1.0, -78.0]];
    let corner =
        scratch.write("corner.nii", common::nifti_u8([193, 229, 193, 1], grid, |i, j, k| (i + j + k == 0) as u8));
    let regions = [
        (true, Region::Sphere { centre: DVec3::new(0.0, -20.0, 10.0), radius: 12.0 }),
        (true, Region::Mask(common::data("MNI152_2009_template.nii.gz"))),
        (false, Region::Mask(corner)),
    ];
    let models = [("the embedded scene", embedded()), ("synthetic:100000x50", synthetic(100_000, 50))];
    let threads = rayon::current_num_threads();
    for (name, fibers) in &models {
        let millions = fibers.points.len() as f64 / 1e6;
        for (include, region) in &regions {
            let (kept, dropped) =
                if *include { (vec![region.clone()], vec![]) } else { (vec![], vec![region.clone()]) };
            let selection = Selection { include: kept, exclude: dropped, ..Default::default() };
            let time = |threads: usize, fibers: &Fibers| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                // The fastest of 5 runs.
                let runs = (0..5).map(|_| {
                    let started = std::time::Instant::now();
                    let kept = pool.install(|| selection.keep(fibers)).map_or(0, |k| k.map_or(0, |k| k.indices.len()));
                    (started.elapsed().as_secs_f64(), kept)
                });
                runs.min_by(|a, b| a.0.total_cmp(&b.0)).unwrap()
            };
            let (fixed, _) = time(1, &Fibers { offsets: vec![0], ..Default::default() });
            let ((one, kept), (all, _)) = (time(1, fibers), time(threads, fibers));
            eprintln!(
                "{name} ({millions:.3} M points), {} {region}: kept {kept}; {:.3} s/M points on 1 thread, {:.3} on {threads}; reading the region {fixed:.3} s",
                if *include { "--include" } else { "--exclude" },
                (one - fixed).max(0.0) / millions,
                (all - fixed).max(0.0) / millions,
            );
        }
    }
}

fn synthetic(n: usize, points: usize) -> Fibers {
    let model: fiberpencil::fibers::synthetic::Model = format!("synthetic:{n}x{points}").parse().unwrap();
    model.generate(1).unwrap()
}
