//! Properties of whole images rendered from real data, each an assertion.

mod common;

use fiberpencil::frame::targets::Target;
use fiberpencil::scene::Scene;
use fiberpencil::settings::Settings;

const BACKGROUND: [f32; 3] = [0.2, 0.3, 0.4];

fn check_image_properties(mut scene: Scene, w: u32, h: u32) {
    let gpu = common::gpu();
    let levels = scene.levels.len();
    assert_eq!(levels, 3);
    let mut r = common::renderer(&gpu, &scene, w, h, 5);
    let camera = common::camera(&scene);
    let settings = Settings { background: BACKGROUND, ..Default::default() };
    let (image, report) = common::draw(&mut r, &scene, &camera, &settings);
    assert_eq!(report.triangles, scene.triangles());
    assert_eq!(report.passes.len(), 3 * levels, "a timestamp per pass per level");
    assert!(report.passes.iter().all(|p| p.ms > 0.0), "{:?}", report.passes);

    // Where each level draws: its fibers, and the outline pixels next to them.
    let mut drawn = vec![false; (w * h) as usize];
    let mut fiber = vec![false; (w * h) as usize];
    for level in 0..levels {
        common::show(&mut scene, &(0..levels).map(|i| i == level).collect::<Vec<_>>());
        r.render(&scene, &camera, &settings).unwrap();
        let g0 = r.read_f32(Target::GBuffer0).unwrap();
        let n = r.read_f32(Target::Neighbourhood).unwrap();
        for i in 0..drawn.len() {
            fiber[i] |= g0[i][3] < 1.0;
            drawn[i] |= g0[i][3] < 1.0 || n[i][2] < 0.0;
        }
    }
    common::show(&mut scene, &vec![true; levels]);
    let colors = common::colors(&scene);
    let pixels: Vec<&[u8]> = image.chunks_exact(4).collect();
    let bg = common::to_u8(BACKGROUND);
    let background: Vec<usize> = (0..drawn.len()).filter(|&i| !drawn[i]).collect();
    assert!(background.len() > drawn.len() / 10, "the model should not fill the image");
    for &i in &background {
        let near = (0..3).all(|k| pixels[i][k].abs_diff(bg[k]) <= 1);
        assert!(near, "pixel {i} is background but {:?}, not {bg:?}", &pixels[i][..3]);
    }

    // Each enabled level's colour appears; outlines exist around the model.
    for (level, &c) in colors.iter().enumerate() {
        let n = common::count_color(&image, c, 1);
        assert!(n > 0, "level {} colour {c:?} does not appear", level + 1);
    }
    let outline_colors: Vec<[u8; 3]> = colors.iter().map(|&c| common::to_u8(c)).collect();
    let around = (0..drawn.len())
        .filter(|&i| {
            drawn[i] && !fiber[i] && outline_colors.iter().any(|c| (0..3).all(|k| pixels[i][k].abs_diff(c[k]) <= 1))
        })
        .count();
    assert!(around > 0, "no outline pixels around the model");

    // A disabled level's colour does not.
    scene.levels[1].shown = false;
    let (without, _) = common::draw(&mut r, &scene, &camera, &settings);
    assert_eq!(common::count_color(&without, colors[1], 1), 0, "disabled level 2 still drawn");
    assert!(common::count_color(&without, colors[0], 1) > 0);
    assert!(common::count_color(&without, colors[2], 1) > 0);
    scene.levels[1].shown = true;

    // SSAO darkens; 7x7 is darker than 5x5 (thesis Fig. 5.19).
    let mut no_ssao = settings.clone();
    no_ssao.ssao = false;
    let (flat, _) = common::draw(&mut r, &scene, &camera, &no_ssao);
    let (on, off) = (common::mean_luminance(&image), common::mean_luminance(&flat));
    assert!(on < off, "SSAO on {on} should be darker than off {off}");
    let mut five = settings.clone();
    five.kernel_size = 2;
    let (small, _) = common::draw(&mut r, &scene, &camera, &five);
    let (seven, five) = (common::mean_luminance(&image), common::mean_luminance(&small));
    assert!(seven < five, "7x7 {seven} should be darker than 5x5 {five}");
    eprintln!("mean luminance: ssao on {on:.4} off {off:.4}; 7x7 {seven:.4} 5x5 {five:.4}");

    // The same seed gives the same image, from this renderer and a new one; another seed does not.
    let (again, _) = common::draw(&mut r, &scene, &camera, &settings);
    assert!(again == image, "same renderer, same settings, different image");
    drop(r);
    let mut same = common::renderer(&gpu, &scene, w, h, 5);
    assert!(common::draw(&mut same, &scene, &camera, &settings).0 == image, "same seed, different image");
    drop(same);
    let mut other = common::renderer(&gpu, &scene, w, h, 6);
    assert!(common::draw(&mut other, &scene, &camera, &settings).0 != image, "another seed, same image");
    drop(other);

    common::assert_no_validation_messages(&gpu);
    assert_eq!(gpu.live_allocations(), 0, "GPU memory leaked");
}

#[test]
fn image_properties_on_ukf_corpus_callosum() {
    check_image_properties(common::thick_scene(common::ukf(), 3), 160, 160);
}

#[test]
fn image_properties_on_the_default_scene() {
    let fibers = fiberpencil::fibers::load_default_scene().unwrap();
    check_image_properties(common::scene(fibers, 3), 320, 240);
}
