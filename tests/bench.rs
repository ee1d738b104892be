//! The benchmark's figures: timestamps that add up, and a JSON report that
//! holds every field (not timed: nothing here asserts a speed).

mod common;

use std::process::Command;

use fiberpencil::settings::Settings;

#[test]
fn pass_times_are_positive_and_add_up_to_at_most_the_frame() {
    let gpu = common::gpu();
    let mut scene = common::thick_scene(common::ukf(), 4);
    let mut r = common::renderer(&gpu, &scene, 64, 64, 1);
    let camera = common::camera(&scene);
    let settings = Settings::default();
    scene.levels[2].shown = false;
    let report = r.render(&scene, &camera, &settings).unwrap();
    let names: Vec<&str> = report.passes.iter().map(|p| p.name.as_str()).collect();
    let expected: Vec<String> = [1, 2, 4]
        .iter()
        .flat_map(|l| ["geometry", "neighbourhood", "sweep"].map(|p| format!("level{l}/{p}")))
        .collect();
    assert_eq!(names, expected);
    let frame = report.gpu_ms.expect("lavapipe has timestamps");
    assert!(report.passes.iter().all(|p| p.ms > 0.0), "{:?}", report.passes);
    let sum: f64 = report.passes.iter().map(|p| p.ms).sum();
    assert!(sum <= frame * (1.0 + 1e-9), "passes {sum} ms > frame {frame} ms");
    assert!(report.wall_ms >= frame * 0.5, "wall {} ms, GPU {frame} ms", report.wall_ms);
    let floor = r.render_floor(&scene, &camera, &settings).unwrap();
    assert_eq!(floor.passes.len(), 1);
    assert_eq!(floor.triangles, report.triangles);
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn a_bench_run_writes_json_with_every_field() {
    let dir = std::env::temp_dir().join(format!("fiberpencil-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, md) = (dir.join("bench.json"), dir.join("bench.md"));
    let out = Command::new(env!("CARGO_BIN_EXE_fiberpencil"))
        .args(["bench", common::data("ukf_seeds_tc.vtk").to_str().unwrap()])
        .args(["--levels", "2", "--kernels", "5", "--sizes", "500x500", "--frames", "2", "--warmup", "1"])
        .args(["--floor", "--validation", "--radius", "1"])
        .args(["--json", json.to_str().unwrap(), "--markdown", md.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let get = |path: &str| {
        path.split('.').fold(&report, |v, key| match key.parse::<usize>() {
            Ok(i) => &v[i],
            Err(_) => &v[key],
        })
    };
    for field in [
        "device.name",
        "device.driver_name",
        "device.driver_info",
        "device.driver_version",
        "device.vulkan_api",
        "commit",
        "dataset.name",
        "dataset.bytes",
        "grid.frames",
        "grid.warmup",
        "tube_radius_mm",
        "seed",
        "settings.ssao_min_depth_distance",
    ] {
        assert!(!get(field).is_null(), "{field} missing");
    }
    assert_eq!(get("dataset.fibers"), 98);
    assert_eq!(get("dataset.points"), 30_662);
    assert_eq!(get("device.timestamps"), true);
    let cell = get("cells.0");
    assert_eq!((cell["levels"].as_u64(), cell["kernel"].as_u64()), (Some(2), Some(5)));
    assert_eq!((cell["width"].as_u64(), cell["height"].as_u64()), (Some(500), Some(500)));
    assert_eq!(&cell["triangles"], get("dataset.triangles"));
    for stats in ["fps_gpu", "fps_wall", "gpu_ms", "wall_ms"] {
        for q in ["median", "p5", "p95"] {
            assert!(cell[stats][q].as_f64().is_some_and(|v| v > 0.0), "{stats}.{q}");
        }
        assert!(cell[stats]["p5"].as_f64() <= cell[stats]["p95"].as_f64());
    }
    assert_eq!(cell["passes"].as_array().unwrap().len(), 6);
    assert!(cell["passes"][4]["name"] == "level2/neighbourhood" && cell["passes"][4]["median_ms"].as_f64() > Some(0.0));
    assert!(cell["floor"]["gpu_ms"]["median"].as_f64() > Some(0.0));
    assert_eq!(cell["thesis_fps"], 110.383);
    assert!(cell["ratio_to_thesis"].as_f64() > Some(0.0));
    let markdown = std::fs::read_to_string(&md).unwrap();
    assert!(markdown.contains("| 2 |") && markdown.contains("110.38"), "{markdown}");
    std::fs::remove_dir_all(&dir).unwrap();
}
