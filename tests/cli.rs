//! The binary's errors: one sentence, a non-zero exit, nothing overwritten.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

fn fiberpencil(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_fiberpencil"));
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
    assert_one_sentence(&fiberpencil(&["info", missing.to_str().unwrap()], &[]), "could not read");
    let bad = scratch("bad.vtk");
    std::fs::write(&bad, "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 1 1\n")
        .unwrap();
    assert_one_sentence(&fiberpencil(&["info", bad.to_str().unwrap()], &[]), "has no LINES");
    let empty = scratch("empty.vtk");
    std::fs::write(&empty, "# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 0 float\nLINES 0 0\n")
        .unwrap();
    let out = scratch("never.png");
    assert_one_sentence(
        &fiberpencil(&["render", empty.to_str().unwrap(), "-o", out.to_str().unwrap()], &[]),
        "holds no fibers",
    );
    let ukf = common::data("ukf_seeds_tc.vtk");
    assert_one_sentence(
        &fiberpencil(&["render", ukf.to_str().unwrap(), "--scalar", "FA", "-o", out.to_str().unwrap()], &[]),
        "no scalar named \"FA\"",
    );
    assert_one_sentence(
        &fiberpencil(&["render", ukf.to_str().unwrap(), "-o", "/nonexistent-folder/x.png"], &[]),
        "does not exist",
    );
    assert_one_sentence(
        &fiberpencil(&["render", "--levels", "5", "-o", out.to_str().unwrap()], &[]),
        "levels must be 1 to 4",
    );
    assert_one_sentence(
        &fiberpencil(&["render", "--disable-level", "3", "-o", out.to_str().unwrap()], &[]),
        "levels are 1 to 2",
    );
    assert!(!out.exists());
    // A wrong flag: clap's own message, and exit status 2.
    let wrong = fiberpencil(&["render", "--no-such-flag"], &[]);
    assert_eq!(wrong.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("--no-such-flag"));
}

#[test]
fn an_existing_output_is_not_overwritten() {
    let out = scratch("keep.png");
    std::fs::write(&out, b"the user's file").unwrap();
    let ukf = common::data("ukf_seeds_tc.vtk");
    assert_one_sentence(
        &fiberpencil(&["render", ukf.to_str().unwrap(), "-o", out.to_str().unwrap()], &[]),
        "already exists",
    );
    assert_eq!(std::fs::read(&out).unwrap(), b"the user's file");
}

#[test]
fn no_vulkan_driver_gives_one_sentence() {
    let out = scratch("nodriver.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let none = [("VK_DRIVER_FILES", "/nonexistent/icd.json"), ("VK_ICD_FILENAMES", "/nonexistent/icd.json")];
    let result = fiberpencil(&["render", ukf.to_str().unwrap(), "-o", out.to_str().unwrap()], &none);
    assert_one_sentence(&result, "Vulkan");
    assert!(!out.exists());
}

#[test]
fn render_writes_a_png_and_prints_pass_times() {
    let out = scratch("ukf.png");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let result = fiberpencil(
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
    for level in 1..=3 {
        for pass in ["geometry", "neighbourhood", "sweep"] {
            assert!(text.contains(&format!("level{level}/{pass}")), "{text}");
        }
    }
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
    let info = decoder.read_info().unwrap().info().clone();
    assert_eq!((info.width, info.height), (64, 48));
}
