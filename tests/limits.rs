//! The memory budget knows the machine and covers the picture's targets;
//! what cannot be measured or compared is an error, not NaN with exit 0;
//! values a user types wrong get their own sentence (docs/RELIABILITY.md).

mod common;

use std::path::{Path, PathBuf};
use std::time::Duration;

use common::process::{fiberpencil, run_with, Run};
use common::s;

/// `fiberpencil ARGS` in a shell that first runs `limit` (a ulimit).
fn limited(limit: &str, args: &str) -> Run {
    let script = format!("{limit}; exec {} {args}", env!("CARGO_BIN_EXE_fiberpencil"));
    run_with("sh", &["-c", &script], &[], false, Duration::from_secs(120))
}

fn scratch(name: &str) -> PathBuf {
    common::scratch("limits", name)
}

fn bundle() -> String {
    common::data("ukf_seeds_tc.vtk").display().to_string()
}

#[test]
fn a_picture_past_the_budget_is_refused_before_any_allocation() {
    let out = scratch("huge.png");
    fiberpencil(&["render", &bundle(), "--size", "8192x8192", "--max-memory", "1", "-o", s(&out)])
        .failed_with("a 8192x8192 picture's targets would take 5.50 GiB, more than the memory budget of 1.00 GiB")
        .under_mib(300.0);
    assert!(!out.exists());
}

#[test]
fn the_budget_knows_the_memory_the_process_may_take() {
    // 12 GB of points under a 4 GB address-space limit: the budget is the limit.
    limited("ulimit -v 4000000", "info --model synthetic:100000000x10")
        .failed_with("its points would take 11.18 GiB, more than the memory budget of 3.81 GiB")
        .under_mib(100.0);
    // Past it on purpose (--max-memory), the allocation fails in one sentence, not an abort.
    limited("ulimit -v 4000000", "info --model synthetic:100000000x10 --max-memory 100")
        .failed_with("cannot be allocated on this machine")
        .under_mib(100.0);
}

#[test]
fn what_cannot_be_measured_or_compared_is_an_error() {
    // A model of fibers that are one point each: nothing to time.
    let flat = scratch("points.vtk");
    std::fs::write(
        &flat,
        "# vtk DataFile Version 3.0\nflat\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0 0 1 1 1\nLINES 2 4\n1 0\n1 1\n",
    )
    .unwrap();
    fiberpencil(&["bench", s(&flat), "--sizes", "8x8", "--levels", "1", "--frames", "1"]).failed_with(
        "the model has no tube to draw (each fiber is one point, or one repeated): there is nothing to time",
    );
    // A report whose medians are 0 cannot be compared, even under --fail-above.
    let json = scratch("report.json");
    fiberpencil(&["bench", &bundle(), "--sizes", "8x8", "--levels", "1", "--frames", "2", "--json", s(&json)])
        .succeeded();
    let text = std::fs::read_to_string(&json).unwrap();
    let zeroed = scratch("zeroed.json");
    let median = text.find("\"median\": ").expect("a median in the report");
    let end = median + text[median..].find([',', '\n']).unwrap();
    std::fs::write(&zeroed, format!("{}\"median\": 0.0{}", &text[..median], &text[end..])).unwrap();
    fiberpencil(&["bench-compare", s(&json), s(&zeroed), "--fail-above", "5"])
        .failed_with("has a median of 0 ms in report B: no ratio can be taken of it");
    fiberpencil(&["bench-compare", s(&json), s(&json), "--fail-above", "5"]).succeeded();
}

#[test]
fn values_typed_wrong_get_their_own_sentence() {
    let out = scratch("never.png");
    fiberpencil(&["render", &bundle(), "--color", "-1,0,0", "-o", s(&out)])
        .failed_with("a colour is three numbers in 0..1 like 1,0.5,0");
    fiberpencil(&["render", &bundle(), "--outline-size", "-5", "-o", s(&out)])
        .failed_with("--outline-size must be 0 to 3 for a 7x7 kernel");
    fiberpencil(&[
        "render",
        &bundle(),
        "--disable-level",
        "1",
        "--disable-level",
        "2",
        "--allow-empty",
        "--stats",
        s(&scratch("s.json")),
        "-o",
        s(&out),
    ])
    .failed_with("--stats measures the fibers drawn, and no level is drawn");
    assert!(!out.exists());
}

/// The bundle as a legacy ASCII VTK with its points scaled by `scale`.
fn bundle_scaled(scale: f32, name: &str) -> PathBuf {
    let f = common::ukf();
    let mut text =
        format!("# vtk DataFile Version 3.0\nscaled\nASCII\nDATASET POLYDATA\nPOINTS {} float\n", f.points.len());
    for p in f.points.iter() {
        text += &format!("{} {} {}\n", p.x * scale, p.y * scale, p.z * scale);
    }
    let n = f.len();
    text += &format!("LINES {n} {}\n", n + f.points.len());
    for i in 0..n {
        let ids: Vec<String> = (f.offsets[i]..f.offsets[i + 1]).map(|k| k.to_string()).collect();
        text += &format!("{} {}\n", ids.len(), ids.join(" "));
    }
    let path = scratch(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The share of a PNG's pixels that are not the white background.
fn covered(path: &Path) -> f64 {
    let (w, h, rgba) = common::png(path);
    rgba.chunks_exact(4).filter(|p| p[..3] != [255, 255, 255]).count() as f64 / (w * h) as f64
}

#[test]
fn a_tractogram_in_metres_is_warned_of_and_drawn_at_its_own_scale() {
    let (mm, metres) = (bundle_scaled(1.0, "mm.vtk"), bundle_scaled(0.001, "m.vtk"));
    for style in ["pencil", "thesis"] {
        let (a, b) = (scratch("mm.png"), scratch("m.png"));
        fiberpencil(&["render", s(&mm), "--style", style, "--size", "96x64", "-o", s(&a)]).succeeded();
        let run = fiberpencil(&["render", s(&metres), "--style", style, "--size", "96x64", "-o", s(&b)]);
        run.succeeded();
        assert!(run.stderr.contains("are they in millimetres?"), "{}", run.stderr);
        // Drawn as the bundle, not as tube interiors filling the frame (the
        // thesis's 0.35 mm radius shrinks to a twentieth of the span).
        let (ca, cb) = (covered(&a), covered(&b));
        assert!(cb < 2.5 * ca && cb < 0.5, "{style}: {ca:.3} of the picture in mm, {cb:.3} in metres");
    }
}

#[test]
fn a_small_file_of_reused_indices_is_no_memory_bomb() {
    use std::io::Write as _;
    // One LINES cell of 8,000,000 indices over 3 points: 16 MB of text, 23 KB gzipped.
    let n = 8_000_000;
    let mut text = format!(
        "# vtk DataFile Version 3.0\nbomb\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n0 0 0\n1 0 0\n0 1 0\nLINES 1 {}\n{n}",
        n + 1
    );
    text.reserve(2 * n + 2);
    for i in 0..n {
        text.push(' ');
        text.push(char::from(b'0' + (i % 3) as u8));
    }
    text.push('\n');
    let path = scratch("bomb.vtk.gz");
    let mut gz = flate2::write::GzEncoder::new(std::fs::File::create(&path).unwrap(), flate2::Compression::best());
    gz.write_all(text.as_bytes()).unwrap();
    gz.finish().unwrap();
    assert!(std::fs::metadata(&path).unwrap().len() < 100_000);
    fiberpencil(&["info", s(&path)])
        .failed_with("its LINES' 8000000 point references would take 91.6 MiB, past the 64.0 MiB a file of 15.3 MiB may expand to")
        .under_mib(200.0);
}

#[test]
fn one_long_streamline_keeps_the_bound_of_many_short_ones() {
    // One streamline of 2,000,000 points (a widening spiral), as a TRX folder.
    let n = 2_000_000usize;
    let folder = scratch("long_trx");
    let _ = std::fs::remove_dir_all(&folder);
    std::fs::create_dir_all(&folder).unwrap();
    let mut positions = Vec::with_capacity(12 * n);
    for i in 0..n {
        let (f, t) = (i as f32 / n as f32, i as f32 / n as f32 * std::f32::consts::TAU * 50.0);
        for v in [60.0 * t.cos() * f, 60.0 * t.sin() * f, 80.0 * f - 40.0] {
            positions.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(folder.join("positions.3.float32"), positions).unwrap();
    std::fs::write(folder.join("offsets.uint32"), 0u32.to_le_bytes()).unwrap();
    std::fs::write(folder.join("header.json"), format!(r#"{{"NB_STREAMLINES": 1, "NB_VERTICES": {n}}}"#)).unwrap();
    let out = scratch("long.png");
    // The bound of docs/BENCHMARKS.md: 3 x 12 bytes a point + 300 MB.
    let bound = (3.0 * 12.0 * n as f64 + 300e6) / 1048576.0;
    fiberpencil(&["render", s(&folder), "--levels", "1", "--size", "64x64", "-o", s(&out)])
        .succeeded()
        .under_mib(bound);
    assert!(covered(&out) > 0.2, "the spiral is drawn");
    let _ = std::fs::remove_dir_all(&folder);
}
