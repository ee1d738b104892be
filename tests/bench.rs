//! The benchmark's figures: timestamps that add up, and a JSON report that
//! holds every field (not timed: nothing here asserts a speed).

mod common;

use std::sync::Mutex;

use fiberpencil::settings::Settings;

/// The tests of this file take turns: the comparison of two runs measures
/// noise, which the other tests' GPU work would add to.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

#[test]
fn pass_times_are_positive_and_add_up_to_at_most_the_frame() {
    let _turn = one_at_a_time();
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
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench");
    let (json, md) = (dir.join("bench.json"), dir.join("bench.md"));
    let out = common::fiberpencil()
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

fn bench(args: &[&str]) -> std::process::Output {
    common::fiberpencil().arg("bench").arg(common::data("ukf_seeds_tc.vtk")).args(args).output().unwrap()
}

/// A folder of this process's own for a test's outputs, empty.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// `report` with every time `factor` times longer: a copy of a slower binary's run.
fn slower(mut report: serde_json::Value, factor: f64) -> serde_json::Value {
    let longer = |v: &mut serde_json::Value| *v = (v.as_f64().unwrap() * factor).into();
    for cell in report["cells"].as_array_mut().unwrap() {
        longer(&mut cell["gpu_ms"]["median"]);
        cell["frame_ms"].as_array_mut().unwrap().iter_mut().for_each(longer);
        for pass in cell["passes"].as_array_mut().unwrap() {
            longer(&mut pass["median_ms"]);
            pass["samples_ms"].as_array_mut().unwrap().iter_mut().for_each(longer);
        }
    }
    report
}

#[test]
fn counters_overdraw_and_what_makes_a_run_repeatable_are_in_the_report() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-counters");
    let (path, md) = (dir.join("counters.json"), dir.join("counters.md"));
    let out = bench(&[
        "--levels",
        "1",
        "--kernels",
        "7",
        "--sizes",
        "64x64",
        "--frames",
        "3",
        "--warmup",
        "0",
        "--radius",
        "1",
        "--culling",
        "off",
        "--counters",
        "--json",
        path.to_str().unwrap(),
        "--markdown",
        md.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = json(&path);
    assert_eq!(r["counters"], true);
    // The tests run with validation, which always brings names and labels.
    assert_eq!(r["device"]["pipeline_statistics"], true);
    assert_eq!(r["device"]["debug_names"], true);
    assert_eq!(r["device"]["class"], "CPU device", "lavapipe");
    for field in ["build", "cpu", "os", "presentation"] {
        assert!(r["environment"][field].as_str().is_some_and(|s| !s.is_empty()), "environment.{field}");
    }
    assert!(r["environment"]["command_line"].as_array().unwrap().iter().any(|a| a == "--counters"));
    assert!(r["environment"]["cpu_cores"].as_u64() > Some(0));
    assert_eq!(r["settings"]["kernel_size"], 3);
    // The thesis's values, so that the tables compare with the thesis's.
    assert_eq!(r["settings"]["style"], "thesis", "{}", r["settings"]);
    assert_eq!(r["settings"]["pixel_directions"], false);
    let cell = &r["cells"][0];
    assert_eq!(cell["frame_ms"].as_array().unwrap().len(), 3);
    let (lo, hi) = (cell["median_interval_ms"][0].as_f64().unwrap(), cell["median_interval_ms"][1].as_f64().unwrap());
    assert!(lo <= cell["gpu_ms"]["median"].as_f64().unwrap() && hi >= lo);
    let pass = |name: &str| cell["passes"].as_array().unwrap().iter().find(|p| p["name"] == name).unwrap().clone();
    let (geometry, neighbourhood, sweep) =
        (pass("level1/geometry"), pass("level1/neighbourhood"), pass("level1/sweep"));
    assert_eq!(geometry["samples_ms"].as_array().unwrap().len(), 3);
    assert_eq!(geometry["counters"]["input_assembly_primitives"], r["dataset"]["triangles"]);
    // Overdraw: thick tubes seen whole, several fragments per covered pixel.
    assert!(geometry["fragments_per_covered_pixel"].as_f64() > Some(1.0), "{geometry}");
    // 7x7: pass 2 reads 2 G-buffers at 49 taps and the centre; pass 3 the centre and 7 taps.
    assert_eq!(neighbourhood["taps_per_pixel"], 100.0);
    assert_eq!(neighbourhood["bytes_per_pixel"], 1600.0);
    assert_eq!(sweep["taps_per_pixel"], 9.0);
    assert!(neighbourhood["counters"]["fragment_shader_invocations"].as_u64() >= Some(64 * 64));
    assert!(std::fs::read_to_string(&md).unwrap().contains("What each pass did"));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The tubes and culling axes: a cell per kind of tube and culling, each
/// named by them and counting its own triangles, culling drawing no more; round tubes draw a quad a segment, at most a third of
/// the sided tubes' triangles (counters).
#[test]
fn round_tubes_draw_at_most_a_third_of_the_sided_triangles() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-tubes");
    let path = dir.join("tubes.json");
    let out = bench(&[
        "--levels",
        "1",
        "--kernels",
        "5",
        "--sizes",
        "64x64",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--tubes",
        "sided,round",
        "--culling",
        "off,on",
        "--counters",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r = json(&path);
    let cells = r["cells"].as_array().unwrap();
    let tubes: Vec<(&str, &str)> =
        cells.iter().map(|c| (c["tubes"].as_str().unwrap(), c["culling"].as_str().unwrap())).collect();
    assert_eq!(tubes, [("sided", "off"), ("sided", "on"), ("round", "off"), ("round", "on")]);
    let primitives = |c: &serde_json::Value| {
        let geometry = c["passes"].as_array().unwrap().iter().find(|p| p["name"] == "level1/geometry").unwrap();
        geometry["counters"]["input_assembly_primitives"].as_u64().unwrap()
    };
    let (sided, round) = (primitives(&cells[0]), primitives(&cells[2]));
    assert_eq!(sided, r["dataset"]["triangles"].as_u64().unwrap());
    // Culling draws no more than every tube.
    assert!(primitives(&cells[1]) <= sided && primitives(&cells[3]) <= round);
    // 8 (n - 1) + 4 triangles a sided tube of n points, 2 (n - 1) a round one.
    assert!(round > 0 && round * 3 <= sided, "round {round}, sided {sided}");
    assert_eq!(round % 2, 0, "two triangles a quad");
    // Each cell counts the triangles its own tubes draw.
    assert_eq!(cells[0]["triangles"].as_u64(), Some(sided));
    assert_eq!(cells[2]["triangles"].as_u64(), Some(round));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bench-compare` on a real report: against itself every cell and pass
/// is the same; against a copy with every time ten times as long each is
/// slower, and `--fail-above` makes that a failure in one sentence; the
/// other way round, faster and no failure. Ten times, because the
/// interval resamples each report's own frames, which at 64x64 can differ
/// by half. (Two runs of one build are not compared: on a shared machine
/// their difference is noise, and a test must not depend on how fast the
/// machine is.)
#[test]
fn bench_compare_tells_a_slowdown_from_the_same_run() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-compare");
    let (a, b) = (dir.join("a.json"), dir.join("b.json"));
    let out = bench(&[
        "--levels",
        "1",
        "--kernels",
        "7",
        "--sizes",
        "64x64",
        "--frames",
        "10",
        "--json",
        a.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::write(&b, serde_json::to_string(&slower(json(&a), 10.0)).unwrap()).unwrap();
    let compare = |x: &std::path::Path, y: &std::path::Path| {
        common::fiberpencil()
            .args(["bench-compare", x.to_str().unwrap(), y.to_str().unwrap(), "--fail-above", "5"])
            .output()
            .unwrap()
    };
    // The cell and its 3 passes.
    let rows = 4;
    let same = compare(&a, &a);
    let text = String::from_utf8_lossy(&same.stdout);
    assert!(same.status.success(), "{text}{}", String::from_utf8_lossy(&same.stderr));
    assert_eq!(text.matches("| same |").count(), rows, "{text}");
    let regressed = compare(&a, &b);
    let (text, err) = (String::from_utf8_lossy(&regressed.stdout), String::from_utf8_lossy(&regressed.stderr));
    assert!(!regressed.status.success(), "{text}");
    assert_eq!(text.matches("**slower**").count(), rows, "{text}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(err.contains(&format!("{rows} cells or passes of B are slower by more than 5 %")), "{err}");
    assert!(err.contains("(10.000x)"), "{err}");
    let improved = compare(&b, &a);
    let text = String::from_utf8_lossy(&improved.stdout);
    assert!(improved.status.success(), "{text}{}", String::from_utf8_lossy(&improved.stderr));
    assert_eq!(text.matches("**faster**").count(), rows, "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn frames_auto_samples_until_the_median_is_known_and_check_refuses_a_debug_build() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-auto");
    let path = dir.join("auto.json");
    let started = std::time::Instant::now();
    let out = bench(&[
        "--levels",
        "1",
        "--kernels",
        "5",
        "--sizes",
        "32x32",
        "--frames",
        "auto",
        "--json",
        path.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let cell = json(&path)["cells"][0].clone();
    let frames = cell["frames"].as_u64().unwrap();
    let median = cell["gpu_ms"]["median"].as_f64().unwrap();
    let (lo, hi) = (cell["median_interval_ms"][0].as_f64().unwrap(), cell["median_interval_ms"][1].as_f64().unwrap());
    eprintln!("auto: {frames} frames, median {median:.3} ms, interval {lo:.3}-{hi:.3}");
    assert!(frames >= 10 && frames.is_multiple_of(5), "{frames}");
    // It stops once the interval is within 2 %, or (on a busy machine) after the cap.
    let within = (hi - lo) / 2.0 <= fiberpencil::bench::AUTO_WIDTH * median;
    assert!(within || started.elapsed() >= fiberpencil::bench::AUTO_CAP, "stopped before the interval was within 2 %");
    std::fs::remove_dir_all(&dir).unwrap();

    // A debug build on lavapipe, not warmed for a second: each reason, and
    // --allow-cpu and --warmup-seconds 1 leave the first.
    let out = bench(&["--check"]);
    assert!(!out.status.success());
    let said = String::from_utf8_lossy(&out.stderr);
    let reasons = ["this is a debug build", "is a CPU device, not a GPU", "too short for a GPU's clocks"];
    assert!(reasons.iter().all(|r| said.contains(r)), "{said}");
    let out = bench(&["--check", "--allow-cpu", "--warmup-seconds", "1"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && said.contains(reasons[0]), "{said}");
    assert!(!said.contains(reasons[1]) && !said.contains(reasons[2]), "{said}");
    // Counter runs, whose times are not the figures, are not held to the warm-up.
    let out = bench(&["--check", "--allow-cpu", "--counters"]);
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(said.contains(reasons[0]) && !said.contains(reasons[2]), "{said}");
}

/// `--isolate-passes`: each frame records a full barrier before each of
/// its timestamps, the first included (one barrier more per span, and one,
/// than the same frame not isolated); in each frame of each cell the passes
/// add up to the frame within 5 % (spans from mark to mark always do);
/// clears are their own span (in compute mode, before the first pass), and
/// the report says how the frames were warmed and timed; `--warmup-seconds`
/// keeps warming a cell for its seconds.
#[test]
fn isolated_passes_add_up_to_the_frame_and_clears_are_their_own_span() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-isolate");
    let (path, md) = (dir.join("isolated.json"), dir.join("isolated.md"));
    let started = std::time::Instant::now();
    let grid = ["--levels", "1,2", "--kernels", "7", "--sizes", "96x96", "--posts", "fragment,compute"];
    let out = bench(
        &[
            &grid[..],
            &[
                "--frames",
                "5",
                "--warmup",
                "1",
                "--warmup-seconds",
                "0.5",
                "--isolate-passes",
                "--json",
                path.to_str().unwrap(),
                "--markdown",
                md.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(started.elapsed().as_secs_f64() >= 4.0 * 0.5, "four cells warmed for half a second each");
    let r = json(&path);
    assert_eq!((&r["grid"]["isolate_passes"], &r["grid"]["warmup_seconds"]), (&true.into(), &0.5.into()));
    let cells = r["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 4);
    for cell in cells {
        let passes = cell["passes"].as_array().unwrap();
        // Frame by frame (medians of different frames need not add up).
        let frames = cell["frame_ms"].as_array().unwrap();
        assert_eq!(frames.len(), 5);
        for (k, frame) in frames.iter().enumerate() {
            let sum: f64 = passes.iter().map(|p| p["samples_ms"][k].as_f64().unwrap()).sum();
            let frame = frame.as_f64().unwrap();
            assert!(
                (sum - frame).abs() <= 0.05 * frame,
                "{} frame {k}: passes {sum} ms, frame {frame} ms",
                cell["post"]
            );
        }
        let compute = cell["post"] == "compute";
        assert_eq!(passes[0]["name"] == "clear", compute, "{}: {passes:?}", cell["post"]);
    }
    let plain = dir.join("plain.json");
    let out = bench(&[&grid[..], &["--frames", "1", "--warmup", "0", "--json", plain.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let plain = json(&plain)["cells"].as_array().unwrap().clone();
    assert_eq!(plain.len(), cells.len());
    for (isolated, plain) in cells.iter().zip(&plain) {
        let barriers = |cell: &serde_json::Value| cell["barriers"].as_u64().unwrap();
        let spans = isolated["passes"].as_array().unwrap().len() as u64;
        assert!(barriers(plain) > 0, "{plain}");
        assert_eq!(barriers(isolated), barriers(plain) + spans + 1, "{}", isolated["post"]);
    }
    let markdown = std::fs::read_to_string(&md).unwrap();
    assert!(markdown.contains("after 1 warm-up frames and 0.5 s"), "{markdown}");
    assert!(markdown.contains("each pass isolated by a full barrier before its timestamp"), "{markdown}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The regression gate over runs, from the command line: `bench --repeat
/// 2` writes a report a run; its two runs a side, in either order, are
/// "same" at --fail-above 10, and a copy of them 1.5 times slower is
/// "slower" in every frame and fails the gate. (Two runs of one binary against two other
/// runs of it differ by the machine's drift, which on a loaded shared
/// machine can pass any margin: the unit tests of src/bench/compare.rs
/// show the verdict on a known drift.)
#[test]
fn repeated_runs_a_side_are_the_same_binary_and_a_slower_copy_is_not() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-repeat");
    let grid = ["--levels", "1", "--kernels", "7", "--sizes", "64x64", "--frames", "8", "--repeat", "2"];
    let json_path = dir.join("a.json");
    let out = bench(&[&grid[..], &["--json", json_path.to_str().unwrap()]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let run = |name: &str| dir.join(name).to_str().unwrap().to_string();
    assert!(!dir.join("a.json").exists() && dir.join("a-1.json").exists() && dir.join("a-2.json").exists());
    for run in ["1", "2"] {
        let copy = slower(json(&dir.join(format!("a-{run}.json"))), 1.5);
        std::fs::write(dir.join(format!("c-{run}.json")), serde_json::to_string(&copy).unwrap()).unwrap();
    }
    let compare = |a: &str, b: &str| {
        common::fiberpencil().args(["bench-compare", a, b, "--margin", "10", "--fail-above", "10"]).output().unwrap()
    };
    let (a, b, c) = (
        format!("{},{}", run("a-1.json"), run("a-2.json")),
        format!("{},{}", run("a-2.json"), run("a-1.json")),
        format!("{},{}", run("c-1.json"), run("c-2.json")),
    );
    let same = compare(&a, &b);
    let text = String::from_utf8_lossy(&same.stdout);
    assert!(same.status.success(), "{text}{}", String::from_utf8_lossy(&same.stderr));
    assert!(text.contains(", 2 runs") && !text.contains("**slower**") && !text.contains("**faster**"), "{text}");
    let regressed = compare(&a, &c);
    let text = String::from_utf8_lossy(&regressed.stdout);
    assert!(!regressed.status.success(), "{text}");
    // Every frame is slower; a pass of half a millisecond may vary between runs by more than 1.5x.
    let rows = || text.lines().filter(|l| l.starts_with("| ")).skip(1);
    assert!(rows().filter(|l| !l.contains(" / ")).all(|l| l.contains("**slower**")), "{text}");
    assert!(!rows().any(|l| l.contains("**faster**")), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--pipelined`: every frame asked for is timed, whatever the warm-up
/// (a frame's report comes back a slot later), and the report says so.
#[test]
fn pipelined_frames_are_all_timed() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-bench-pipelined");
    for warmup in ["0", "3"] {
        let (path, md) = (dir.join(format!("p{warmup}.json")), dir.join(format!("p{warmup}.md")));
        let out = bench(&[
            "--levels",
            "1",
            "--kernels",
            "7",
            "--sizes",
            "64x64",
            "--frames",
            "5",
            "--warmup",
            warmup,
            "--pipelined",
            "--json",
            path.to_str().unwrap(),
            "--markdown",
            md.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let r = json(&path);
        let cell = &r["cells"][0];
        assert_eq!((&cell["frames"], cell["frame_ms"].as_array().unwrap().len()), (&5.into(), 5), "warm-up {warmup}");
        assert_eq!(r["grid"]["pipelined"], true);
        assert!(std::fs::read_to_string(&md).unwrap().contains("frames pipelined, both slots busy"));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// scripts/gpu-bench.sh (with this build, FIBERPENCIL_BIN) refuses to
/// write into a results folder that exists, and refuses lavapipe (a CPU
/// device, and a debug build) before it makes any folder.
#[test]
fn gpu_bench_refuses_a_results_folder_that_exists_and_a_cpu_device() {
    let _turn = one_at_a_time();
    let dir = scratch("fiberpencil-gpu-bench");
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scripts/gpu-bench.sh");
    let run = || {
        std::process::Command::new("bash")
            .arg(&script)
            .env("FIBERPENCIL_BIN", env!("CARGO_BIN_EXE_fiberpencil"))
            .env("RESULTS", &dir)
            .output()
            .unwrap()
    };
    let out = run();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && said.contains("is a CPU device, not a GPU"), "{said}");
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "a folder was made for a refused run");
    // The folder this device's run would write, made beforehand.
    let probe = dir.join("probe.png");
    let rendered = common::fiberpencil().args(["render", "--size", "16x16", "-o"]).arg(&probe).output().unwrap();
    let said = String::from_utf8_lossy(&rendered.stdout);
    let line = |key: &str| said.lines().find_map(|l| l.strip_prefix(key)).unwrap().to_string();
    let name: String = format!("{}-{}", line("device: "), line("driver: "))
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '_' { c } else { '-' })
        .collect();
    let mut squeezed = String::new();
    for c in name.chars() {
        if !(c == '-' && squeezed.ends_with('-')) {
            squeezed.push(c);
        }
    }
    let existing = dir.join(squeezed.trim_end_matches('-'));
    std::fs::create_dir(&existing).unwrap();
    let out = run();
    let said = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && said.contains("exists: move it away"), "{said}");
    assert!(said.contains(existing.to_str().unwrap()), "{said}");
    std::fs::remove_dir_all(&dir).unwrap();
}
