//! The modes beyond the thesis: fused matches the thesis wherever a
//! pixel's neighbourhood holds one level; SSAO across levels darkens what
//! lies behind other levels' fibers.

mod common;

use fiberpencil::camera::Camera;
use fiberpencil::fibers::{Fibers, Scalar};
use fiberpencil::frame::targets::Target;
use fiberpencil::scene::{Scene, SceneOptions};
use fiberpencil::settings::{Mode, Settings};

#[test]
fn fused_matches_thesis_where_the_neighbourhood_holds_one_level() {
    let gpu = common::gpu();
    let mut scene = common::thick_scene(common::ukf(), 3);
    let (w, h) = (160usize, 160usize);
    let mut r = common::renderer(&gpu, &scene, w as u32, h as u32, 2);
    let camera = common::camera(&scene);
    // The thesis's values with SSAO on and off; the pencil style (whose
    // fused SSAO is weaker by design) without it, in thesis mode against
    // its own fused mode: taper and lone pixels alike in both.
    let pencil = Settings { mode: Mode::Thesis, ssao: false, ..Settings::pencil() };
    let cases = [Settings::default(), Settings { ssao: false, ..Settings::default() }, pencil];
    for settings in cases {
        // How far a pixel's passes 2 and 3 read: the kernel, or the sweep where it reaches further.
        let view = settings.for_view(&camera, r.targets().extent, scene.radius);
        let sweep = view.sweep_size.map_or(0.0, |n| n as f32 * view.sweep_step(camera.zoom)).ceil() as i64;
        let k = (settings.kernel_size as i64).max(sweep);
        let mut coverage = vec![vec![false; w * h]; 3];
        for (level, cov) in coverage.iter_mut().enumerate() {
            common::show(&mut scene, &(0..3).map(|i| i == level).collect::<Vec<_>>());
            r.render(&scene, &camera, &settings).unwrap();
            for (c, t) in cov.iter_mut().zip(r.read_f32(Target::GBuffer0).unwrap()) {
                *c = t[3] < 1.0;
            }
        }
        common::show(&mut scene, &[true; 3]);
        let fused_settings = Settings { mode: Mode::Fused, ..settings.clone() };
        let (thesis, _) = common::draw(&mut r, &scene, &camera, &settings);
        let (fused, report) = common::draw(&mut r, &scene, &camera, &fused_settings);
        let names: Vec<&str> = report.passes.iter().map(|p| p.name.as_str()).collect();
        let runs: &[&str] = if settings.rules.read_runs() { &["fused/runs"] } else { &[] };
        assert_eq!(names, [&["fused/geometry", "fused/neighbourhood"], runs, &["fused/sweep"]].concat());
        compare(&thesis, &fused, &coverage, w, h, k, &format!("{:?}, ssao {}", settings.style, settings.ssao));
    }
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// Asserts the images agree where a pixel's neighbourhood (k pixels each
/// way) holds at most one level's fibers, and reports how many pixels
/// differ elsewhere.
fn compare(thesis: &[u8], fused: &[u8], coverage: &[Vec<bool>], w: usize, h: usize, k: i64, case: &str) {
    let (mut single, mut differ_single, mut multi, mut differ_multi) = (0, 0, 0, 0);
    for y in 0..h as i64 {
        for x in 0..w as i64 {
            let levels = (0..3)
                .filter(|&l| {
                    (-k..=k).any(|dy| {
                        (-k..=k).any(|dx| {
                            let (qx, qy) = ((x + dx).clamp(0, w as i64 - 1), (y + dy).clamp(0, h as i64 - 1));
                            coverage[l][(qy * w as i64 + qx) as usize]
                        })
                    })
                })
                .count();
            let i = (y * w as i64 + x) as usize * 4;
            let differs = (0..3).any(|c| thesis[i + c].abs_diff(fused[i + c]) > 1);
            if levels <= 1 {
                single += 1;
                differ_single += differs as usize;
            } else {
                multi += 1;
                differ_multi += differs as usize;
            }
        }
    }
    eprintln!(
        "{case}: single-level pixels {single} ({differ_single} differ); multi-level {multi} ({differ_multi} differ)"
    );
    assert!(multi > 0 && single > w * h / 3, "the image should have both kinds of pixel");
    assert_eq!(differ_single, 0, "fused differs from thesis where only one level is near ({case})");
}

/// Level 1: fibers along x at z = 0; level 2: fibers along y 3 mm above,
/// seen from above, so level 2 lies over level 1.
fn crossing_layers() -> Scene {
    let mut f = Fibers { offsets: vec![0], ..Default::default() };
    let mut u = Vec::new();
    for (level, count, z) in [(0.0, 21, 0.0f32), (1.0, 11, 3.0)] {
        for n in 0..count {
            let across = -20.0 + n as f32 * 40.0 / (count - 1) as f32;
            for t in 0..31 {
                let along = -30.0 + t as f32 * 2.0;
                let p =
                    if level == 0.0 { glam::Vec3::new(along, across, z) } else { glam::Vec3::new(across, along, z) };
                f.points.push(p);
            }
            f.offsets.push(f.points.len());
            u.push(level);
        }
    }
    f.fiber_scalars.push(Scalar { name: "u".into(), values: u });
    Scene::new(f, &SceneOptions { levels: Some(2), radius: Some(0.8), ..Default::default() }).unwrap()
}

#[test]
fn ssao_across_levels_darkens_fibers_behind_other_levels() {
    let gpu = common::gpu();
    let mut scene = crossing_layers();
    assert_eq!(scene.thresholds.sizes(&scene.uncertainty), [21, 11]);
    let mut r = common::renderer(&gpu, &scene, 128, 128, 1);
    let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 89.0, 1.0);
    let local = Settings::default();
    let (per_level, _) = common::draw(&mut r, &scene, &camera, &local);
    let mut global = local.clone();
    global.ssao_global = true;
    let (across, report) = common::draw(&mut r, &scene, &camera, &global);
    assert_eq!(report.passes[0].name, "occluders/geometry");
    let mut fused = local.clone();
    fused.mode = Mode::Fused;
    let (fused, _) = common::draw(&mut r, &scene, &camera, &fused);
    let (a, b, c) =
        (common::mean_luminance(&per_level), common::mean_luminance(&across), common::mean_luminance(&fused));
    eprintln!("mean luminance: per-level SSAO {a:.4}, global {b:.4}, fused {c:.4}");
    assert!(b < a - 0.002, "global SSAO {b} should be darker than per-level {a}");
    assert!(c < a - 0.002, "fused SSAO {c} should be darker than per-level {a}");
    // Only level 1 (underneath) changes: every changed pixel is within a kernel of its fibers.
    common::show(&mut scene, &[true, false]);
    r.render(&scene, &camera, &local).unwrap();
    let bottom = r.read_f32(Target::GBuffer0).unwrap();
    let k = local.kernel_size as usize;
    for (i, (p, q)) in per_level.chunks_exact(4).zip(across.chunks_exact(4)).enumerate() {
        let (x, y) = (i % 128, i / 128);
        let near_bottom = (y.saturating_sub(k)..(y + k + 1).min(128))
            .any(|yy| (x.saturating_sub(k)..(x + k + 1).min(128)).any(|xx| bottom[yy * 128 + xx][3] < 1.0));
        assert!(p == q || near_bottom, "pixel {i} changed away from level 1");
    }
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// One level of straight fibers: each is (start, end) in mm.
fn lines(segments: &[(glam::Vec3, glam::Vec3)], radius: f32) -> Scene {
    let mut f = Fibers { offsets: vec![0], ..Default::default() };
    for &(a, b) in segments {
        for t in 0..41 {
            f.points.push(a.lerp(b, t as f32 / 40.0));
        }
        f.offsets.push(f.points.len());
    }
    f.fiber_scalars.push(Scalar { name: "u".into(), values: vec![0.0; segments.len()] });
    Scene::new(f, &SceneOptions { levels: Some(1), radius: Some(radius), ..Default::default() }).unwrap()
}

/// On the fiber pixels that are not outline: (the pixel's own direction,
/// pass 2's mean direction).
fn mean_directions(
    r: &mut fiberpencil::frame::Renderer,
    scene: &Scene,
    camera: &Camera,
    settings: &Settings,
) -> Vec<([f32; 2], [f32; 2])> {
    r.render(scene, camera, settings).unwrap();
    let g0 = r.read_f32(Target::GBuffer0).unwrap();
    let g1 = r.read_f32(Target::GBuffer1).unwrap();
    let n = r.read_f32(Target::Neighbourhood).unwrap();
    (0..n.len())
        .filter(|&i| g0[i][3] < 1.0 && n[i][2] >= 0.0)
        .map(|i| ([g1[i][0], g1[i][1]], [n[i][0], n[i][1]]))
        .collect()
}

#[test]
fn aligned_directions_survive_antiparallel_neighbours_and_keep_screen_angles() {
    let gpu = common::gpu();
    let v = glam::Vec3::new;
    // Five touching fibers along y, drawn in alternating directions, seen from +x.
    let layers: Vec<_> = (0..5)
        .map(|i| {
            let (a, b) = (v(0.0, -40.0, i as f32 * 1.1), v(0.0, 40.0, i as f32 * 1.1));
            if i % 2 == 0 {
                (a, b)
            } else {
                (b, a)
            }
        })
        .collect();
    let scene = lines(&layers, 0.5);
    let mut r = common::renderer(&gpu, &scene, 200, 200, 1);
    let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, 1.0);
    let thesis = Settings::default();
    let mut aligned = thesis.clone();
    aligned.pixel_directions = true;
    aligned.aligned_directions = true;
    // Wrong: zero, or pointing against the pixel's own fiber.
    let bad = |dirs: &[([f32; 2], [f32; 2])]| dirs.iter().filter(|(o, m)| o[0] * m[0] + o[1] * m[1] <= 0.0).count();
    let (t, a) =
        (mean_directions(&mut r, &scene, &camera, &thesis), mean_directions(&mut r, &scene, &camera, &aligned));
    eprintln!(
        "antiparallel: {} of {} thesis mean directions wrong, {} of {} aligned",
        bad(&t),
        t.len(),
        bad(&a),
        a.len()
    );
    assert!(bad(&t) > 0, "the thesis's signed sum should fail somewhere here");
    assert_eq!(bad(&a), 0);
    drop(r);

    // A fiber at 45 degrees on screen in a 1380x900 image: NDC skews it to atan(1380/900).
    let scene = lines(&[(v(0.0, -40.0, -40.0), v(0.0, 40.0, 40.0))], 1.0);
    let mut r = common::renderer(&gpu, &scene, 1380, 900, 1);
    let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, 1.0);
    let angle = |dirs: &[([f32; 2], [f32; 2])]| {
        let mut a: Vec<f32> = dirs.iter().map(|(_, d)| d[1].abs().atan2(d[0].abs()).to_degrees()).collect();
        a.sort_by(f32::total_cmp);
        a[a.len() / 2]
    };
    let (t, a) = (
        angle(&mean_directions(&mut r, &scene, &camera, &thesis)),
        angle(&mean_directions(&mut r, &scene, &camera, &aligned)),
    );
    eprintln!("45-degree fiber at 1380x900: thesis {t:.2} degrees, aligned {a:.2}");
    assert!((a - 45.0).abs() < 1.0, "aligned {a}");
    assert!((t - (1380.0f32 / 900.0).atan().to_degrees()).abs() < 1.0, "thesis {t}");
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

/// Mean length in pixels of the strokes along the middle row of a
/// horizontal red fiber (strokes: 0.5 grey + 0.5 red; runs cut by the
/// image's or the fiber's ends are left out).
fn stroke_length(rgba: &[u8], w: usize, h: usize) -> f64 {
    let stroke = |p: &[u8]| p[1] < 128 && (100..200).contains(&p[0]);
    let white = |p: &[u8]| p[..3] == [255, 255, 255];
    let row = (0..h).max_by_key(|&y| (0..w).filter(|&x| white(&rgba[(y * w + x) * 4..])).count()).unwrap();
    let px = |x: usize| &rgba[(row * w + x) * 4..(row * w + x) * 4 + 4];
    let (mut runs, mut run) = (Vec::new(), 0usize);
    for x in 0..w {
        if stroke(px(x)) {
            run += 1;
        } else {
            if run > 0 {
                runs.push((x - run, run));
            }
            run = 0;
        }
    }
    assert!(runs.len() >= 5, "too few strokes to measure: {runs:?}");
    let inner: Vec<f64> = runs[1..runs.len() - 1].iter().map(|&(_, n)| n as f64).collect();
    assert!(inner.len() >= 3, "too few strokes to measure: {runs:?}");
    inner.iter().sum::<f64>() / inner.len() as f64
}

#[test]
fn model_strokes_double_in_pixels_at_twice_the_zoom() {
    let gpu = common::gpu();
    let v = glam::Vec3::new;
    let mut scene = lines(&[(v(0.0, -50.0, 0.0), v(0.0, 50.0, 0.0))], 1.5);
    // Every column dotted, one dot of 1 % of the model every 10 %.
    let dots =
        fiberpencil::texture::TextureParams { grey: (0.2, 0.2), density: 6.0, spacing: (0.1, 0.1), fill: (0.1, 0.1) };
    let (w, h) = (512usize, 128usize);
    (scene.levels[0].texture, scene.levels[0].color) = (dots, [1.0, 0.0, 0.0]);
    let mut r = fiberpencil::frame::Renderer::new(&gpu).unwrap();
    r.set_scene(&scene, 1).unwrap();
    r.resize(w as u32, h as u32).unwrap();
    let mut settings = Settings::default();
    (settings.ssao, settings.background) = (false, [0.0; 3]);
    let mut model = settings.clone();
    model.strokes_model = true;
    let mut length = |s: &Settings, zoom: f32| {
        let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, zoom);
        stroke_length(&common::draw(&mut r, &scene, &camera, s).0, w, h)
    };
    let (p1, p2) = (length(&settings, 1.0), length(&settings, 2.0));
    let (m1, m2) = (length(&model, 1.0), length(&model, 2.0));
    eprintln!(
        "stroke length in pixels: pixels mode {p1:.1} -> {p2:.1} ({:.2}x), model mode {m1:.1} -> {m2:.1} ({:.2}x)",
        p2 / p1,
        m2 / m1
    );
    assert!((m2 / m1 - 2.0).abs() < 0.15, "model strokes {m1} -> {m2}");
    // In pixels the drag stays 2k+1 pixels: only the dot under it, which lives on the model, grows.
    assert!((1.2..1.75).contains(&(p2 / p1)), "pixel strokes {p1} -> {p2}");
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn compute_post_passes_draw_the_fragment_passes_image() {
    let gpu = common::gpu();
    let mut scene = common::thick_scene(common::ukf(), 3);
    let mut r = common::renderer(&gpu, &scene, 160, 120, 4);
    let camera = common::camera(&scene);
    scene.levels[1].shown = false;
    // Storage usage only on the images a compute pass has written.
    let storage = |r: &fiberpencil::frame::Renderer| {
        [Target::Neighbourhood, Target::Color]
            .map(|t| r.targets().get(t).unwrap().usage.contains(ash::vk::ImageUsageFlags::STORAGE))
    };
    for global in [false, true] {
        let fragment = Settings { ssao_global: global, ..Default::default() };
        let mut compute = fragment.clone();
        compute.post = fiberpencil::settings::Post::Compute;
        let (a, _) = common::draw(&mut r, &scene, &camera, &fragment);
        assert_eq!(storage(&r), [global, global], "storage usage once a compute pass has written them, not before");
        let (b, report) = common::draw(&mut r, &scene, &camera, &compute);
        assert_eq!(storage(&r), [true, true]);
        // Compute mode's clears are a span of their own.
        assert_eq!(report.passes.len(), 6 + global as usize + 1);
        assert_eq!(report.passes[0].name, "clear");
        let off =
            a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 1)).count();
        assert_eq!(off, 0, "{off} pixels differ between fragment and compute post passes (global SSAO {global})");
    }
    scene.levels[1].shown = true;
    let fused = Settings { mode: Mode::Fused, ..Default::default() };
    let mut fused_compute = fused.clone();
    fused_compute.post = fiberpencil::settings::Post::Compute;
    let (a, _) = common::draw(&mut r, &scene, &camera, &fused);
    let (b, report) = common::draw(&mut r, &scene, &camera, &fused_compute);
    assert_eq!(report.passes.len(), 1 + 3, "the clears, and the fused mode's three passes");
    let off = a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 1)).count();
    assert_eq!(off, 0, "{off} pixels differ between fragment and compute post passes in fused mode");
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn rgba16f_gbuffers_change_few_pixels() {
    use fiberpencil::settings::GBuffer;
    let gpu = common::gpu();
    let default = fiberpencil::fibers::load_default_scene().unwrap();
    for (name, scene, (w, h)) in
        [("ukf", common::thick_scene(common::ukf(), 3), (160, 160)), ("default", common::scene(default, 3), (320, 240))]
    {
        let camera = common::camera(&scene);
        let settings = Settings::default();
        let mut images = Vec::new();
        for gbuffer in [GBuffer::Rgba32f, GBuffer::Rgba16f] {
            let mut r = common::renderer_with(&gpu, &scene, w, h, 1, gbuffer);
            images.push(common::draw(&mut r, &scene, &camera, &settings).0);
        }
        let off = images[0]
            .chunks_exact(4)
            .zip(images[1].chunks_exact(4))
            .filter(|(p, q)| (0..3).any(|c| p[c].abs_diff(q[c]) > 2))
            .count();
        let share = off as f64 / (w * h) as f64;
        eprintln!(
            "{name}: RGBA16F G-buffers change {off} of {} pixels ({:.2} %) by more than 2/255",
            w * h,
            share * 100.0
        );
        assert!(share < 0.01, "{name}: {off} pixels differ");
    }
    common::assert_no_validation_messages(&gpu);
}

/// What a device chooses draws the same pictures: the compute passes in
/// 8x8 workgroups (devices that take fewer than 256 invocations) and pass
/// 2's kernel size as a push constant or a specialisation constant, in thesis and fused
/// mode, fragment and compute post passes, 5x5 and 7x7, thesis values and
/// pencil style; with D16_UNORM depth targets (devices whose D32_SFLOAT is
/// no sampled depth attachment), at most 1 % of the pixels differ by more
/// than 2/255.
#[test]
fn pipelines_a_device_chooses_draw_the_same() {
    let gpu = common::gpu();
    assert_eq!((gpu.workgroup_side, gpu.specialise_kernel), (16, true), "lavapipe's defaults");
    assert_eq!(gpu.depth_format, ash::vk::Format::D32_SFLOAT);
    let scene = common::thick_scene(common::ukf(), 2);
    let camera = common::camera(&scene);
    let mut a = common::renderer(&gpu, &scene, 150, 110, 4);
    for (side, specialise, depth16) in [(8, true, false), (16, false, false), (16, true, true)] {
        let options = fiberpencil::gpu::GpuOptions {
            validation: true,
            workgroup_side: Some(side),
            specialise_kernel: Some(specialise),
            depth16,
            ..Default::default()
        };
        let other = fiberpencil::gpu::Gpu::new(&options).unwrap();
        assert_eq!((other.workgroup_side, other.specialise_kernel), (side, specialise));
        let depth = if depth16 { ash::vk::Format::D16_UNORM } else { ash::vk::Format::D32_SFLOAT };
        assert_eq!(other.depth_format, depth, "the depth format in force");
        let mut b = common::renderer(&other, &scene, 150, 110, 4);
        for (mode, style, kernel) in [
            (Mode::Thesis, Settings::default(), 3),
            (Mode::Thesis, Settings::default(), 2),
            (Mode::Fused, Settings::default(), 3),
            (Mode::Fused, Settings::pencil(), 3),
        ] {
            for post in [fiberpencil::settings::Post::Fragment, fiberpencil::settings::Post::Compute] {
                let settings = Settings { mode, post, kernel_size: kernel, ..style.clone() };
                let (want, _) = common::draw(&mut a, &scene, &camera, &settings);
                let (got, _) = common::draw(&mut b, &scene, &camera, &settings);
                let tolerance = if depth16 { 2 } else { 0 };
                let differs = |(p, q): &(&[u8], &[u8])| p.iter().zip(*q).any(|(x, y)| x.abs_diff(*y) > tolerance);
                let off = want.chunks_exact(4).zip(got.chunks_exact(4)).filter(differs).count();
                let case =
                    format!("{mode:?} {post:?} kernel {kernel}, {side}x{side} specialised {specialise} D16 {depth16}");
                eprintln!("{case}: {off} pixels differ");
                assert!(off <= if depth16 { want.len() / 4 / 100 } else { 0 }, "{case}: {off} pixels differ");
            }
        }
        drop(b);
        common::assert_no_validation_messages(&other);
    }
    // A kernel size pass 2 has no pipeline for is one sentence, before any pipeline is chosen.
    let settings = Settings { kernel_size: 4, ..Settings::default() };
    let error = a.render(&scene, &camera, &settings).unwrap_err().to_string();
    assert!(error.contains("pass 2's kernel size must be 2 (5x5) or 3 (7x7), not 4"), "{error}");
    drop(a);
    common::assert_no_validation_messages(&gpu);
}
