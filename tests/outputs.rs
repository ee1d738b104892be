//! One rule for every output (src/output.rs), as docs/RELIABILITY.md states
//! it: an input is never an output, two outputs never one file, only
//! regular files are replaced (a device or FIFO is written to as it is),
//! a new file follows the umask and a replaced one keeps its mode and hard
//! links, and Ctrl-C leaves no temporary behind.

mod common;

use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::PathBuf;
use std::time::Duration;

use common::process::{fiberpencil, run_with};
use common::s;

fn scratch(name: &str) -> PathBuf {
    common::scratch("outputs", name)
}

fn bundle() -> String {
    common::data("ukf_seeds_tc.vtk").display().to_string()
}

#[test]
fn an_input_is_never_an_output_through_any_path_or_link() {
    let input = scratch("in.vtk");
    std::fs::copy(bundle(), &input).unwrap();
    let before = std::fs::read(&input).unwrap();
    let link = scratch("link.vtk");
    std::os::unix::fs::symlink(&input, &link).unwrap();
    let hard = scratch("hard.vtk");
    std::fs::hard_link(&input, &hard).unwrap();
    let dotted = input.parent().unwrap().join(".").join("in.vtk");
    for output in [&input, &link, &hard, &dotted] {
        fiberpencil(&["render", s(&input), "--size", "32x32", "-o", s(output), "--overwrite"])
            .failed_with("an input of this run: choose another path for the output");
    }
    let volume = common::data("MNI152_2009_template.nii.gz");
    fiberpencil(&["render", "--volume", s(&volume), "--size", "32x32", "-o", s(&volume), "--overwrite"])
        .failed_with("an input of this run");
    fiberpencil(&["bench", s(&input), "--json", s(&link), "--overwrite", "--sizes", "8x8", "--levels", "1"])
        .failed_with("an input of this run");
    assert_eq!(std::fs::read(&input).unwrap(), before);
}

#[test]
fn two_outputs_never_name_one_file() {
    let out = scratch("both.png");
    fiberpencil(&["render", &bundle(), "--size", "32x32", "-o", s(&out), "--stats", s(&out)]).failed_with(&format!(
        "-o {} and --stats {} name the same file: give each output its own",
        s(&out),
        s(&out)
    ));
    assert!(!out.exists(), "nothing is written");
    let json = scratch("report.json");
    let dotted = json.parent().unwrap().join(".").join("report.json");
    fiberpencil(&["bench", &bundle(), "--json", s(&json), "--markdown", s(&dotted), "--sizes", "8x8"])
        .failed_with("name the same file");
    assert!(!json.exists());
}

#[test]
fn only_regular_files_are_replaced() {
    // A device is written to as it is, and stays a device.
    fiberpencil(&["render", &bundle(), "--size", "32x32", "-o", "/dev/null", "--overwrite"]).succeeded();
    fiberpencil(&["render", &bundle(), "--size", "32x32", "-o", "/dev/null"]).succeeded();
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    fiberpencil(&["bench", &bundle(), "--json", "/dev/full", "--sizes", "8x8", "--levels", "1", "--frames", "1"])
        .failed_with("could not write /dev/full: No space left on device");
    let folder = scratch("a-folder");
    std::fs::create_dir_all(&folder).unwrap();
    fiberpencil(&["render", &bundle(), "--size", "32x32", "-o", s(&folder), "--overwrite"])
        .failed_with(&format!("{} is a folder: give a file's path", s(&folder)));
}

#[test]
fn new_files_follow_the_umask_and_replaced_ones_keep_mode_and_links() {
    let out = scratch("mode.png");
    let sh = |umask: &str, extra: &str| {
        let script = format!(
            "umask {umask}; exec {} render {} --size 32x32 -o {} {extra}",
            env!("CARGO_BIN_EXE_fiberpencil"),
            bundle(),
            s(&out)
        );
        run_with("sh", &["-c", &script], &[], false, Duration::from_secs(120))
    };
    sh("022", "").succeeded();
    assert_eq!(std::fs::metadata(&out).unwrap().permissions().mode() & 0o777, 0o644);
    std::fs::remove_file(&out).unwrap();
    sh("077", "").succeeded();
    assert_eq!(std::fs::metadata(&out).unwrap().permissions().mode() & 0o777, 0o600);
    // Replaced: its mode stays, whatever the umask, and so do its hard links.
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o640)).unwrap();
    let link = scratch("mode-link.png");
    std::fs::hard_link(&out, &link).unwrap();
    std::fs::write(&out, b"old").unwrap();
    sh("022", "--overwrite").succeeded();
    let m = std::fs::metadata(&out).unwrap();
    assert_eq!(m.permissions().mode() & 0o777, 0o640);
    assert_eq!(m.nlink(), 2);
    assert_eq!(std::fs::read(&link).unwrap(), std::fs::read(&out).unwrap());
    assert!(std::fs::read(&out).unwrap().starts_with(b"\x89PNG"));
    // Without a hard link: replaced by rename, the mode kept.
    std::fs::remove_file(&link).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o604)).unwrap();
    sh("077", "--overwrite").succeeded();
    assert_eq!(std::fs::metadata(&out).unwrap().permissions().mode() & 0o777, 0o604);
}

#[test]
fn ctrl_c_while_writing_leaves_no_temporary() {
    let folder = scratch("interrupted");
    std::fs::create_dir_all(&folder).unwrap();
    let out = folder.join("big.png");
    let temporaries = || -> Vec<String> {
        std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.starts_with(".fiberpencil-"))
            .collect()
    };
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_fiberpencil"))
        .args(["render", &bundle(), "--size", "3000x3000", "--overwrite", "-o", s(&out)])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Interrupted the moment its temporary appears, while the PNG is written.
    let started = std::time::Instant::now();
    while temporaries().is_empty() {
        assert!(child.try_wait().unwrap().is_none(), "the render ended before its temporary was seen");
        assert!(started.elapsed() < Duration::from_secs(60), "no temporary appeared");
        std::thread::sleep(Duration::from_millis(1));
    }
    // SAFETY: a plain kill(2) of our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "interrupted");
    assert!(temporaries().is_empty(), "left behind: {:?}", temporaries());
    assert!(!out.exists(), "nothing half-written is renamed into place");
}
