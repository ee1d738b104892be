//! Many pictures of one session (src/pictures.rs, src/cli/many.rs): a
//! turntable's frames are the single renders at the same azimuths, a
//! sheet's tiles are the single views, and `qc` writes a row a subject, a
//! broken one with its sentence.

mod common;

use std::path::{Path, PathBuf};

use common::process::fiberpencil;
use common::{s, Scratch};

/// The flags of every picture here: the arms, small, framed by a cube
/// about the origin (so that every azimuth a quarter turn apart frames alike).
const FLAGS: [&str; 6] = ["--size", "96x80", "--frame", "box:-70,-70,-70,70,70,70", "--radius", "2"];

fn render(file: &Path, out: &Path, flags: &[&str]) -> (u32, u32, Vec<u8>) {
    let args = [&["render", s(file)][..], &FLAGS, flags, &["-o", s(out)]].concat();
    fiberpencil(&args).succeeded();
    common::png(out)
}

fn arms(scratch: &Scratch, name: &str, shift: f32) -> PathBuf {
    scratch.write(name, common::arms_vtk(shift))
}

#[test]
fn a_turntables_frames_are_the_single_renders_at_its_azimuths() {
    let scratch = Scratch::new("many-turntable");
    let file = arms(&scratch, "arms.vtk", 0.0);
    let dir = scratch.path("frames");
    fiberpencil(
        &[&["render", s(&file)][..], &FLAGS, &["--azimuth", "30", "--turntable", "4", "--frames-dir", s(&dir)]]
            .concat(),
    )
    .succeeded();
    for (i, azimuth) in [30, 120, 210, 300].into_iter().enumerate() {
        let frame = common::png(&dir.join(format!("frame_{:04}.png", i + 1)));
        let single = render(&file, &scratch.path(&format!("az{azimuth}.png")), &["--azimuth", &azimuth.to_string()]);
        assert!(frame == single, "frame {} differs from the render at azimuth {azimuth}", i + 1);
    }
    assert!(!dir.join("frame_0005.png").exists());
    // Frames turned by a quarter of 90 degrees: the second is azimuth 52.5.
    fiberpencil(
        &[
            &["render", s(&file)][..],
            &FLAGS,
            &["--azimuth", "30", "--turntable", "4:90", "--frames-dir", s(&dir), "--overwrite"],
        ]
        .concat(),
    )
    .succeeded();
    let second = common::png(&dir.join("frame_0002.png"));
    assert!(second != render(&file, &scratch.path("az120.png"), &["--azimuth", "120", "--overwrite"]));
    fiberpencil(&["render", s(&file), "--turntable", "0", "-o", s(&scratch.path("t.gif"))])
        .failed_with("\"0\" is not N[:DEGREES]");
    fiberpencil(&["render", s(&file), "--turntable", "3", "-o", s(&scratch.path("t.jpg"))]).failed_with(".jpg");
    fiberpencil(&["render", s(&file), "--turntable", "3", "--stats", "x.json", "-o", s(&scratch.path("t.gif"))])
        .failed_with("--stats measures one picture");
    fiberpencil(&["render", s(&file), "--turntable", "3", "--views", "left", "-o", s(&scratch.path("t.gif"))])
        .failed_with("--turntable turns one view and --views makes a sheet: give one");
}

/// Where `tile` lies in `sheet` pixel for pixel, if anywhere.
fn find(sheet: &(u32, u32, Vec<u8>), tile: &(u32, u32, Vec<u8>)) -> Option<(u32, u32)> {
    let ((sw, sh, sp), (tw, th, tp)) = (sheet, tile);
    let row = |x: u32, y: u32, r: u32| {
        let at = (((y + r) * sw + x) * 4) as usize;
        sp[at..at + (*tw * 4) as usize] == tp[(r * tw * 4) as usize..((r + 1) * tw * 4) as usize]
    };
    (0..=sh - th).flat_map(|y| (0..=sw - tw).map(move |x| (x, y))).find(|&(x, y)| (0..*th).all(|r| row(x, y, r)))
}

#[test]
fn a_sheets_tiles_are_the_single_views() {
    let scratch = Scratch::new("many-sheet");
    let (a, b) = (arms(&scratch, "a.vtk", 0.0), arms(&scratch, "b.vtk", 20.0));
    let views = ["left", "superior", "anterior"];
    let sheet = render(&a, &scratch.path("sheet.png"), &["--views", "left,superior,anterior"]);
    let mut places = Vec::new();
    for view in views {
        let single = render(&a, &scratch.path(&format!("{view}.png")), &["--view", view]);
        let at = find(&sheet, &single).unwrap_or_else(|| panic!("the {view} view is not a tile of the sheet"));
        places.push(at);
    }
    // Left to right, one row.
    assert!(places.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 == w[1].1), "{places:?}");

    // `sheet`: a row a file, each file's tiles its single views.
    let out = scratch.path("two.png");
    fiberpencil(&[&["sheet", s(&a), s(&b)][..], &FLAGS, &["--views", "left,superior", "-o", s(&out)]].concat())
        .succeeded();
    let two = common::png(&out);
    let b_superior = render(&b, &scratch.path("b-superior.png"), &["--view", "superior"]);
    let a_left = find(&two, &render(&a, &scratch.path("a-left.png"), &["--view", "left"])).expect("a's left view");
    let b_sup = find(&two, &b_superior).expect("b's superior view");
    assert!(b_sup.1 > a_left.1 + 80 && b_sup.0 > a_left.0, "{a_left:?} then {b_sup:?}");
    fiberpencil(&["sheet", s(&a), s(&a), "-o", s(&out), "--overwrite"]).failed_with("a.vtk is given twice");
    fiberpencil(&["sheet", "-o", s(&out)]).failed_with("sheet needs the fiber files");
}

#[test]
fn qc_writes_a_row_a_subject_and_a_broken_one_says_why() {
    let scratch = Scratch::new("many-qc");
    let mut files: Vec<PathBuf> = (0..4).map(|i| arms(&scratch, &format!("sub-{i}.vtk"), 5.0 * i as f32)).collect();
    files.insert(
        2,
        scratch.write(
            "sub-broken.vtk",
            "# vtk DataFile Version 3.0\nbroken\nASCII\nDATASET POLYDATA\nPOINTS 2 float\n0 0\n",
        ),
    );
    let out = scratch.path("cohort");
    let args: Vec<&str> = ["qc"].into_iter().chain(files.iter().map(|f| s(f))).collect();
    let qc = |extra: &[&str]| {
        fiberpencil(&[&args[..], &["--size", "64x48", "--turntable", "3", "--out", s(&out)], extra].concat())
    };
    qc(&[]).succeeded();
    let page = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert_eq!(page.matches("<tr").count() - 1, 5, "a header and five rows");
    for i in 0..4 {
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join(format!("sub-{i}.vtk.json"))).unwrap()).unwrap();
        assert_eq!(json["error"], serde_json::Value::Null);
        assert_eq!(json["figures"]["fibers"], 3);
        assert_eq!(json["figures"]["points"], 33);
        assert_eq!(json["figures"]["bounds"][0][0].as_f64().unwrap(), 5.0 * i as f64);
        assert!(
            out.join(format!("sub-{i}.vtk.sheet.png")).exists()
                && out.join(format!("sub-{i}.vtk.turntable.gif")).exists()
        );
    }
    let broken: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sub-broken.vtk.json")).unwrap()).unwrap();
    let error = broken["error"].as_str().unwrap();
    assert!(error.contains("sub-broken.vtk") && page.contains("sub-broken.vtk"), "{error}");
    // A rerun keeps what is newer than its subject and redraws the rest.
    let sheet = out.join("sub-0.vtk.sheet.png");
    let before = std::fs::metadata(&sheet).unwrap().modified().unwrap();
    std::thread::sleep(std::time::Duration::from_millis(20));
    std::fs::write(&files[1], common::arms_vtk(1.0)).unwrap();
    qc(&[]).succeeded();
    assert_eq!(std::fs::metadata(&sheet).unwrap().modified().unwrap(), before, "sub-0 was redrawn");
    let redrawn: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sub-1.vtk.json")).unwrap()).unwrap();
    assert_eq!(redrawn["figures"]["bounds"][0][0].as_f64().unwrap(), 1.0, "sub-1 was not redrawn");
    qc(&["-o", "x.png"]).failed_with("qc writes into --out DIR");
}

/// A turntable as a video, through ffmpeg: its frames all there (counted
/// by ffprobe), an .mp4 in H.264 padded to an even size, a .webm in VP9.
#[test]
fn a_turntable_is_a_video_through_ffmpeg() {
    let scratch = Scratch::new("many-video");
    let file = arms(&scratch, "arms.vtk", 0.0);
    for (name, codec, size) in [("t.mp4", "h264", "98,80"), ("t.webm", "vp9", "97,80")] {
        let out = scratch.path(name);
        let args = [&["render", s(&file), "--size", "97x80", "--turntable", "6", "-o", s(&out)][..]].concat();
        fiberpencil(&args).succeeded();
        let probe = std::process::Command::new("ffprobe")
            .args(["-v", "error", "-count_frames", "-show_entries", "stream=codec_name,width,height,nb_read_frames"])
            .args(["-of", "csv=p=0", s(&out)])
            .output()
            .expect("ffprobe runs (scripts/setup-debian.sh installs ffmpeg)");
        let said = String::from_utf8_lossy(&probe.stdout).trim().to_string();
        assert_eq!(said, format!("{codec},{size},6"), "{name}");
    }
}
