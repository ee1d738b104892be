//! Long runs stay flat: frames of every kind keep the process's memory and
//! the GPU allocations where they were after the first frames. CI runs a
//! short form; FIBERPENCIL_SOAK_FRAMES=100000 (on a GPU) is the long one
//! (docs/RELIABILITY.md).

mod common;

use fiberpencil::settings::{Mode, Post, Settings};

/// The process's resident memory now, in MiB.
fn rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse::<f64>().unwrap() / 1024.0
}

#[test]
fn frames_of_every_kind_keep_memory_and_allocations_flat() {
    let frames: usize = std::env::var("FIBERPENCIL_SOAK_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(300);
    let gpu = common::gpu();
    let mut scene = common::thick_scene(common::ukf(), 3);
    let mut r = common::renderer(&gpu, &scene, 64, 48, 1);
    let kinds = [
        Settings::default(),
        Settings { mode: Mode::Fused, ..Default::default() },
        Settings { post: Post::Compute, ..Default::default() },
        Settings { ssao_global: true, ..Default::default() },
        Settings { mode: Mode::Fused, post: Post::Compute, ssao: false, ..Default::default() },
    ];
    let warm_up = 60;
    let mut samples = Vec::new();
    for i in 0..frames.max(warm_up + 1) {
        scene.levels[i % 3].shown = i % 7 != 0;
        let mut camera = common::camera(&scene);
        camera.azimuth = i as f32;
        r.render(&scene, &camera, &kinds[i % kinds.len()]).unwrap();
        if i >= warm_up && (i - warm_up) % 40 == 0 {
            samples.push((i, rss_mib(), gpu.live_allocations()));
        }
    }
    let (first, last) = (samples[0], *samples.last().unwrap());
    eprintln!(
        "{frames} frames: RSS {:.1} -> {:.1} MiB, GPU allocations {} -> {}; samples {samples:?}",
        first.1, last.1, first.2, last.2
    );
    assert!(samples.iter().all(|s| s.2 == first.2), "GPU allocations changed: {samples:?}");
    assert!(last.1 - first.1 < 8.0, "RSS grew by {:.1} MiB: {samples:?}", last.1 - first.1);
    drop(r);
    common::assert_no_validation_messages(&gpu);
    assert_eq!(gpu.live_allocations(), 0);
}
