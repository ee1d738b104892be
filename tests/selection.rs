//! Selection by region (--include, --exclude, --levels-from): what the
//! binary keeps and says it kept, its refusals in one sentence, the
//! segment's distance to a sphere's centre and `Fibers::subset`.

mod common;

use common::process::fiberpencil;
use common::{s, Scratch};
use fiberpencil::fibers::selection::{segment_distance, LevelsFrom, Region, Selection};
use fiberpencil::fibers::{self, Fibers, Scalar};
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::session::Source;
use glam::{DVec3, Vec3};

/// 2 mm voxels from (-60, -60, -40) mm: 60 x 60 x 40 of them.
const GRID: [[f32; 4]; 3] = [[2.0, 0.0, 0.0, -60.0], [0.0, 2.0, 0.0, -60.0], [0.0, 0.0, 2.0, -40.0]];

/// The count `render --print-plan ARGS` says it kept, from its note.
fn kept(args: &[&str]) -> usize {
    let mut all = vec!["render", "--print-plan", "--levels", "1"];
    all.extend(args);
    let run = fiberpencil(&all);
    run.succeeded();
    let note = run.stdout.lines().find_map(|l| l.strip_prefix("note: kept ")).expect("a kept note");
    note.split(" of ").next().unwrap().replace(',', "").parse().unwrap()
}

fn embedded() -> Fibers {
    fibers::load_default_scene().unwrap()
}

/// The streamlines with a point or a segment within `r` mm of `c`,
/// computed here, point by point and segment by segment.
fn near(fibers: &Fibers, c: Vec3, r: f32) -> usize {
    let within = |a: Vec3, b: Vec3| {
        let d = b - a;
        let t = if d.length_squared() > 0.0 { ((c - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
        (a + d * t).distance(c) <= r
    };
    (0..fibers.len())
        .filter(|&i| {
            let f = fibers.fiber(i);
            f.iter().any(|&p| p.distance(c) <= r) || f.windows(2).any(|s| within(s[0], s[1]))
        })
        .count()
}

#[test]
fn a_sphere_keeps_the_streamlines_within_its_radius_and_the_note_says_how_many() {
    let all = embedded();
    let want = near(&all, Vec3::new(0.0, -20.0, 10.0), 12.0);
    assert!(want > 0 && want < all.len(), "{want}");
    assert_eq!(kept(&["--include", "sphere:0,-20,10,12"]), want);
    assert_eq!(kept(&["--exclude", "sphere:0,-20,10,12"]), all.len() - want);
    let run = fiberpencil(&["render", "--print-plan", "--include", "sphere:0,-20,10,12", "--levels-from", "all"]);
    run.succeeded();
    assert!(run.stdout.contains("streamlines, the levels from all of them"), "{}", run.stdout);
}

#[test]
fn a_mask_and_its_complement_split_the_streamlines() {
    let scratch = Scratch::new("selection-mask");
    // A slab of the left hemisphere, 10 mm thick: x from -30 to -20 mm.
    let slab =
        scratch.write("slab.nii", common::nifti_u8([60, 60, 40, 1], GRID, |i, _, _| (10..=15).contains(&i) as u8));
    let slab = slab.to_str().unwrap();
    let total = embedded().len();
    let (inside, outside) = (kept(&["--include", slab]), kept(&["--exclude", slab]));
    assert!(inside > 0 && outside > 0);
    assert_eq!(inside + outside, total);
    // Both regions: the sphere's streamlines that also cross the slab.
    let both = kept(&["--include", slab, "--include", "sphere:-25,-20,10,15"]);
    assert!(both <= inside && both <= kept(&["--include", "sphere:-25,-20,10,15"]));
    // The MNI template: nearly every streamline passes through its nonzero voxels.
    let template = common::data("MNI152_2009_template.nii.gz");
    let in_template = kept(&["--include", template.to_str().unwrap()]);
    assert!(in_template > total * 99 / 100, "{in_template}");
}

#[test]
fn refusals_are_one_sentence() {
    let scratch = Scratch::new("selection-refusals");
    let plan = |args: &[&str]| {
        let mut all = vec!["render", "--print-plan"];
        all.extend(args);
        fiberpencil(&all)
    };
    for bad in ["sphere:1,2,3", "sphere:1,2,3,-1", "sphere:a,b,c,d"] {
        plan(&["--include", bad]).failed_with("is not sphere:X,Y,Z,R");
    }
    let missing = scratch.path("missing.nii.gz");
    plan(&["--exclude", missing.to_str().unwrap()]).failed_with("(the mask of --exclude)");
    plan(&["--include", "sphere:500,0,0,5"]).failed_with(
        "no streamline passes through every --include and no --exclude: none of 36,763 passes through sphere:500,0,0,5",
    );
    plan(&["--include", "sphere:0,0,0,20", "--exclude", "sphere:0,0,0,30"])
        .failed_with("pass through every --include and each of them through an --exclude");
    let four_d = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/nifti/four-d.nii.gz");
    plan(&["--include", four_d.to_str().unwrap()]).failed_with("the mask holds 2 volumes (it is 4-D)");
    let empty = scratch.write("empty.nii", common::nifti_u8([4, 4, 4, 1], GRID, |_, _, _| 0));
    plan(&["--include", empty.to_str().unwrap()]).failed_with("none of 36,763 passes through");
}

#[test]
fn the_levels_come_from_the_kept_streamlines_unless_from_all() {
    let region = Region::Sphere { centre: DVec3::new(0.0, -20.0, 10.0), radius: 15.0 };
    let options = |levels_from| SceneOptions {
        levels: Some(3),
        selection: Selection { include: vec![region.clone()], exclude: vec![], levels_from },
        ..Default::default()
    };
    let whole = Scene::load(Source::Embedded, &SceneOptions { levels: Some(3), ..Default::default() }).unwrap();
    let from_all = Scene::load(Source::Embedded, &options(LevelsFrom::All)).unwrap();
    let from_kept = Scene::load(Source::Embedded, &options(LevelsFrom::Kept)).unwrap();
    let kept = from_all.kept.as_ref().unwrap();
    assert_eq!(kept.indices, from_kept.kept.as_ref().unwrap().indices);
    assert_eq!(kept.of, 36763);
    assert_eq!(from_all.fibers.len(), kept.indices.len());
    // From all: the whole file's thresholds and uncertainty, at the kept streamlines.
    assert_eq!(from_all.thresholds, whole.thresholds);
    let picked: Vec<f32> = kept.indices.iter().map(|&i| whole.uncertainty[i]).collect();
    assert_eq!(*from_all.uncertainty, picked);
    // From the kept ones: the scene of those streamlines alone (QuickBundles run on them).
    let alone = Scene::new(embedded().subset(&kept.indices), &SceneOptions { levels: Some(3), ..Default::default() });
    let alone = alone.unwrap();
    assert_eq!(from_kept.thresholds, alone.thresholds);
    assert_eq!(from_kept.uncertainty, alone.uncertainty);
    assert_ne!(from_kept.thresholds, whole.thresholds);
    assert_eq!(from_kept.levels.iter().map(|l| l.fibers).sum::<usize>(), kept.indices.len());
    // No selection: nothing said.
    assert!(whole.kept.is_none());
}

#[test]
fn the_distance_to_a_segment_is_to_its_nearest_point() {
    let (a, b) = (DVec3::new(0.0, 0.0, 0.0), DVec3::new(10.0, 0.0, 0.0));
    // Beside the middle, beyond either end, on it, and a segment that is a point.
    assert_eq!(segment_distance(a, b, DVec3::new(5.0, 3.0, 4.0)), 5.0);
    assert_eq!(segment_distance(a, b, DVec3::new(-3.0, 4.0, 0.0)), 5.0);
    assert_eq!(segment_distance(a, b, DVec3::new(13.0, 0.0, 4.0)), 5.0);
    assert_eq!(segment_distance(a, b, DVec3::new(7.0, 0.0, 0.0)), 0.0);
    assert_eq!(segment_distance(a, a, DVec3::new(0.0, 3.0, 4.0)), 5.0);
    assert_eq!(segment_distance(b, a, DVec3::new(5.0, 3.0, 4.0)), 5.0);
}

#[test]
fn a_subset_keeps_scalars_groups_and_offsets_consistent() {
    let line = |x: f32, n: usize| (0..n).map(|k| Vec3::new(x, k as f32, 0.0)).collect::<Vec<_>>();
    let mut f = common::polylines(&[line(0.0, 2), line(1.0, 3), line(2.0, 4), line(3.0, 1)]);
    f.fiber_scalars = vec![Scalar { name: "fa".into(), values: vec![0.0, 1.0, 2.0, 3.0] }];
    f.point_scalars = vec![Scalar { name: "t".into(), values: (0..10).map(|v| v as f32).collect() }];
    f.groups = vec![("a".into(), vec![0, 2]), ("b".into(), vec![1]), ("c".into(), vec![3, 2])];
    f.notes = vec!["a note".into()];
    let s = f.subset(&[3, 0, 2]);
    s.validate(std::path::Path::new("subset")).unwrap();
    assert_eq!(s.offsets, [0, 1, 3, 7]);
    assert_eq!((s.fiber(0), s.fiber(1), s.fiber(2)), (f.fiber(3), f.fiber(0), f.fiber(2)));
    assert_eq!(s.fiber_scalars[0].values, [3.0, 0.0, 2.0]);
    assert_eq!(s.point_scalars[0].values, [9.0, 0.0, 1.0, 5.0, 6.0, 7.0, 8.0]);
    assert_eq!(s.groups, [("a".into(), vec![1, 2]), ("b".into(), vec![]), ("c".into(), vec![0, 2])]);
    assert_eq!(s.notes, f.notes);
    assert_eq!(f.subset(&[0, 1, 2, 3]), f);
    assert!(f.subset(&[]).is_empty());
}

/// The viewer's sphere: a click on a shown slice places it on the slice,
/// and it keeps (then drops) what `render --include` (`--exclude`) with
/// that sphere keeps (drops); removed, every streamline is back.
#[test]
fn the_viewers_sphere_keeps_what_the_flag_keeps() {
    let scratch = Scratch::new("selection-viewer");
    let fibers = common::data("ukf_seeds_tc.vtk");
    let volume = common::data("MNI152_2009_template.nii.gz");
    let p = |name: &str| scratch.path(name).display().to_string();
    let script = format!(
        "wait 2\nsphere include\nsphere-radius 25\nclick 140 200\nwait 2\nreport {}\nscreenshot {}\n\
         sphere exclude\nwait 2\nreport {}\nsphere off\nwait 2\nreport {}\nquit\n",
        p("include.json"),
        p("include.png"),
        p("exclude.json"),
        p("off.json"),
    );
    let flags = [s(&fibers), "--size", "600x400", "--volume", s(&volume), "--slices", "axial:35"];
    let out = common::view_script(&scratch.path(""), &script, &flags);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(scratch.path(name)).unwrap()).unwrap()
    };
    let (include, exclude, off) = (report("include.json"), report("exclude.json"), report("off.json"));
    for r in [&include, &exclude, &off] {
        assert_eq!(r["validation_messages"], serde_json::json!([]), "{r}");
    }
    let centre: Vec<f64> =
        include["sphere"]["centre"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert!((centre[2] - 35.0).abs() < 1e-3, "the sphere is on the axial slice at 35 mm: {centre:?}");
    let sphere = format!("sphere:{},{},{},25", centre[0], centre[1], centre[2]);
    let kept = |flag: &str| {
        let run = common::process::render_64(&fibers, &scratch.path("cli.png"), &[flag, &sphere]);
        let said = format!("{}{}", run.stdout, run.stderr);
        let note = said.lines().find(|l| l.starts_with("note: kept ")).unwrap_or_else(|| panic!("{said}")).to_string();
        note["note: kept ".len()..].split(' ').next().unwrap().parse::<u64>().unwrap()
    };
    let (included, excluded) = (kept("--include"), kept("--exclude"));
    assert!(included > 0 && excluded > 0, "{included} and {excluded} of 98");
    assert_eq!(include["kept"], included, "{include}");
    assert_eq!(include["fibers"], included);
    assert_eq!(exclude["kept"], excluded, "{exclude}");
    assert_eq!(included + excluded, 98);
    assert_eq!((&off["kept"], &off["fibers"]), (&serde_json::Value::Null, &98.into()), "{off}");
}
