//! Occlusion culling of the geometry pass (src/frame/occlusion.rs): the
//! picture is the one drawn with every tube, and fewer primitives are
//! drawn where tubes hide others.

mod common;

use fiberpencil::camera::Camera;
use fiberpencil::frame::targets::Target;
use fiberpencil::frame::Renderer;
use fiberpencil::scene::Scene;
use fiberpencil::settings::{Mode, Settings, Tubes};

/// Where two tubes' depths tie exactly, the order they are drawn in
/// decides which a pixel shows, and culling draws them in another order:
/// at most this share of the pixels may differ (none has so far).
const TIES: f64 = 1e-3;

/// The geometry passes' primitives, and the final and depth pictures.
fn draw(r: &mut Renderer, scene: &Scene, camera: &Camera, settings: &Settings) -> (u64, Vec<u8>, Vec<[f32; 4]>) {
    let report = r.render(scene, camera, settings).unwrap();
    let geometry = report.passes.iter().filter(|p| p.name.ends_with("geometry"));
    let primitives = geometry.map(|p| p.counters.as_ref().expect("counters").input_assembly_primitives).sum();
    (primitives, r.read_color().unwrap(), r.read_f32(Target::GBuffer1).unwrap())
}

/// Draws each case with and without culling and asserts the pictures
/// agree; returns each case's primitives (without, with).
fn compare(
    scene: &Scene,
    (w, h): (u32, u32),
    cameras: &[(&str, Camera)],
    cases: &[(&str, Settings)],
) -> Vec<(u64, u64)> {
    let gpu = common::gpu();
    let mut r = common::renderer(&gpu, scene, w, h, 3);
    r.set_counters(true);
    let mut primitives = Vec::new();
    for (view, camera) in cameras {
        for (name, settings) in cases {
            let every = Settings { occlusion_culling: false, ..settings.clone() };
            let culled = Settings { occlusion_culling: true, ..settings.clone() };
            let (all, all_rgba, all_depth) = draw(&mut r, scene, camera, &every);
            let (kept, rgba, depth) = draw(&mut r, scene, camera, &culled);
            let differ = rgba.chunks(4).zip(all_rgba.chunks(4)).filter(|(a, b)| a != b).count();
            let differ_depth = depth.iter().zip(&all_depth).filter(|(a, b)| a != b).count();
            let most = (TIES * (w * h) as f64) as usize;
            assert!(
                differ <= most && differ_depth <= most,
                "{name}, {view}: {differ} pixels and {differ_depth} depths differ with culling (at most {most})"
            );
            assert!(kept <= all, "{name}, {view}: culling drew {kept} primitives, more than every tube's {all}");
            primitives.push((all, kept));
        }
    }
    drop(r);
    common::assert_no_validation_messages(&gpu);
    primitives
}

#[test]
fn culled_pictures_are_those_of_every_tube() {
    let scene = common::scene(fiberpencil::fibers::load_default_scene().unwrap(), 3);
    let framing = common::camera(&scene);
    // Near the model (the near plane cuts through it), from behind, and in parallel.
    let near = Camera { zoom: 5.0, ..framing };
    let behind = Camera::framing(scene.aabb.0, scene.aabb.1, 200.0, -30.0, 1.0);
    let parallel = Camera { parallel: true, ..framing };
    let cameras = [("framed", framing), ("near", near), ("from behind", behind), ("parallel", parallel)];
    let round = |s: Settings| Settings { tubes: Tubes::Round, ..s };
    let cases = [
        ("thesis", Settings::default()),
        ("thesis, round tubes", round(Settings::default())),
        ("pencil", Settings::pencil()),
        ("pencil, round tubes", round(Settings::pencil())),
        ("pencil, thesis mode", Settings { mode: Mode::Thesis, ..Settings::pencil() }),
    ];
    let primitives = compare(&scene, (320, 240), &cameras, &cases);
    // The pencil style's thicker tubes hide some of the whole brain's
    // behind others; near the model, most of it is off screen.
    let pencil = primitives[2];
    assert!(
        (pencil.1 as f64) < 0.9 * pencil.0 as f64,
        "pencil, framed: culling kept {} of {} primitives",
        pencil.1,
        pencil.0
    );
    for (&(all, kept), (name, _)) in primitives[cases.len()..2 * cases.len()].iter().zip(&cases) {
        assert!((kept as f64) < 0.7 * all as f64, "{name}, near: culling kept {kept} of {all} primitives");
    }
}

#[test]
fn a_dense_brain_draws_a_fraction_of_its_tubes() {
    let model: fiberpencil::fibers::synthetic::Model = "synthetic:60000x20".parse().unwrap();
    let scene = common::scene(model.generate(1).unwrap(), 1);
    let cases = [
        ("thesis", Settings::default()),
        ("pencil, round tubes", Settings { tubes: Tubes::Round, ..Settings::pencil() }),
    ];
    let primitives = compare(&scene, (640, 480), &[("framed", common::camera(&scene))], &cases);
    for (&(all, kept), (name, _)) in primitives.iter().zip(&cases) {
        // Drawn: 79 % (thesis) and 65 % (pencil, round tubes) when written.
        assert!((kept as f64) < 0.85 * all as f64, "{name}: culling kept {kept} of {all} primitives");
    }
}
