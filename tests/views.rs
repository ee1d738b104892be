//! Named views put a model where the radiological convention (RAS+) puts
//! it, and `--frame` frames every subject alike, so that one shifted shows.
//! The model: three arms from the origin, along +x (red), +y (green) and
//! +z (blue), drawn in those colours, framed about the origin.

mod common;

use std::path::{Path, PathBuf};

use common::process::fiberpencil;

fn scratch(name: &str) -> PathBuf {
    common::scratch("views", name)
}

/// The three arms, shifted by `shift` mm along x, as a legacy VTK file.
fn arms(shift: f32, name: &str) -> PathBuf {
    let path = scratch(name);
    std::fs::write(&path, common::arms_vtk(shift)).unwrap();
    path
}

/// `render FILE FLAGS` in red, green and blue, one level a fiber (by its
/// uncertainty 0, 1, 2): each pixel of those colours as (its fiber, x, y)
/// from the picture's centre (x right, y up).
fn coloured(file: &Path, flags: &[&str]) -> Vec<(usize, f64, f64)> {
    // A file per picture: the tests run at once.
    static PICTURES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = PICTURES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let out = scratch(&format!("view-{n}.png"));
    let mut args = vec!["render", file.to_str().unwrap(), "--style", "thesis", "--no-ssao", "--radius", "2"];
    args.extend(["--thresholds", "0.5,1.5", "--color", "1,0,0", "--color", "0,1,0", "--color", "0,0,1"]);
    args.extend(["--size", "160x160", "--overwrite", "-o", out.to_str().unwrap()]);
    args.extend(flags);
    fiberpencil(&args).succeeded();
    let (w, h, rgba) = common::png(&out);
    let mut pixels = Vec::new();
    for (i, p) in rgba.chunks_exact(4).enumerate() {
        let [r, g, b] = [p[0] as i32, p[1] as i32, p[2] as i32];
        let arm = if r > g + 60 && r > b + 60 {
            0
        } else if g > r + 60 && g > b + 60 {
            1
        } else if b > r + 60 && b > g + 60 {
            2
        } else {
            continue;
        };
        pixels.push((arm, (i as u32 % w) as f64 - w as f64 / 2.0, h as f64 / 2.0 - (i as u32 / w) as f64));
    }
    pixels
}

/// Each arm's centroid on screen from the picture's centre (x right, y up), in pixels.
fn centroids(file: &Path, flags: &[&str]) -> [Option<(f64, f64)>; 3] {
    let mut sums = [(0.0, 0.0, 0usize); 3];
    for (arm, x, y) in coloured(file, flags) {
        sums[arm] = (sums[arm].0 + x, sums[arm].1 + y, sums[arm].2 + 1);
    }
    sums.map(|(x, y, n)| (n > 20).then(|| (x / n as f64, y / n as f64)))
}

/// Whether `c` lies along `dir` (a unit screen direction), well away from the centre.
fn along(c: Option<(f64, f64)>, dir: (f64, f64)) -> bool {
    c.is_some_and(|(x, y)| {
        let len = (x * x + y * y).sqrt();
        len > 10.0 && (x * dir.0 + y * dir.1) / len > 0.9
    })
}

#[test]
fn each_named_view_puts_the_arms_where_the_convention_does() {
    let file = arms(0.0, "arms.vtk");
    let frame = ["--frame", "box:-70,-70,-70,70,70,70"];
    let (right, left, up) = ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0));
    // (view, arm, where it points on screen): x = 0, y = 1, z = 2.
    let expected = [
        ("right", [(1, right), (2, up)]),
        ("left", [(1, left), (2, up)]),
        ("anterior", [(0, left), (2, up)]),
        ("posterior", [(0, right), (2, up)]),
        ("superior", [(0, right), (1, up)]),
        ("inferior", [(0, left), (1, up)]),
    ];
    for (view, arms) in expected {
        let c = centroids(&file, &[&["--view", view][..], &frame[..]].concat());
        for (arm, dir) in arms {
            assert!(along(c[arm], dir), "--view {view}: arm {arm} is at {:?}, not along {dir:?}", c[arm]);
        }
    }
    fiberpencil(&["render", file.to_str().unwrap(), "--view", "left", "--azimuth", "10", "-o", "x.png"])
        .failed_with("cannot be used with");
}

#[test]
fn a_shared_frame_shows_a_subject_shifted() {
    let (a, b) = (arms(0.0, "a.vtk"), arms(25.0, "b.vtk"));
    // Each framed by its own box, the shifted copy looks the same.
    let (own_a, own_b) = (centroids(&a, &["--view", "superior"]), centroids(&b, &["--view", "superior"]));
    assert_eq!(own_a, own_b);
    // Framed by the MNI box, it is 25 mm to the right (x is right from above).
    let (mni_a, mni_b) = (
        centroids(&a, &["--view", "superior", "--frame", "mni"]),
        centroids(&b, &["--view", "superior", "--frame", "mni"]),
    );
    for arm in 0..2 {
        let ((xa, ya), (xb, yb)) = (mni_a[arm].unwrap(), mni_b[arm].unwrap());
        assert!(xb - xa > 8.0 && (yb - ya).abs() < 2.0, "arm {arm}: {:?} then {:?}", mni_a[arm], mni_b[arm]);
    }
    fiberpencil(&["render", a.to_str().unwrap(), "--frame", "volume", "-o", "x.png"])
        .failed_with("--frame volume frames the bounds of --volume: give it, or another --frame");
    fiberpencil(&["render", a.to_str().unwrap(), "--frame", "box:1,2,3", "-o", "x.png"])
        .failed_with("is not model, volume, mni or box:X0,Y0,Z0,X1,Y1,Z1");
}

#[test]
fn up_turns_a_world_direction_up_on_screen() {
    let file = arms(0.0, "arms-up.vtk");
    let frame = ["--frame", "box:-70,-70,-70,70,70,70"];
    // From the front, x points left and z up; with x up, z points right.
    let c = centroids(&file, &[&["--view", "anterior", "--up", "1,0,0"][..], &frame[..]].concat());
    assert!(along(c[0], (0.0, 1.0)) && along(c[2], (1.0, 0.0)), "{c:?}");
    // --up 0,0,1 is the view's own up; --roll turns after it.
    let own = centroids(&file, &[&["--view", "anterior"][..], &frame[..]].concat());
    assert_eq!(centroids(&file, &[&["--view", "anterior", "--up", "0,0,5"][..], &frame[..]].concat()), own);
    let rolled = centroids(&file, &[&["--view", "anterior", "--up", "1,0,0", "--roll", "90"][..], &frame[..]].concat());
    assert!(along(rolled[0], (-1.0, 0.0)), "{rolled:?}");
    fiberpencil(&["render", file.to_str().unwrap(), "--view", "anterior", "--up", "0,1,0", "-o", "x.png"])
        .failed_with("--up 0,1,0 lies along the viewing axis (azimuth 90, elevation 0): it points nowhere on screen");
    fiberpencil(&["render", file.to_str().unwrap(), "--up", "0,0,0", "-o", "x.png"])
        .failed_with("\"0,0,0\" is not a direction X,Y,Z (three numbers, not all 0)");
}

/// Two fibers of 60 mm along y, one 40 mm nearer the eye than the other
/// (seen from the right): in perspective the nearer is longer on screen,
/// in parallel projection they are as long.
#[test]
fn a_parallel_projection_keeps_lengths_at_every_depth() {
    let text = "# vtk DataFile Version 3.0\ntwo\nASCII\nDATASET POLYDATA\nPOINTS 4 float\n20 -30 15 20 30 15 -20 -30 -15 -20 30 -15\nLINES 2 6\n2 0 1\n2 2 3\nCELL_DATA 2\nSCALARS uncertainty float 1\nLOOKUP_TABLE default\n0 1\n";
    let file = scratch("two-depths.vtk");
    std::fs::write(&file, text).unwrap();
    let lengths = |projection: &str| {
        let pixels = coloured(&file, &["--view", "right", "--projection", projection]);
        let extent = |fiber: usize| {
            let xs = pixels.iter().filter(|p| p.0 == fiber).map(|p| p.1);
            let (lo, hi) = xs.fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(x), hi.max(x)));
            hi - lo
        };
        (extent(0), extent(1))
    };
    let (near, far) = lengths("perspective");
    assert!(near > far * 1.1, "in perspective {near} and {far} pixels");
    let (near, far) = lengths("parallel");
    assert!((near - far).abs() <= 2.0 && near > 100.0, "in parallel {near} and {far} pixels");
}
