//! Pictures: small lavapipe renders compared with committed references
//! (tests/data/pictures/), and the pencil style's goals measured by
//! `fiberpencil::stats` on real data.
//!
//! A reference fails when more than `MAX_DIFFERING` of its pixels differ by
//! more than `TOLERANCE` in a channel; the actual image and a difference
//! image (the differing pixels red, on the reference dimmed) are then
//! written to target/pictures/. `FIBERPENCIL_BLESS=1 cargo test --test
//! pictures` writes the references instead (look at them before committing).

mod common;

use std::path::{Path, PathBuf};

use fiberpencil::camera::Camera;
use fiberpencil::fibers::levels::Palette;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::{ColorBy, Settings};
use fiberpencil::stats::{self, Stats};

/// A channel may differ by this much (in 1/255).
const TOLERANCE: u8 = 2;
/// The share of pixels that may differ by more.
const MAX_DIFFERING: f64 = 0.005;

/// A scene as `render` makes it in `style` (the pencil style's radius,
/// texture density and palette, or the thesis's).
fn scene(fibers: fiberpencil::fibers::Fibers, levels: usize, pencil: bool) -> Scene {
    let options = if pencil { SceneOptions::pencil() } else { SceneOptions::default() };
    Scene::new(fibers, &SceneOptions { levels: Some(levels), ..options }).unwrap()
}

fn embedded() -> fiberpencil::fibers::Fibers {
    fiberpencil::fibers::load_named(None, None, None).unwrap().0
}

fn output_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("../pictures");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn write_png(path: &Path, w: u32, h: u32, rgba: &[u8]) {
    fiberpencil::image::write_png(path, true, w, h, rgba).unwrap();
}

/// Compares `rgba` with the reference `name`; the number of pixels that
/// differ beyond the tolerance, after writing what a failure needs.
fn compare(name: &str, w: u32, h: u32, rgba: &[u8]) -> usize {
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pictures").join(format!("{name}.png"));
    if std::env::var_os("FIBERPENCIL_BLESS").is_some() {
        write_png(&reference, w, h, rgba);
        return 0;
    }
    let Some((rw, rh, want)) = common::read_png(&reference) else {
        panic!("no reference {} (FIBERPENCIL_BLESS=1 writes it)", reference.display())
    };
    assert_eq!((rw, rh), (w, h), "{name}: size");
    let differs: Vec<bool> = rgba
        .chunks_exact(4)
        .zip(want.chunks_exact(4))
        .map(|(a, b)| a.iter().zip(b).any(|(x, y)| x.abs_diff(*y) > TOLERANCE))
        .collect();
    let n = differs.iter().filter(|&&d| d).count();
    if n as f64 > MAX_DIFFERING * differs.len() as f64 {
        let dir = output_dir();
        write_png(&dir.join(format!("{name}-actual.png")), w, h, rgba);
        let diff: Vec<u8> = want
            .chunks_exact(4)
            .zip(&differs)
            .flat_map(
                |(p, &d)| if d { [255, 0, 0, 255] } else { [p[0] / 3 + 170, p[1] / 3 + 170, p[2] / 3 + 170, 255] },
            )
            .collect();
        write_png(&dir.join(format!("{name}-difference.png")), w, h, &diff);
        eprintln!("{name}: {n} pixels differ; wrote {name}-actual.png and {name}-difference.png to {}", dir.display());
    }
    n
}

/// Renders `scene` at `w` x `h` and zoom `zoom` with `settings`; the image
/// and its stats.
fn picture(
    gpu: &std::sync::Arc<fiberpencil::gpu::Gpu>,
    scene: &Scene,
    (w, h): (u32, u32),
    zoom: f32,
    settings: &Settings,
) -> (Vec<u8>, Stats) {
    let mut r = common::renderer(gpu, scene, w, h, 1);
    let mut camera: Camera = common::camera(scene);
    camera.zoom = zoom;
    let (rgba, _) = common::draw(&mut r, scene, &camera, settings);
    let stats = stats::measure(&mut r, scene, &camera, settings, &rgba).unwrap();
    (rgba, stats)
}

struct Case {
    name: &'static str,
    scene: Scene,
    size: (u32, u32),
    zoom: f32,
    settings: Settings,
}

fn case(
    name: &'static str,
    fibers: fiberpencil::fibers::Fibers,
    levels: usize,
    size: (u32, u32),
    zoom: f32,
    pencil: bool,
) -> Case {
    let settings = if pencil { Settings::pencil() } else { Settings::default() };
    Case { name, scene: scene(fibers, levels, pencil), size, zoom, settings }
}

#[test]
fn reference_pictures() {
    let gpu = common::gpu();
    let cases = [
        case("ukf-pencil", common::ukf(), 2, (200, 200), 1.0, true),
        case("ukf-thesis", common::ukf(), 2, (200, 200), 1.0, false),
        case("embedded-pencil-4-levels", embedded(), 4, (276, 180), 1.0, true),
        case("embedded-pencil-zoom-4", embedded(), 3, (200, 200), 4.0, true),
    ];
    let mut failed = Vec::new();
    for c in &cases {
        let (rgba, _) = picture(&gpu, &c.scene, c.size, c.zoom, &c.settings);
        let n = compare(c.name, c.size.0, c.size.1, &rgba);
        if n as f64 > MAX_DIFFERING * (c.size.0 * c.size.1) as f64 {
            failed.push(format!("{}: {n} pixels", c.name));
        }
    }
    assert!(failed.is_empty(), "differ from their references by more than {TOLERANCE}/255: {failed:?}");
    common::assert_no_validation_messages(&gpu);
}

/// The pencil style against the thesis's values on the same views: its
/// strokes follow the fibers more often, far fewer pixels are outline or
/// isolated dark specks, and the levels' tones lie further apart. At
/// 690x450 and twice the zoom: the central quarter of 1380x900 at zoom 1
/// and 2, pixels of the same size on the model, at a quarter of lavapipe's
/// time; the figures of whole 1380x900 pictures are in docs/PICTURES.md.
#[test]
fn the_pencil_style_reads_better_than_the_thesis_values() {
    let gpu = common::gpu();
    let size = (690, 450);
    for (name, fibers, zoom) in [("embedded", embedded(), 2.0), ("ukf", common::ukf(), 4.0)] {
        for levels in [2, 4] {
            let thesis = case("thesis", fibers.clone(), levels, size, zoom, false);
            let pencil = case("pencil", fibers.clone(), levels, size, zoom, true);
            let (_, t) = picture(&gpu, &thesis.scene, size, zoom, &thesis.settings);
            let (_, p) = picture(&gpu, &pencil.scene, size, zoom, &pencil.settings);
            let line = |s: &Stats| {
                format!(
                    "along {:.1} %, outline {:.1} %, isolated {}, level distance {:.1}",
                    100.0 * s.orientation_agreement,
                    100.0 * s.outline_share,
                    s.isolated_dark_pixels,
                    s.min_level_distance.unwrap_or(0.0)
                )
            };
            eprintln!("{name} zoom {zoom} {levels} levels: thesis {}; pencil {}", line(&t), line(&p));
            assert!(p.stroke_pixels > p.drawn_pixels / 5, "{name}: too few strokes to judge: {p:?}");
            assert!(
                p.orientation_agreement > t.orientation_agreement + 0.03,
                "{name} {levels}: {} {}",
                line(&t),
                line(&p)
            );
            // Measured: embedded 62.6 / 63.0 % and 0 / 0 isolated (the thesis's
            // values: 472 / 219); ukf 74.7 / 75.7 % and 0 / 0 (6 / 6).
            assert!(p.orientation_agreement > 0.6, "{name} {levels}: {}", line(&p));
            assert_eq!(p.isolated_dark_pixels, 0, "{name} {levels}: {} {}", line(&t), line(&p));
            assert!(p.outline_share <= 0.1, "{name} {levels}: {}", line(&p));
            assert!(p.outline_share < t.outline_share, "{name} {levels}: {} {}", line(&t), line(&p));
            let (pd, td) = (p.min_level_distance.unwrap(), t.min_level_distance.unwrap());
            assert!(pd > td, "{name} {levels}: {} {}", line(&t), line(&p));
            assert!(pd >= if levels == 2 { 25.0 } else { 20.0 }, "{name} {levels}: {}", line(&p));
        }
    }
    common::assert_no_validation_messages(&gpu);
}

/// The goals for the pencil style's defaults, as render draws them
/// (camera from the right, 1380x900), on the embedded scene and on
/// ukf_seeds_tc.vtk at zoom 1, 2 and 4 with 2 to 4 levels: along at least
/// 70 %, outline at most 15 %, no isolated dark pixel, level distance at
/// least 25 (docs/PICTURES.md has the figures of these 18 views); with 2
/// levels, the first three in direction colours too.
#[test]
fn the_goals_hold_in_the_18_views() {
    let gpu = common::gpu();
    let size = (1380, 900);
    let mut failed = Vec::new();
    for (name, fibers) in [("embedded", embedded()), ("ukf", common::ukf())] {
        for levels in [2, 3, 4] {
            let scene = scene(fibers.clone(), levels, true);
            let mut r = common::renderer(&gpu, &scene, size.0, size.1, 1);
            // With 2 levels, --color-by direction too: the goals but the level distance.
            let colors: &[ColorBy] =
                if levels == 2 { &[ColorBy::Level, ColorBy::Direction] } else { &[ColorBy::Level] };
            for (zoom, &color_by) in [1.0, 2.0, 4.0].into_iter().flat_map(|z| colors.iter().map(move |c| (z, c))) {
                let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, zoom);
                let settings = Settings { color_by, ..Settings::pencil() };
                let (rgba, _) = common::draw(&mut r, &scene, &camera, &settings);
                let s = stats::measure(&mut r, &scene, &camera, &settings, &rgba).unwrap();
                let distance = s.min_level_distance.unwrap_or(0.0);
                let line = format!(
                    "{name} zoom {zoom} {levels} levels by {color_by:?}: along {:.1} %, outline {:.1} %, isolated {}, level distance {distance:.1}",
                    100.0 * s.orientation_agreement,
                    100.0 * s.outline_share,
                    s.isolated_dark_pixels,
                );
                eprintln!("{line}");
                let met = s.orientation_agreement >= 0.7
                    && s.outline_share <= 0.15
                    && s.isolated_dark_pixels == 0
                    && (distance >= 25.0 || color_by == ColorBy::Direction);
                if !met {
                    failed.push(line);
                }
            }
        }
    }
    assert!(failed.is_empty(), "goals not met: {failed:#?}");
    common::assert_no_validation_messages(&gpu);
}

/// --palette mono, as render draws it (camera from the right, 690x450) on
/// the embedded scene and on ukf_seeds_tc.vtk with 2 to 4 levels: every
/// pixel grey, and the levels' mean lightnesses at least 25 apart in
/// CIEDE2000 with 2 and 3 levels. 4 levels cannot be: four greys 25 apart
/// need means from L* 0 to 98 (one level as dark as ink, one as light as
/// the paper), and means from L* 5 to 95 are at best 23.4 apart; 15 is
/// asked there (docs/PICTURES.md has the figures).
#[test]
fn mono_is_grey_and_its_levels_lie_apart() {
    let gpu = common::gpu();
    let size = (690, 450);
    let mut failed = Vec::new();
    for (name, fibers) in [("embedded", embedded()), ("ukf", common::ukf())] {
        for levels in [2, 3, 4] {
            let options = SceneOptions { levels: Some(levels), palette: Palette::Mono, ..SceneOptions::pencil() };
            let scene = Scene::new(fibers.clone(), &options).unwrap();
            let mut r = common::renderer(&gpu, &scene, size.0, size.1, 1);
            let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, 1.0);
            let settings = Settings::pencil();
            let (rgba, _) = common::draw(&mut r, &scene, &camera, &settings);
            let coloured = rgba.chunks_exact(4).filter(|p| p[0] != p[1] || p[1] != p[2]).count();
            let s = stats::measure(&mut r, &scene, &camera, &settings, &rgba).unwrap();
            let distance = s.min_level_distance.unwrap_or(0.0);
            let lightness: Vec<String> = s.levels.iter().map(|l| format!("{:.1}", l.mean_lab[0])).collect();
            let line = format!(
                "{name} {levels} levels: {coloured} coloured pixels, L* {}, level distance {distance:.1}",
                lightness.join(" ")
            );
            eprintln!("{line}");
            if coloured > 0 || distance < if levels < 4 { 25.0 } else { 15.0 } {
                failed.push(line);
            }
        }
    }
    assert!(failed.is_empty(), "mono: {failed:#?}");
    common::assert_no_validation_messages(&gpu);
}
