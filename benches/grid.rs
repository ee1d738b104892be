//! `cargo bench`: a short run of the benchmark harness (`fiberpencil bench`)
//! on the embedded scene: 1 and 4 levels, 7x7, 500x500, with the floor and
//! the passes' counters.

use fiberpencil::bench::{self, Frames, Grid, Workload};
use fiberpencil::fibers;
use fiberpencil::gpu::{Gpu, GpuOptions};
use fiberpencil::scene::SceneOptions;
use fiberpencil::settings::Settings;

fn main() {
    let options = GpuOptions::from_env();
    let gpu = Gpu::new(&options).expect("a Vulkan device");
    let started = std::time::Instant::now();
    let workload = Workload {
        name: fibers::DEFAULT_SCENE_NAME.into(),
        fibers: fibers::load_default_scene().unwrap(),
        bytes: Some(fibers::DEFAULT_SCENE.len() as u64),
        load_s: started.elapsed().as_secs_f64(),
    };
    let grid = Grid {
        levels: vec![1, 4],
        kernels: vec![7],
        sizes: vec![(500, 500)],
        frames: Frames::Count(5),
        warmup: 1,
        floor: true,
        ..Grid::default()
    };
    let options = bench::Options {
        scene: SceneOptions::default(),
        seed: 1,
        settings: Settings::default(),
        counters: true,
        environment: bench::Environment::here(options.validation),
    };
    let hooks = bench::Hooks {
        style: &|_| Ok(()),
        progress: &mut |done, total, cell| eprintln!("[{done}/{total}] {cell}"),
        finished_cell: &mut |_| Ok(()),
        stop: &std::sync::atomic::AtomicBool::new(false),
    };
    let report = bench::run(&gpu, workload, &grid, &options, hooks).unwrap();
    print!("{}", bench::report::markdown(&report));
}
