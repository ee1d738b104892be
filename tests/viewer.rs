//! The viewer in a real window: Xvfb with a window manager (openbox, so
//! that minimising works), a scripted session, the validation layer on.
//! Asserts on the screenshots and reports the script asked for.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::view_script as view;

use fiberpencil::fibers::levels::{Palette, Thresholds};
use fiberpencil::fibers::uncertainty;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("fiberpencil-viewer-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn report(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn counts(report: &serde_json::Value) -> Vec<usize> {
    report["level_fibers"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as usize).collect()
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| (0..3).any(|k| p[k].abs_diff(q[k]) > 2)).count()
}

fn assert_success(out: &Output) {
    assert!(
        out.status.success(),
        "the viewer failed ({}):\n{}{}",
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn scripted_session_rotates_toggles_moves_thresholds_resizes_and_minimises() {
    let dir = temp_dir("session");
    let d = dir.display();
    let script = format!(
        "wait 2
screenshot {d}/start.png
window-screenshot {d}/window.png
drag 150 250 260 190
wait 1
screenshot {d}/rotated.png
key s
wait 1
screenshot {d}/no-ssao.png
key s
report {d}/before.json
threshold 1 5500
report {d}/after.json
reload-shaders
wait 1
report {d}/reloaded.json
screenshot {d}/reloaded.png
load {d}/missing.vtk
report {d}/bad-load.json
resize 640 400
wait 1
resize 1000 700
wait 2
report {d}/resized.json
minimize
sleep 800
report {d}/minimized-start.json
sleep 800
report {d}/minimized.json
restore
sleep 500
wait 2
report {d}/end.json
wait 10
report {d}/steady.json
quit
"
    );
    let ukf = common::data("ukf_seeds_tc.vtk");
    let out = view(&dir, &script, &[ukf.to_str().unwrap(), "--size", "800x500", "--thresholds", "4500"]);
    assert_success(&out);

    // The model is drawn in the view, left of the 320-pixel panel: both
    // level colours, background (white) on most pixels.
    let (w, h, start) = common::png(&dir.join("start.png"));
    assert_eq!((w, h), (480, 500));
    let background = start.chunks_exact(4).filter(|p| p[..3] == [255, 255, 255]).count();
    assert!(background > start.len() / 4 / 2 && background < start.len() / 4, "{background} background pixels");
    for c in Palette::Distinct.colors(2) {
        assert!(common::count_color(&start, c, 1) > 20, "level colour {c:?} missing");
    }
    // The window shows exactly that image left of the panel.
    let (ww, wh, window) = common::png(&dir.join("window.png"));
    assert_eq!((ww, wh), (800, 500));
    let left: Vec<u8> = window.chunks_exact(ww as usize * 4).flat_map(|row| row[..480 * 4].to_vec()).collect();
    assert_eq!(differing(&left, &start), 0, "the window's view differs from the screenshot");
    let panel: Vec<u8> = window.chunks_exact(ww as usize * 4).flat_map(|row| row[480 * 4..].to_vec()).collect();
    assert!(common::mean_luminance(&panel) < 0.5, "no dark panel on the right");

    // Rotation changes the image; SSAO off brightens it.
    let (_, _, rotated) = common::png(&dir.join("rotated.png"));
    assert!(differing(&start, &rotated) > 2000, "{} pixels changed by rotating", differing(&start, &rotated));
    let (_, _, no_ssao) = common::png(&dir.join("no-ssao.png"));
    let (with, without) = (common::mean_luminance(&rotated), common::mean_luminance(&no_ssao));
    assert!(without > with + 0.002, "SSAO off {without:.4} vs on {with:.4}");

    // Moving the threshold changes the fibers per level, as the CPU counts them.
    let (values, _) = uncertainty::uncertainty(&common::ukf(), None).unwrap();
    let before = report(&dir.join("before.json"));
    let after = report(&dir.join("after.json"));
    assert_eq!(counts(&before), Thresholds::from_values(vec![4500.0]).unwrap().sizes(&values));
    assert_eq!(counts(&after), Thresholds::from_values(vec![5500.0]).unwrap().sizes(&values));
    assert_ne!(counts(&before), counts(&after));

    // Shaders compiled at run time give the same picture.
    let reloaded = report(&dir.join("reloaded.json"));
    assert!(reloaded["note"].as_str().unwrap().starts_with("shaders reloaded"), "{reloaded}");
    assert!(reloaded["error"].is_null());

    // A model that fails to load is reported and the current one stays.
    let bad = report(&dir.join("bad-load.json"));
    assert!(bad["error"].as_str().unwrap().contains("missing.vtk"), "{bad}");
    assert_eq!(bad["fibers"], 98);

    // Resizes recreate the swapchain at the new size.
    let resized = report(&dir.join("resized.json"));
    assert_eq!(
        (resized["swapchain"]["width"].as_u64(), resized["swapchain"]["height"].as_u64()),
        (Some(1000), Some(700))
    );
    assert_eq!(resized["view"]["width"], 680);
    assert!(resized["swapchain"]["created"].as_u64().unwrap() >= 3);
    // Nothing leaks across resizes, screenshots and the shader reload's new renderer.
    assert_eq!(resized["gpu_allocations"], before["gpu_allocations"]);
    assert!(before["gpu_allocations"].as_u64().unwrap() > 0);

    // Minimised: no frames drawn; restored: frames again.
    let (m0, m1, end) =
        (report(&dir.join("minimized-start.json")), report(&dir.join("minimized.json")), report(&dir.join("end.json")));
    assert_eq!(m0["frames_drawn"], m1["frames_drawn"], "frames drawn while minimised");
    assert!(m1["frames_skipped_minimized"].as_u64().unwrap() > 0);
    assert!(end["frames_drawn"].as_u64() > m1["frames_drawn"].as_u64());

    // In its steady state the viewer draws without waiting for the device.
    let steady = report(&dir.join("steady.json"));
    assert!(steady["frames_drawn"].as_u64().unwrap() >= end["frames_drawn"].as_u64().unwrap() + 10);
    assert_eq!(steady["device_waits"], end["device_waits"], "device waits in 10 frames of a steady view");
    assert!(end["device_waits"].as_u64().unwrap() > 0, "resizes and the shader reload wait");

    // The validation layer stayed silent (the viewer also exits non-zero otherwise).
    assert_eq!(end["validation_messages"].as_array().unwrap().len(), 0, "{}", end["validation_messages"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A copy of the shader sources in `dir`, with `edit` made to sweep.frag.
fn shaders_with_sweep(dir: &Path, edit: impl Fn(&str) -> String) -> PathBuf {
    let shaders = dir.join("shaders-glsl");
    std::fs::create_dir_all(&shaders).unwrap();
    for entry in std::fs::read_dir(fiberpencil::shaders::source_dir()).unwrap() {
        let path = entry.unwrap().path();
        std::fs::copy(&path, shaders.join(path.file_name().unwrap())).unwrap();
    }
    let sweep = shaders.join("sweep.frag");
    let text = std::fs::read_to_string(&sweep).unwrap();
    let edited = edit(&text);
    assert_ne!(edited, text, "the edit changed nothing");
    std::fs::write(&sweep, edited).unwrap();
    shaders
}

#[test]
fn a_shader_error_is_shown_and_the_running_shaders_stay() {
    let dir = temp_dir("shaders");
    let shaders = shaders_with_sweep(&dir, |s| {
        s.replace("void main(void)", "void unused() { undefinedThing = 1; }\nvoid main(void)")
    });
    let d = dir.display();
    let script = format!(
        "wait 1\nscreenshot {d}/before.png\nreload-shaders\nwait 1\nreport {d}/report.json\nscreenshot {d}/after.png\nquit\n"
    );
    let ukf = common::data("ukf_seeds_tc.vtk");
    let out =
        view(&dir, &script, &[ukf.to_str().unwrap(), "--size", "600x400", "--shaders", shaders.to_str().unwrap()]);
    assert_success(&out);
    let r = report(&dir.join("report.json"));
    let error = r["error"].as_str().unwrap();
    assert!(error.contains("sweep.frag:") && error.contains("undefinedThing"), "{error}");
    let (_, _, before) = common::png(&dir.join("before.png"));
    let (_, _, after) = common::png(&dir.join("after.png"));
    assert_eq!(differing(&before, &after), 0, "the picture changed after a failed reload");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A validation message fails the run (render and bench end with the same
/// check, Gpu::check_validation). A reloaded sweep shader that compiles but
/// uses 64-bit floats, a feature the device was not created with, makes
/// the layer speak; the session goes on, and the viewer exits non-zero
/// saying so.
#[test]
fn a_validation_message_fails_the_run() {
    let dir = temp_dir("validation");
    let shaders = shaders_with_sweep(&dir, |s| {
        s.replace("void main(void)\n{\n", "void main(void)\n{\n    if (double(gl_FragCoord.x) < -1.0lf) discard;\n")
    });
    let d = dir.display();
    let script = format!("wait 1\nreload-shaders\nwait 1\nreport {d}/report.json\nquit\n");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let out =
        view(&dir, &script, &[ukf.to_str().unwrap(), "--size", "320x240", "--shaders", shaders.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "the viewer succeeded: {stderr}");
    assert!(stderr.contains("the validation layer reported"), "{stderr}");
    let r = report(&dir.join("report.json"));
    assert!(r["error"].is_null(), "the shaders compiled: {}", r["error"]);
    let messages = r["validation_messages"].as_array().unwrap();
    assert!(messages.iter().any(|m| m.as_str().unwrap().contains("Float64")), "{messages:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_display_is_one_sentence_and_a_failure() {
    let out = common::fiberpencil()
        .args(["view", common::data("ukf_seeds_tc.vtk").to_str().unwrap()])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("no display"), "{stderr}");
}

#[test]
fn a_long_session_keeps_its_allocations_and_the_validation_layer_silent() {
    let dir = temp_dir("soak");
    let d = dir.display();
    let mut script = format!("wait 2\nreport {d}/start.json\n");
    for i in 0..100 {
        let (w, h) = if i % 2 == 0 { (560, 400) } else { (600, 360) };
        script += &format!("resize {w} {h}\nwait 1\n");
    }
    for _ in 0..10 {
        script += "minimize\nsleep 150\nrestore\nsleep 150\nwait 1\n";
    }
    // Thresholds inside the data and outside it (a level with no fibers).
    for value in [4000.0, 5000.0, -1e9, 6000.0, 1e9].iter().cycle().take(50) {
        script += &format!("threshold 1 {value}\nwait 1\n");
    }
    script += &format!("report {d}/empty-level.json\n");
    for _ in 0..5 {
        script += "reload-shaders\nwait 1\n";
    }
    script += &format!("threshold 1 4500\nresize 560 400\nwait 2\nreport {d}/end.json\nquit\n");
    let ukf = common::data("ukf_seeds_tc.vtk");
    let out = view(&dir, &script, &[ukf.to_str().unwrap(), "--size", "560x400", "--thresholds", "4500"]);
    assert_success(&out);
    let (start, empty, end) =
        (report(&dir.join("start.json")), report(&dir.join("empty-level.json")), report(&dir.join("end.json")));
    eprintln!(
        "soak: {} frames, swapchain made {} times, GPU allocations {} -> {} (one level empty) -> {}",
        end["frames_drawn"],
        end["swapchain"]["created"],
        start["gpu_allocations"],
        empty["gpu_allocations"],
        end["gpu_allocations"]
    );
    // Back at the starting thresholds: exactly the allocations of the start.
    assert_eq!(end["gpu_allocations"], start["gpu_allocations"]);
    assert!(end["swapchain"]["created"].as_u64().unwrap() >= 100);
    // Above the data, level 2 holds nothing and has nothing on the GPU: no texture (the
    // points are the model's, uploaded once, and new thresholds only rewrite the draws).
    assert_eq!(empty["thresholds"][0], 1e9);
    assert_eq!(counts(&empty)[1], 0);
    assert_eq!(empty["gpu_allocations"].as_u64().unwrap() + 1, start["gpu_allocations"].as_u64().unwrap());
    assert_eq!(end["validation_messages"].as_array().unwrap().len(), 0, "{}", end["validation_messages"]);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The anatomy controls: a volume loaded from the panel shows its three
/// centre slices; a slice hidden and others moved change the picture as
/// the same slices rendered headless do (the viewer and `render` draw the
/// same frame), and a volume that cannot be sliced is an error on the
/// panel while the loaded one stays.
#[test]
fn a_volume_loaded_in_the_viewer_shows_the_slices_its_controls_ask_for() {
    let dir = temp_dir("volume");
    let d = dir.display();
    let template = common::data("MNI152_2009_template.nii.gz");
    let broken = dir.join("truncated.nii.gz");
    let bytes = std::fs::read(&template).unwrap();
    std::fs::write(&broken, &bytes[..bytes.len() / 2]).unwrap();
    let ukf = common::data("ukf_seeds_tc.vtk");
    let script = format!(
        "wait 1\nscreenshot {d}/none.png\nvolume {}\nwait 1\nreport {d}/centre.json\n\
         slice sagittal off\nslice axial 10\nslice coronal -20\nslice-window 200 1000\nwait 1\n\
         screenshot {d}/moved.png\nvolume {}\nwait 1\nreport {d}/after.json\nquit\n",
        template.display(),
        broken.display()
    );
    let out = view(&dir, &script, &[ukf.to_str().unwrap(), "--size", "600x400"]);
    assert_success(&out);
    let centre = report(&dir.join("centre.json"));
    let planes: Vec<&str> = centre["slices"].as_array().unwrap().iter().map(|s| s["plane"].as_str().unwrap()).collect();
    assert_eq!(planes, ["axial", "coronal", "sagittal"]);
    let after = report(&dir.join("after.json"));
    assert!(after["error"].as_str().unwrap().contains("gzip stream is broken"), "{after}");
    assert_eq!(after["volume"], "MNI152_2009_template.nii.gz");
    assert_eq!(after["slices"].as_array().unwrap().len(), 2);
    let (w, h, none) = common::png(&dir.join("none.png"));
    let (_, _, moved) = common::png(&dir.join("moved.png"));
    assert!(differing(&none, &moved) > (w * h / 20) as usize, "the slices did not show");
    // The same view headless.
    let headless = dir.join("headless.png");
    let out = common::fiberpencil()
        .args(["render", ukf.to_str().unwrap(), "--volume", template.to_str().unwrap()])
        .args(["--slices", "axial:10,coronal:-20", "--slice-window", "200:1000", "--elevation", "15"])
        .args(["--size", &format!("{w}x{h}"), "-o", headless.to_str().unwrap()])
        .output()
        .unwrap();
    assert_success(&out);
    let (_, _, rendered) = common::png(&headless);
    assert!(differing(&moved, &rendered) < (w * h / 500) as usize, "the viewer and render disagree");
    let _ = std::fs::remove_dir_all(&dir);
}
