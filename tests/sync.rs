//! The renderer under the validation layer's synchronisation validation:
//! every frame plan's barriers checked for hazards. Each case runs the
//! binary as a user does (FIBERPENCIL_VALIDATION=1) with
//! VK_LAYER_SETTINGS_PATH naming a settings file of its own that turns
//! synchronisation validation on and logs every message, INFO included,
//! to a file. A case passes when the binary succeeded (it fails on any
//! message its messenger receives) and the log holds the layer's status
//! line naming synchronisation validation among its enables (the setting
//! was in force) and no SYNC- message. A planted hazard shows that both
//! the log and the messenger receive SYNC- messages under these settings.

mod common;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use ash::vk;
use common::process::{run_with, Run};
use common::Scratch;
use fiberpencil::gpu::Buffer;
use gpu_allocator::MemoryLocation;

/// The size of every picture: small, the hazards do not depend on it.
const SIZE: &str = "160x120";

/// What the layer's status line says when synchronisation validation is on.
const SYNC_ENABLE: &str = "VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION";

/// Set in the planted hazard's child process.
const CHILD: &str = "FIBERPENCIL_SYNC_CHILD";

/// A scratch folder holding the layer's settings file, which turns on
/// synchronisation validation and logs every message to `log.txt` beside it.
struct SyncLog(Scratch);

impl SyncLog {
    fn new(name: &str) -> SyncLog {
        let dir = Scratch::new(&format!("sync-{name}"));
        let log = dir.path("log.txt");
        let settings = format!(
            "khronos_validation.enables = {SYNC_ENABLE}_EXT\n\
             khronos_validation.debug_action = VK_DBG_LAYER_ACTION_LOG_MSG\n\
             khronos_validation.log_filename = {}\n\
             khronos_validation.report_flags = info,warn,perf,error\n",
            log.display()
        );
        dir.write("vk_layer_settings.txt", settings);
        SyncLog(dir)
    }

    fn path(&self, name: &str) -> PathBuf {
        self.0.path(name)
    }

    /// The folder, as an argument.
    fn dir(&self) -> String {
        self.path("log.txt").parent().unwrap().display().to_string()
    }

    /// The environment that points the layer at the settings file.
    fn env(&self) -> (&'static str, String) {
        ("VK_LAYER_SETTINGS_PATH", self.path("vk_layer_settings.txt").display().to_string())
    }

    /// The log, after asserting that it shows the settings were in force:
    /// the status line lists synchronisation validation among the enables.
    fn read_in_force(&self) -> String {
        let log = std::fs::read_to_string(self.path("log.txt"))
            .unwrap_or_else(|e| panic!("no validation log ({e}): the settings file was not read"));
        let enables = log.lines().find(|l| l.trim_start().starts_with("Current Enables:"));
        assert!(
            enables.is_some_and(|l| l.contains(SYNC_ENABLE)),
            "the layer's status line does not enable synchronisation validation:\n{log}"
        );
        log
    }

    /// The log's SYNC- messages.
    fn sync_lines(log: &str) -> Vec<&str> {
        log.lines().filter(|l| l.contains("SYNC-")).collect()
    }

    /// Asserts the settings were in force and the layer reported no hazard.
    fn assert_clean(&self, what: &str) {
        let log = self.read_in_force();
        let hazards = Self::sync_lines(&log);
        assert!(hazards.is_empty(), "{what}: {} SYNC- messages:\n{}", hazards.len(), hazards.join("\n"));
    }
}

/// Runs `program args` under `log`'s settings with `env` besides, killed
/// after two minutes.
fn run_under(log: &SyncLog, program: &str, args: &[String], env: &[(&str, &str)]) -> Run {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (settings, cache) = (log.env(), log.path("cache").display().to_string());
    let mut all = vec![(settings.0, settings.1.as_str()), ("XDG_CACHE_HOME", cache.as_str())];
    all.extend_from_slice(env);
    run_with(program, &args, &all, false, Duration::from_secs(120))
}

/// Runs `fiberpencil ARGS` (in which `{dir}` stands for the case's scratch
/// folder) and asserts that it succeeded and the layer saw no hazard.
fn assert_hazard_free(name: &str, args: &[&str]) {
    let log = SyncLog::new(name);
    let args: Vec<String> = args.iter().map(|a| a.replace("{dir}", &log.dir())).collect();
    let run = run_under(&log, env!("CARGO_BIN_EXE_fiberpencil"), &args, &[]);
    assert_eq!(run.code, Some(0), "{name}: fiberpencil {args:?} failed:\n{}{}", run.stdout, run.stderr);
    log.assert_clean(name);
}

/// `render ARGS` of 2 levels at `SIZE` into the case's folder.
fn render(name: &str, args: &[&str]) {
    let mut all = vec!["render", "--size", SIZE, "--levels", "2", "-o", "{dir}/out.png"];
    all.extend_from_slice(args);
    assert_hazard_free(name, &all);
}

/// Runs `cases` on as many threads as there are cores.
fn in_parallel(cases: &[(String, Vec<&str>)]) {
    let next = AtomicUsize::new(0);
    let threads = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| {
                while let Some((name, args)) = cases.get(next.fetch_add(1, Ordering::Relaxed)) {
                    render(name, args);
                }
            });
        }
    });
}

/// Two fills of one buffer with no barrier between: a write-after-write
/// hazard. Run only as the child of `a_planted_hazard_reaches_the_log_and_the_messenger`,
/// where it asserts that the messenger received it.
#[test]
fn planted_hazard_child() {
    if std::env::var_os(CHILD).is_none() {
        return;
    }
    let gpu = common::gpu();
    let usage = vk::BufferUsageFlags::TRANSFER_DST;
    let buffer = Buffer::new(&gpu, "planted", 1024, usage, MemoryLocation::GpuOnly).unwrap();
    gpu.one_shot(|cmd| {
        // SAFETY: a live buffer made with TRANSFER_DST, recorded into a command buffer in recording.
        unsafe {
            gpu.device.cmd_fill_buffer(cmd, *buffer.buffer, 0, vk::WHOLE_SIZE, 1);
            gpu.device.cmd_fill_buffer(cmd, *buffer.buffer, 0, vk::WHOLE_SIZE, 2);
        }
    })
    .unwrap();
    let messages = gpu.validation_messages();
    assert!(messages.iter().any(|m| m.contains("SYNC-HAZARD-WRITE-AFTER-WRITE")), "the messenger got {messages:?}");
}

/// The check can fail: under the same settings a planted hazard is
/// logged, and the messenger (through which the binary fails) gets it too.
#[test]
fn a_planted_hazard_reaches_the_log_and_the_messenger() {
    let log = SyncLog::new("planted");
    let me = std::env::current_exe().unwrap();
    let args = ["planted_hazard_child", "--exact", "--nocapture"].map(String::from);
    let run = run_under(&log, me.to_str().unwrap(), &args, &[(CHILD, "1")]);
    assert_eq!(run.code, Some(0), "the child failed:\n{}{}", run.stdout, run.stderr);
    assert!(run.stdout.contains("1 passed"), "the child test did not run:\n{}", run.stdout);
    let text = log.read_in_force();
    let hazards = SyncLog::sync_lines(&text);
    assert!(hazards.iter().any(|l| l.contains("SYNC-HAZARD-WRITE-AFTER-WRITE")), "not logged:\n{text}");
}

/// Every frame plan's choices: mode x post x style x G-buffer format,
/// of the embedded scene (over 2^19 triangles a level: lavapipe's tube
/// passes end and begin their render pass again), with global SSAO's
/// depth pre-pass, with a volume's slices besides, opaque and seen
/// through (with direction colours).
#[test]
fn every_mode_post_style_and_gbuffer_is_hazard_free() {
    let mut cases = Vec::new();
    for mode in ["thesis", "fused"] {
        for post in ["fragment", "compute"] {
            for style in ["pencil", "thesis"] {
                for gbuffer in ["rgba32f", "rgba16f"] {
                    let args = vec!["--mode", mode, "--post", post, "--style", style, "--gbuffer", gbuffer];
                    cases.push((format!("{mode}-{post}-{style}-{gbuffer}"), args));
                }
            }
        }
    }
    cases.push(("ssao-global".into(), vec!["--mode", "thesis", "--style", "thesis", "--ssao", "global"]));
    let volume = common::data("MNI152_2009_template.nii.gz").display().to_string();
    for (mode, post) in [("thesis", "fragment"), ("fused", "compute")] {
        let args = vec!["--mode", mode, "--post", post, "--volume", volume.as_str()];
        cases.push((format!("volume-{mode}-{post}"), args));
        // See-through slices: their layer and their pass over the final image after the sweeps.
        let mut see_through = cases.last().unwrap().1.clone();
        see_through.extend(["--slice-opacity", "0.5", "--color-by", "direction"]);
        cases.push((format!("see-through-{mode}-{post}"), see_through));
    }
    in_parallel(&cases);
}

/// Many frames drawn by one session.
#[test]
fn a_turntable_is_hazard_free() {
    let args = ["render", "--size", SIZE, "--levels", "2", "--turntable", "3", "--frames-dir", "{dir}/frames"];
    assert_hazard_free("turntable", &args);
}

/// Frames pipelined (both frame slots busy, as the viewer runs them), in
/// both post modes, with the passes isolated too.
#[test]
fn pipelined_frames_are_hazard_free() {
    let args = [
        "bench",
        "--pipelined",
        "--levels",
        "1,2",
        "--kernels",
        "7",
        "--sizes",
        "64x64",
        "--posts",
        "fragment,compute",
        "--frames",
        "4",
        "--warmup",
        "1",
    ];
    assert_hazard_free("pipelined", &args);
    assert_hazard_free("pipelined-isolated", &[&args[..], &["--isolate-passes"]].concat());
}

/// Uploads: a generated model of 4.5 M points (72 MB at 16 bytes a point,
/// more than one `STAGING_BYTES` chunk), and a scene whose points a level
/// of detail reduced.
#[test]
fn uploads_are_hazard_free() {
    const { assert!(90_000 * 50 * 16 > fiberpencil::gpu::memory::STAGING_BYTES, "the upload takes more than one chunk") };
    in_parallel(&[("synthetic".into(), vec!["--model", "synthetic:90000x50"]), ("lod".into(), vec!["--lod", "1"])]);
}

/// The viewer's scripted session on Xvfb with openbox (as tests/viewer.rs
/// runs it): swapchain frames, mode and level changes, new thresholds, a
/// volume, a resize, another model and a minimised window.
#[test]
fn the_viewer_session_is_hazard_free() {
    let log = SyncLog::new("viewer");
    let volume = common::data("MNI152_2009_template.nii.gz");
    let trx = common::data("afq_arcuate.trx");
    let script = format!(
        "wait 3\ndrag 150 250 260 190\nwait 1\nkey m\nwait 1\nkey +\nwait 1\nthreshold 1 5500\nwait 1\n\
         volume {}\nwait 2\nresize 640 400\nwait 2\nload {}\nwait 2\nminimize\nsleep 300\nrestore\nwait 2\nquit\n",
        volume.display(),
        trx.display()
    );
    let script = log.0.write("script.txt", script);
    let ukf = common::data("ukf_seeds_tc.vtk");
    let view = [env!("CARGO_BIN_EXE_fiberpencil"), "view", common::s(&ukf), "--size", "800x500", "--validation"];
    let mut words: Vec<String> = view.iter().map(|w| format!("'{w}'")).collect();
    words.extend(["--script".into(), format!("'{}'", script.display())]);
    let session = format!("openbox >/dev/null 2>&1 & sleep 1; {}", words.join(" "));
    let args = ["-a", "-s", "-screen 0 1600x1000x24", "sh", "-c", &session].map(String::from);
    let run = run_under(&log, "xvfb-run", &args, &[]);
    assert_eq!(
        run.code,
        Some(0),
        "the viewer failed (xvfb-run, xauth, openbox installed?):\n{}{}",
        run.stdout,
        run.stderr
    );
    log.assert_clean("viewer");
}
