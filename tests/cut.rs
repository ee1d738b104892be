//! Slabs and clip planes (src/fibers/cut.rs): what the G-buffers hold of a
//! cut scene lies in the box the cut keeps, on the CPU's cut of the same
//! fibers; the command line, the viewer and Python cut alike.

mod common;

use common::process::fiberpencil;
use common::s;
use fiberpencil::fibers::cut::{self, Cut};
use fiberpencil::fibers::tubes;
use fiberpencil::frame::targets::Target;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::Settings;
use glam::{Mat4, Vec3, Vec4};

const RADIUS: f32 = 1.0;

/// The world position of every fiber pixel of the last frame: its window
/// depth (G-buffer 1's z) taken back through the camera.
fn fiber_positions(r: &fiberpencil::frame::Renderer, mvp: Mat4, (w, h): (u32, u32)) -> Vec<Vec3> {
    let (g0, g1) = (r.read_f32(Target::GBuffer0).unwrap(), r.read_f32(Target::GBuffer1).unwrap());
    let back = mvp.inverse();
    (0..g0.len())
        .filter(|&i| g0[i][3] < 1.0)
        .map(|i| {
            let (x, y) = ((i as u32 % w) as f32 + 0.5, (i as u32 / w) as f32 + 0.5);
            let ndc = Vec4::new(x / w as f32 * 2.0 - 1.0, y / h as f32 * 2.0 - 1.0, g1[i][2], 1.0);
            let p = back * ndc;
            p.truncate() / p.w
        })
        .collect()
}

/// The distance from `p` to the nearest segment of `lines` (each piece's
/// points one after the other, `lengths` apart).
fn distance(p: Vec3, points: &[Vec3], lengths: &[u32]) -> f32 {
    let mut at = 0;
    let mut best = f32::INFINITY;
    for &n in lengths {
        for s in points[at..at + n as usize].windows(2) {
            let ab = s[1] - s[0];
            let t = ((p - s[0]).dot(ab) / ab.length_squared().max(1e-12)).clamp(0.0, 1.0);
            best = best.min((s[0] + ab * t).distance(p));
        }
        at += n as usize;
    }
    best
}

/// The CPU's cut of every fiber of `scene`: the pieces' points, and each piece's.
fn cpu_cut(scene: &Scene, cut: &Cut) -> (Vec<Vec3>, Vec<u32>) {
    let (mut all, mut lengths) = (Vec::new(), Vec::new());
    let (mut line, mut piece) = (Vec::new(), Vec::new());
    for i in 0..scene.fibers.len() {
        tubes::tube_lines(scene.fibers.fiber(i), 0.0, cut, &mut line, &mut piece, &mut Vec::new());
        all.extend_from_slice(&line);
        lengths.extend_from_slice(&piece);
    }
    (all, lengths)
}

/// A slab and a clip of a dense bundle, seen obliquely: every fiber
/// pixel lies in the box they keep, within the tube's corner (the radius
/// times sqrt 2: a cap is square to its fiber, not to the plane), and on
/// a tube of the CPU's cut; the pieces the CPU keeps are all drawn; the
/// whole bundle, uncut, reaches out of the box.
#[test]
fn what_a_cut_draws_lies_in_its_box_on_the_cpus_cut() {
    let gpu = common::gpu();
    let (w, h) = (256, 256);
    let options = SceneOptions { levels: Some(1), radius: Some(RADIUS), ..Default::default() };
    let mut scene = Scene::new(common::ukf(), &options).unwrap();
    let mut r = common::renderer(&gpu, &scene, w, h, 1);
    let camera = common::camera(&scene);
    let mvp = Mat4::from_cols_array_2d(&camera.uniform(w as f32 / h as f32).model_view_projection);
    let settings = Settings::default();
    let cut =
        Cut::new(Some(cut::parse_slab("axial:35:8").unwrap()), vec![cut::parse_clip("sagittal:0:+").unwrap()]).unwrap();
    let (lo, hi) = cut.bounds();
    let corner = RADIUS * std::f32::consts::SQRT_2 + 0.05;
    let outside = |p: Vec3| (0..3).map(|k| (lo[k] - p[k]).max(p[k] - hi[k])).fold(0.0, f32::max);

    r.render(&scene, &camera, &settings).unwrap();
    let whole = fiber_positions(&r, mvp, (w, h));
    let (all_points, all_lengths) = cpu_cut(&scene, &Cut::default());
    let off = whole.iter().map(|&p| distance(p, &all_points, &all_lengths)).fold(0.0, f32::max);
    assert!(off < corner, "the positions taken back lie on the tubes: {off} mm off");
    let out = whole.iter().filter(|&&p| outside(p) > corner).count();
    assert!(out > whole.len() / 2, "{out} of {} uncut pixels outside the box", whole.len());

    scene.set_cut(cut.clone());
    r.set_scene(&scene, 1).unwrap();
    r.render(&scene, &camera, &settings).unwrap();
    let kept = fiber_positions(&r, mvp, (w, h));
    assert!(kept.len() > 500, "{} pixels drawn", kept.len());
    let worst = kept.iter().map(|&p| outside(p)).fold(0.0, f32::max);
    eprintln!("{} pixels drawn (of {} uncut); farthest {worst:.3} mm outside the box", kept.len(), whole.len());
    assert!(worst <= corner, "a pixel lies {worst} mm outside the box");
    let (points, lengths) = cpu_cut(&scene, &cut);
    let off = kept.iter().map(|&p| distance(p, &points, &lengths)).fold(0.0, f32::max);
    assert!(off < corner, "a pixel lies {off} mm from the CPU's cut");
    // Every kept point shows: it projects within a pixel of a fiber pixel (its own tube's
    // or one in front; a piece's end lies on its cap, which may be seen edge-on).
    let g0 = r.read_f32(Target::GBuffer0).unwrap();
    let fiber_at = |x: i64, y: i64| {
        (0..w as i64).contains(&x) && (0..h as i64).contains(&y) && g0[(y * w as i64 + x) as usize][3] < 1.0
    };
    let missing = points
        .iter()
        .filter(|&&p| {
            let c = mvp * p.extend(1.0);
            let (x, y) = (((c.x / c.w + 1.0) / 2.0 * w as f32) as i64, ((c.y / c.w + 1.0) / 2.0 * h as f32) as i64);
            !(-1..=1).any(|dy| (-1..=1).any(|dx| fiber_at(x + dx, y + dy)))
        })
        .count();
    assert_eq!(missing, 0, "{missing} of {} kept points are not drawn", points.len());
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn the_command_line_cuts_and_says_what_it_kept() {
    let scratch = common::Scratch::new("cut-cli");
    let fibers = common::data("ukf_seeds_tc.vtk");
    let out = scratch.path("slab.png");
    let run = common::process::render_64(&fibers, &out, &["--slab", "axial:35:8", "--clip", "sagittal:0:+"]);
    let said = format!("{}{}", run.stdout, run.stderr);
    assert!(said.contains("note: slab axial:35:8, clip sagittal:0:+: "), "{said}");
    assert!(said.contains(" of 98 streamlines drawn, in "), "{said}");
    let whole = scratch.path("whole.png");
    common::process::render_64(&fibers, &whole, &[]).succeeded();
    assert_ne!(common::png(&out).2, common::png(&whole).2);
    for (flags, says) in [
        (&["--slab", "axial:35"][..], "is not PLANE:MM:THICKNESS"),
        (&["--slab", "axial:35:-2"], "must be above 0"),
        (&["--clip", "axial:0:up"], "is not a side"),
        (
            &["--clip", "axial:0:+", "--clip", "axial:1:+", "--clip", "axial:2:+", "--clip", "axial:3:+"],
            "4 --clip given: at most 3",
        ),
        (&["--clip", "axial:10:+", "--clip", "axial:0:-"], "the slab and clips keep nothing"),
        (&["--slab", "axial:500:2"], "no part of a shown level's fibers is inside --slab and --clip"),
    ] {
        fiberpencil(&[&["render", s(&fibers), "-o", s(&scratch.path("bad.png"))], flags].concat()).failed_with(says);
    }
    assert!(!scratch.path("bad.png").exists());
}

/// With --volume and no --slices, a slab is drawn over its centre slice.
#[test]
fn a_slab_is_drawn_over_its_centre_slice() {
    let scratch = common::Scratch::new("cut-slice");
    let fibers = common::data("ukf_seeds_tc.vtk");
    let volume = common::data("MNI152_2009_template.nii.gz");
    let (a, b) = (scratch.path("centre.png"), scratch.path("given.png"));
    let slab = ["--slab", "axial:35:8", "--volume", s(&volume), "--view", "superior"];
    common::process::render_64(&fibers, &a, &slab).succeeded();
    common::process::render_64(&fibers, &b, &[&slab[..], &["--slices", "axial:35"]].concat()).succeeded();
    assert_eq!(common::png(&a).2, common::png(&b).2, "the slab's slice is its centre's");
    let all = scratch.path("all.png");
    common::process::render_64(&fibers, &all, &[&slab[..], &["--slices", "axial:35,sagittal:0"]].concat()).succeeded();
    assert_ne!(common::png(&a).2, common::png(&all).2, "--slices still chooses");
}

/// The viewer's slab and clip: its report lists them, its pictures are
/// the ones a viewer started with the flags shows, and turning them off
/// gives the uncut picture back.
#[test]
fn the_viewer_cuts_as_the_flags_do() {
    let scratch = common::Scratch::new("cut-viewer");
    let fibers = common::data("ukf_seeds_tc.vtk");
    let p = |name: &str| scratch.path(name).display().to_string();
    let script = format!(
        "wait 2\nscreenshot {}\nslab axial:35:8\nclip sagittal:0:+\nwait 2\nscreenshot {}\nreport {}\n\
         clip axial:30:+\nclip axial:31:+\nclip axial:32:+\nreport {}\nslab off\nclip off\nwait 2\nscreenshot {}\nreport {}\nquit\n",
        p("whole.png"),
        p("cut.png"),
        p("cut.json"),
        p("full.json"),
        p("again.png"),
        p("uncut.json"),
    );
    let out = common::view_script(&scratch.path(""), &script, &[s(&fibers), "--size", "600x400"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(scratch.path(name)).unwrap()).unwrap()
    };
    let (cut, full, uncut) = (report("cut.json"), report("full.json"), report("uncut.json"));
    assert_eq!(cut["cut"], "slab axial:35:8, clip sagittal:0:+", "{cut}");
    assert!(cut["cut_note"].as_str().unwrap().contains(" of 98 streamlines drawn"), "{cut}");
    assert!(full["error"].as_str().unwrap_or("").contains("at most 3"), "the viewer was told: {full}");
    assert_eq!((&uncut["cut"], &uncut["tube_pieces"]), (&"none".into(), &98.into()), "{uncut}");
    for r in [&cut, &full, &uncut] {
        assert_eq!(r["validation_messages"], serde_json::json!([]), "{r}");
    }
    let shot = |name: &str| common::png(&scratch.path(name)).2;
    assert_eq!(shot("whole.png"), shot("again.png"), "turned off, the cut leaves no trace");
    assert_ne!(shot("whole.png"), shot("cut.png"));
    let started = format!("wait 2\nscreenshot {}\nquit\n", p("started.png"));
    let flags = [s(&fibers), "--size", "600x400", "--slab", "axial:35:8", "--clip", "sagittal:0:+"];
    let out = common::view_script(&scratch.path(""), &started, &flags);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(shot("cut.png"), shot("started.png"), "the panel's cut is the flags'");
}
