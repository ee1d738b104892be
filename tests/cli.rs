//! The binary's errors: one sentence, a non-zero exit, nothing overwritten.

mod common;

use std::path::PathBuf;
use std::process::Output;

/// Runs the binary (validation on) with `args` and `env`.
fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = common::fiberpencil();
    cmd.args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fiberpencil-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Fails unless the command failed with exactly one line on stderr that
/// contains `want`, and did not panic.
fn assert_one_sentence(out: &Output, want: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "succeeded: {err}");
    assert!(!err.contains("panicked"), "panicked: {err}");
    assert_eq!(err.trim_end().lines().count(), 1, "not one line: {err}");
    assert!(err.contains(want), "{err:?} does not say {want:?}");
}

#[test]
fn bad_files_and_flags_give_one_sentence() {
    let missing = scratch("missing.vtk");
    assert_one_sentence(&run(&["info", missing.to_str().unwrap()], &[]), "could not read");
    let bad = scratch("bad.vtk");
    std::fs::write(&bad, "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 1 1\n")
        .unwrap();
    assert_one_sentence(&run(&["info", bad.to_str().unwrap()], &[]), "has no LINES");
    let empty = scratch("empty.vtk");
    std::fs::write(&empty, "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 float\nLINES 0 0\n")
        .unwrap();
    let out = scratch("never.png");
    assert_one_sentence(
        &run(&["render", empty.to_str().unwrap(), "-o", out.to_str().unwrap()], &[]),
        "holds no fibers",
    );
    let ukf = common::data("ukf_seeds_tc.vtk");
    assert_one_sentence(
        &run(&["render", ukf.to_str().unwrap(), "--scalar", "FA", "-o", out.to_str().unwrap()], &[]),
        "no scalar named \"FA\"",
    );
    assert_one_sentence(
        &run(&["render", ukf.to_str().unwrap(), "-o", "/nonexistent-folder/x.png"], &[]),
        "does not exist",
    );
    assert_one_sentence(&run(&["render", "--levels", "5", "-o", out.to_str().unwrap()], &[]), "levels must be 1 to 4");
    assert_one_sentence(
        &run(&["render", "--disable-level", "3", "-o", out.to_str().unwrap()], &[]),
        "levels are 1 to 2",
    );
    assert!(!out.exists());
    // A wrong flag: clap's own message, and exit status 2.
    let wrong = run(&["render", "--no-such-flag"], &[]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("--no-such-flag"));
}

#[test]
fn an_existing_output_is_not_overwritten() {
    let out = scratch("keep.png");
    std::fs::write(&out, b"the user's file").unwrap();
    let ukf = common::data("ukf_seeds_tc.vtk");
    assert_one_sentence(&run(&["render", ukf.to_str().unwrap(), "-o", out.to_str().unwrap()], &[]), "already exists");
    assert_eq!(std::fs::read(&out).unwrap(), b"the user's file");
    // bench's reports, each checked before the first cell runs.
    for flag in ["--json", "--markdown"] {
        let report = scratch(&format!("keep{flag}"));
        std::fs::write(&report, b"the user's report").unwrap();
        let args = ["bench", ukf.to_str().unwrap(), "--sizes", "32x32", flag, report.to_str().unwrap()];
        assert_one_sentence(&run(&args, &[]), "already exists");
        assert_eq!(std::fs::read(&report).unwrap(), b"the user's report");
    }
}

#[test]
fn no_vulkan_driver_gives_one_sentence() {
    let out = scratch("nodriver.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let none = [("VK_DRIVER_FILES", "/nonexistent/icd.json"), ("VK_ICD_FILENAMES", "/nonexistent/icd.json")];
    let result = run(&["render", ukf.to_str().unwrap(), "-o", out.to_str().unwrap()], &none);
    assert_one_sentence(&result, "Vulkan");
    assert!(!out.exists());
}

/// FIBERPENCIL_DEVICE picks a device by a part of its name, in any case;
/// a name that matches none is one sentence that lists the devices.
#[test]
fn a_device_is_picked_by_name() {
    let out = scratch("device.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let args = ["render", ukf.to_str().unwrap(), "--size", "32x24", "--overwrite", "-o", out.to_str().unwrap()];
    let device = |text: &str| text.lines().find_map(|l| l.strip_prefix("device: ")).map(str::to_owned);
    let first = device(&assert_rendered(&run(&args, &[]))).expect("render names its device");
    // The device's name up to its first space or bracket, upper-cased.
    let part = first.split([' ', '(']).next().unwrap().to_uppercase();
    let picked = device(&assert_rendered(&run(&args, &[("FIBERPENCIL_DEVICE", &part)])));
    assert_eq!(picked.as_deref(), Some(first.as_str()), "FIBERPENCIL_DEVICE={part}");
    let none = run(&args, &[("FIBERPENCIL_DEVICE", "no such gpu")]);
    assert_one_sentence(&none, "whose name contains \"no such gpu\" was found");
    assert!(String::from_utf8_lossy(&none.stderr).contains(&format!("{first:?}")), "{none:?}");
}

#[test]
fn render_writes_a_png_and_prints_pass_times() {
    let out = scratch("ukf.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let result = run(
        &[
            "render",
            ukf.to_str().unwrap(),
            "--size",
            "64x48",
            "--levels",
            "3",
            "--validation",
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    let text = String::from_utf8_lossy(&result.stdout);
    assert!(result.status.success(), "{text}{}", String::from_utf8_lossy(&result.stderr));
    // The pencil style's fused mode: one pass of each for the three levels.
    for pass in ["geometry", "neighbourhood", "sweep"] {
        assert!(text.contains(&format!("fused/{pass}")), "{text}");
    }
    let (w, h, _) = common::png(&out);
    assert_eq!((w, h), (64, 48));
}

/// Flags that change only what the picture looks like, each against the
/// same render without it: the picture changes, and where the flag names
/// colours, they are in it (thesis-style outlines, drawn in the level's
/// colour, are on nearly every fiber).
#[test]
fn picture_flags_reach_the_picture() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    let render = |name: &str, extra: &[&str]| {
        let out = scratch(&format!("flag-{name}.png"));
        let mut args = vec!["render", ukf.to_str().unwrap(), "--size", "96x72", "--levels", "3", "--overwrite"];
        args.extend_from_slice(extra);
        args.extend(["-o", out.to_str().unwrap()]);
        assert_rendered(&run(&args, &[]));
        common::png(&out).2
    };
    let (pencil, thesis) = (render("pencil", &[]), render("thesis", &["--style", "thesis"]));
    assert_eq!(render("again", &[]), pencil, "the same flags drew another picture");
    for (name, value, style, base) in [
        ("seed", "2", "pencil", &pencil),
        ("texture-density", "0.3", "pencil", &pencil),
        ("wash", "0", "pencil", &pencil),
        ("taper", "0", "pencil", &pencil),
        ("mode", "thesis", "pencil", &pencil),
        ("background", "0,0,0", "pencil", &pencil),
        ("palette", "okabe-ito", "thesis", &thesis),
    ] {
        let flag = format!("--{name}");
        let picture = render(name, &["--style", style, &flag, value]);
        assert_ne!(&picture, base, "{flag} {value} changed nothing");
        if name == "background" {
            assert_eq!((&picture[..4], &base[..4]), (&[0, 0, 0, 255][..], &[255, 255, 255, 255][..]), "the corner");
        }
        if name == "palette" {
            for c in fiberpencil::fibers::levels::Palette::OkabeIto.colors(3) {
                let (with, without) = (common::count_color(&picture, c, 1), common::count_color(base, c, 1));
                assert!(with > 0 && without == 0, "{flag} {value}: {c:?} at {with} pixels, {without} before");
            }
        }
    }
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn assert_rendered(out: &Output) -> String {
    let text = stdout(out);
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    text
}

#[test]
fn every_level_count_gives_a_picture_or_one_sentence() {
    let trx = common::data("afq_arcuate.trx");
    let trx = trx.to_str().unwrap();
    // Two TRX groups, one level asked for: every fiber in it.
    let one = scratch("trx-one-level.png");
    let out = run(
        &[
            "render",
            trx,
            "--levels",
            "1",
            "--mode",
            "thesis",
            "--size",
            "64x64",
            "--validation",
            "-o",
            one.to_str().unwrap(),
        ],
        &[],
    );
    let text = assert_rendered(&out);
    assert!(text.contains("508 fibers") && text.contains("1 levels"), "{text}");
    assert!(text.contains("level1/sweep") && !text.contains("level2/"), "{text}");
    assert!(one.exists());
    // Two groups, three levels asked for.
    assert_one_sentence(
        &run(&["render", trx, "--levels", "3", "-o", scratch("trx-three.png").to_str().unwrap()], &[]),
        "too few for 3 levels",
    );
    // Six levels with six colours: the parser says what a level count is.
    let mut args = vec!["render", "--levels", "6"];
    args.extend(["--color", "1,0,0"].repeat(6));
    let out = run(&args, &[]);
    assert_one_sentence(&out, "the number of levels must be 1 to 4");
    assert_eq!(out.status.code(), Some(2));
    // Colours for another number of levels than the scene has.
    let ukf = common::data("ukf_seeds_tc.vtk");
    let colors = ["--color", "1,0,0", "--color", "0,1,0"];
    let args: Vec<&str> = ["render", ukf.to_str().unwrap(), "--levels", "3"].into_iter().chain(colors).collect();
    assert_one_sentence(&run(&args, &[]), "2 --color given for 3 levels");
}

#[test]
fn an_empty_level_is_skipped_in_every_mode() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    let ukf = ukf.to_str().unwrap();
    let modes: [&[&str]; 5] = [
        &["--mode", "thesis"],
        &[],
        &["--post", "compute"],
        &["--ssao", "global"],
        &["--mode", "fused", "--post", "compute"],
    ];
    for (n, mode) in modes.iter().enumerate() {
        // Above every fiber's uncertainty: level 2 holds none. Below: level 1.
        for (threshold, empty, drawn) in [("1e9", 2, 1), ("-1e9", 1, 2)] {
            let out = scratch(&format!("empty-{n}-{empty}.png"));
            let mut args = vec!["render", ukf, "--thresholds", threshold, "--size", "64x48", "--validation"];
            args.extend(mode.iter());
            args.extend(["--overwrite", "-o", out.to_str().unwrap()]);
            let text = assert_rendered(&run(&args, &[]));
            assert!(text.contains(&format!("note: level {empty} holds no fibers: it is not drawn")), "{text}");
            if n == 0 {
                assert!(
                    text.contains(&format!("level{drawn}/sweep")) && !text.contains(&format!("level{empty}/")),
                    "{text}"
                );
            }
            assert!(out.exists());
        }
    }
}

#[test]
fn print_plan_shows_each_pass_without_a_gpu() {
    let none = [("VK_DRIVER_FILES", "/nonexistent/icd.json"), ("VK_ICD_FILENAMES", "/nonexistent/icd.json")];
    let out = scratch("plan.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let plan = run(
        &[
            "render",
            ukf.to_str().unwrap(),
            "--print-plan",
            "--mode",
            "thesis",
            "--ssao",
            "global",
            "-o",
            out.to_str().unwrap(),
        ],
        &none,
    );
    let text = assert_rendered(&plan);
    let steps: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with(char::is_numeric)).collect();
    // The occluders, then per level geometry, neighbourhood, the pencil
    // style's fiber runs and the sweep that reads them.
    assert_eq!(steps.len(), 9, "{text}");
    assert!(steps[0].contains("writes occluders") && steps[0].ends_with("timed as occluders/geometry"), "{text}");
    assert!(steps[2].contains("occluderTex = occluders"), "{text}");
    assert!(steps[3].contains("writes runs (overwritten)") && steps[4].contains("runTex = runs"), "{text}");
    assert!(steps[8].contains("final colour (kept)"), "{text}");
    assert!(!out.exists());
}

/// `--lod 1` drops the points within a pixel of the fiber without them: on
/// ukf (300 points a fiber, 0.5 mm apart) most go, the triangles with them.
#[test]
fn level_of_detail_drops_points_within_a_pixel() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    let triangles = |text: &str| -> u64 {
        let tail = text.split("fibers, ").nth(1).expect("a triangle count");
        tail.split(' ').next().unwrap().parse().unwrap()
    };
    let mut drawn = Vec::new();
    for lod in [None, Some("1")] {
        let out = scratch(&format!("lod-{}.png", lod.unwrap_or("off")));
        let mut args = vec!["render", ukf.to_str().unwrap(), "--size", "320x240", "--validation", "--overwrite"];
        args.extend(["-o", out.to_str().unwrap()]);
        if let Some(px) = lod {
            args.extend(["--lod", px]);
        }
        let text = assert_rendered(&run(&args, &[]));
        if lod.is_some() {
            let kept = text.split("level of detail: ").nth(1).expect("a level-of-detail line");
            let numbers: Vec<u64> = kept.split(' ').filter_map(|w| w.parse().ok()).take(2).collect();
            assert!(numbers[0] * 4 < numbers[1], "{kept}");
        }
        drawn.push(triangles(&text));
    }
    assert!(drawn[1] * 4 < drawn[0], "{drawn:?}");
}

#[test]
fn each_style_takes_its_own_flags_and_stats_are_written() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    let ukf = ukf.to_str().unwrap();
    let out = scratch("style.png");
    let out = out.to_str().unwrap();
    assert_one_sentence(
        &run(&["render", ukf, "--outline-depth-threshold", "0.02", "-o", out], &[]),
        "--outline-depth-threshold is a --style thesis setting",
    );
    assert_one_sentence(
        &run(&["render", ukf, "--style", "thesis", "--wash", "0.5", "-o", out], &[]),
        "--wash is a --style pencil setting",
    );
    assert_one_sentence(&run(&["render", ukf, "--wash", "2", "-o", out], &[]), "must be 0 to 1");
    assert_one_sentence(
        &run(&["render", ukf, "--style", "thesis", "--taper", "0.5", "-o", out], &[]),
        "--taper is a --style pencil setting",
    );
    assert_one_sentence(
        &run(&["render", ukf, "--style", "thesis", "--tube-pixels", "2", "-o", out], &[]),
        "--tube-pixels is a --style pencil setting",
    );

    // --stats: the JSON has every measure, and the sentence repeats them.
    let stats = scratch("stats.json");
    let measured =
        run(&["render", ukf, "--size", "300x200", "-o", out, "--stats", stats.to_str().unwrap(), "--overwrite"], &[]);
    let text = assert_rendered(&measured);
    // ukf's density asks for 1.07 mm, thinner than 2.5 px at this size.
    assert!(text.contains("tubes of radius 1.22 mm"), "the pencil style's least radius on screen: {text}");
    let thin = run(&["render", ukf, "--size", "300x200", "-o", out, "--overwrite", "--tube-pixels", "0"], &[]);
    let text = assert_rendered(&thin);
    assert!(text.contains("tubes of radius 1.07 mm"), "the pencil style's radius from ukf's density: {text}");
    let asked = run(&["render", ukf, "--size", "300x200", "-o", out, "--overwrite", "--radius", "0.5"], &[]);
    assert!(assert_rendered(&asked).contains("tubes of radius 0.50 mm"), "--radius is the radius drawn");
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
    for key in [
        "orientation_agreement",
        "outline_share",
        "isolated_dark_pixels",
        "isolated_dark_kinds",
        "min_level_distance",
        "stroke_width",
    ] {
        assert!(!json[key].is_null(), "{key} missing: {json}");
    }
    assert_eq!(json["levels"].as_array().unwrap().len(), 2);
    assert!(json["drawn_pixels"].as_u64().unwrap() > 1000, "{json}");
    // An existing stats file is kept like any output.
    let other = scratch("style-other.png");
    let again = run(
        &["render", ukf, "--size", "300x200", "-o", other.to_str().unwrap(), "--stats", stats.to_str().unwrap()],
        &[],
    );
    assert_one_sentence(&again, "stats.json already exists");
    assert!(!other.exists(), "nothing is written when an output would be replaced");
}

#[test]
fn mono_with_four_levels_says_how_far_apart_they_can_lie() {
    let ukf = common::data("ukf_seeds_tc.vtk");
    for (levels, said) in [("3", false), ("4", true)] {
        let out = scratch(&format!("mono-{levels}.png"));
        let args = ["render", ukf.to_str().unwrap(), "--palette", "mono", "--levels", levels, "--size", "64x48"];
        let args: Vec<&str> =
            args.into_iter().chain(["--validation", "--overwrite", "-o", out.to_str().unwrap()]).collect();
        let text = assert_rendered(&run(&args, &[]));
        assert_eq!(text.contains("cannot all lie 25 apart"), said, "{levels} levels: {text}");
    }
}

#[test]
fn mono_refuses_direction_colours_in_render_and_view() {
    for command in ["render", "view"] {
        let out = run(&[command, "--palette", "mono", "--color-by", "direction"], &[]);
        assert_one_sentence(&out, "--palette mono draws in greys only: not with --color-by direction");
    }
}
