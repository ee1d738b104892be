//! The GPU's pass 2 and pass 3 against the plain-Rust reference, on
//! G-buffers of real fibers read back from the GPU; pass 1 against the
//! CPU from its own G-buffer.
//!
//! Tolerances: pass 2 direction within 1e-4, depth within 1e-6, AO within
//! 1e-3; pass 3 colour within 2/255 (the 8-bit target rounds). Pixels may
//! exceed them only where a comparison sits on its threshold or a sweep
//! sample on a texel edge, at most 0.5% of the image.

mod common;

use common::reference::{self, Texels};
use fiberpencil::frame::targets::Target;
use fiberpencil::passes::{neighbourhood, sweep};
use fiberpencil::settings::{GBuffer, Mode, Pencil, Post, Rules, Settings, Style};
use fiberpencil::shaders::interface::rule;

const W: usize = 96;
const H: usize = 96;

/// The pixels where pass 2's outputs differ beyond the tolerances.
fn pass_2_differing(cpu: &[[f32; 4]], gpu: &[[f32; 4]]) -> usize {
    let beyond = |c: &[f32; 4], g: &[f32; 4]| {
        (c[0] - g[0]).abs() > 1e-4
            || (c[1] - g[1]).abs() > 1e-4
            || (c[2] - g[2]).abs() > 1e-6
            || (c[3] - g[3]).abs() > 1e-3
    };
    cpu.iter().zip(gpu).filter(|(c, g)| beyond(c, g)).count()
}

#[test]
fn passes_2_and_3_match_the_cpu_reference() {
    let gpu = common::gpu();
    let bundle = common::thick_scene(common::ukf(), 1);
    let mut bundle_camera = common::camera(&bundle);
    bundle_camera.zoom = 2.0;
    // The embedded whole brain at zoom 2, where tubes cross densely, panned
    // to where an outline pixel's outline neighbours are all lone pixels.
    let brain = common::scene(fiberpencil::fibers::load_named(None, None, None).unwrap().0, 1);
    let mut brain_camera = common::camera(&brain);
    brain_camera.zoom = 2.0;
    brain_camera.pan = glam::Vec2::new(-0.15, 0.0);
    // (kernel half size, SSAO, variant): 0 the thesis's values, 1 aligned
    // pixel directions and model strokes, 2 the pencil style, 3 the
    // thesis's values with half SSAO's darkening (on the ukf bundle); 4 the
    // pencil style on the whole brain, with silhouettes at jumps of 10 tube
    // diameters (some of them a pixel long); 5 the pencil style with some
    // of its rules only (no lone pixels, no SSAO off runs, no shared dots).
    let cases = [
        (2, true, 0),
        (3, true, 0),
        (3, false, 0),
        (3, true, 1),
        (3, true, 2),
        (3, true, 3),
        (3, true, 4),
        (3, true, 5),
    ];
    let cases = cases.into_iter().flat_map(|c| [(c, Post::Fragment), (c, Post::Compute)]);
    // Every case on RGBA32F G-buffers; one fragment and one compute case on RGBA16F.
    let runs = cases
        .map(|c| (c, GBuffer::Rgba32f))
        .chain([(((3, true, 0), Post::Fragment), GBuffer::Rgba16f), (((3, true, 0), Post::Compute), GBuffer::Rgba16f)]);
    let mut renderers = std::collections::HashMap::new();
    for (((kernel, ssao, variant), post), gbuffer) in runs {
        let (scene, camera) = if variant == 4 { (&brain, &brain_camera) } else { (&bundle, &bundle_camera) };
        let r = renderers
            .entry((gbuffer, variant == 4))
            .or_insert_with(|| common::renderer_with(&gpu, scene, W as u32, H as u32, 3, gbuffer));
        let aligned = variant == 1; // covers the scaled sweep too (zoom 2: 2 pixels a step)
                                    // The pencil style in thesis mode, whose pass 3 the reference is.
        let pencil = Settings { mode: Mode::Thesis, ..Settings::pencil() };
        let base = match variant {
            2 => pencil,
            4 => Settings { style: Style::Pencil(Pencil { outline_diameters: 10.0, ..Pencil::default() }), ..pencil },
            3 => Settings { ssao_strength: 0.5, ..Settings::default() },
            5 => Settings {
                rules: Rules::ALL.without(rule::LONE_PIXELS | rule::OFF_RUN_SSAO | rule::SHARED_DOTS),
                ..pencil
            },
            _ => Settings::default(),
        };
        let settings = Settings {
            kernel_size: kernel,
            ssao,
            pixel_directions: aligned || base.pixel_directions,
            aligned_directions: aligned || base.aligned_directions,
            strokes_model: aligned,
            post,
            background: [0.2, 0.3, 0.4],
            ..base
        };
        let (color, _) = common::draw(r, scene, camera, &settings);
        let extent = r.targets().extent;
        // The values the passes ran with: the pencil style's for this view.
        let settings = settings.for_view(camera, extent, scene.radius);
        let join_lone_pixels = settings.rules.has(rule::LONE_PIXELS | rule::LONE_OUTLINES);
        let fiber_runs = settings.rules.has(rule::READ_RUNS);
        let crossed_pixels = settings.rules.has(rule::CROSSED_PIXELS);
        if variant == 2 || variant == 4 {
            assert!(settings.wash > 0.0 && settings.sweep_size != Some(kernel), "{settings:?}");
            assert!(settings.taper > 0.0 && join_lone_pixels && fiber_runs, "{settings:?}");
        }
        let g0 = r.read_f32(Target::GBuffer0).unwrap();
        let g1 = r.read_f32(Target::GBuffer1).unwrap();
        let gpu_n = r.read_f32(Target::Neighbourhood).unwrap();
        let target = |texels| Texels { width: W, height: H, texels };
        let fibers = g0.iter().filter(|p| p[3] < 1.0).count();
        assert!(fibers > W * H / 10, "only {fibers} fiber pixels: the test would prove little");

        let cpu_n =
            reference::neighbourhood(&target(&g0), &target(&g1), &neighbourhood::params(&settings, extent), false);
        let off2 = pass_2_differing(&cpu_n, &gpu_n);
        assert!(off2 * 200 <= W * H, "pass 2: {off2} of {} pixels differ (kernel {kernel})", W * H);
        let outlines = gpu_n.iter().filter(|p| p[2] < 0.0).count();
        assert!(outlines > 0, "no outline pixels");

        // Pass 3 from the GPU's own pass 2 output, so each pass is checked alone.
        let params = sweep::params(&settings, extent, camera.zoom, scene.levels[0].color);
        let cpu_3 = reference::sweep(&target(&g0), &target(&gpu_n), &params);
        let bg = settings.background.map(|v| v * 255.0);
        let off3 = cpu_3
            .iter()
            .zip(color.chunks_exact(4))
            .filter(|(c, g)| {
                let want = match c {
                    Some((rgba, _)) => [rgba[0] * 255.0, rgba[1] * 255.0, rgba[2] * 255.0],
                    None => bg,
                };
                (0..3).any(|k| (want[k] - g[k] as f32).abs() > 2.0)
            })
            .count();
        // Lone pixels and lone outline pixels, drawn as a neighbour: every one
        // as the reference draws it.
        let lone_outline = |i: usize| {
            reference::outline_drawn_as(&target(&g0), &target(&gpu_n), (i % W, i / W), settings.depth_threshold, true)
                != (i % W, i / W)
        };
        let lone: Vec<usize> = (0..W * H)
            .filter(|&i| {
                join_lone_pixels
                    && (reference::drawn_as(&target(&g0), (i % W, i / W), settings.depth_threshold) != (i % W, i / W)
                        || lone_outline(i))
            })
            .collect();
        if join_lone_pixels {
            assert!(!lone.is_empty(), "no lone pixel: the test would not see them joined");
            let outlines_joined = lone.iter().filter(|&&i| lone_outline(i)).count();
            assert!(
                variant != 4 || outlines_joined > 0,
                "no lone outline pixel of {outlines}: the test would not see it joined"
            );
            // Joined although beside outline pixels, each of them lone.
            let beside_lone = lone
                .iter()
                .filter(|&&i| {
                    lone_outline(i)
                        && reference::neighbours(&target(&g0), (i % W, i / W)).any(|(x, y)| gpu_n[y * W + x][2] < 0.0)
                })
                .count();
            assert!(
                variant != 4 || beside_lone > 0,
                "no outline pixel beside lone outline pixels only: the test would not see it joined"
            );
        }
        // How many of `pixels` (each on a fiber) the GPU draws otherwise than the reference.
        let drawn_otherwise = |pixels: &[usize]| {
            pixels
                .iter()
                .filter(|&&i| {
                    let (c, g) = (cpu_3[i].expect("a fiber pixel is drawn").0, &color[i * 4..i * 4 + 3]);
                    (0..3).any(|k| (c[k] * 255.0 - g[k] as f32).abs() > 2.0)
                })
                .count()
        };
        let lone_off = drawn_otherwise(&lone);
        assert_eq!(lone_off, 0, "{lone_off} of {} lone pixels are drawn otherwise than the reference", lone.len());
        // Pixels whose surface does not go on along their fiber draw no
        // stroke: every one as the reference draws it.
        let params_common = &params.common;
        let no_run: Vec<usize> = (0..W * H)
            .filter(|&i| {
                let (x, y) = if join_lone_pixels {
                    reference::drawn_as(&target(&g0), (i % W, i / W), settings.depth_threshold)
                } else {
                    (i % W, i / W)
                };
                fiber_runs
                    && g0[y * W + x][3] < 1.0
                    && gpu_n[y * W + x][2] >= 0.0
                    && !reference::fiber_run(
                        &target(&g0),
                        &target(&gpu_n),
                        (x as f32 + 0.5, y as f32 + 0.5),
                        params_common,
                    )
                    .0
            })
            .collect();
        if fiber_runs {
            assert!(!no_run.is_empty(), "no pixel off a run: the test would not see it");
        }
        let no_run_off = drawn_otherwise(&no_run);
        assert_eq!(
            no_run_off,
            0,
            "{no_run_off} of {} pixels off a run are drawn otherwise than the reference",
            no_run.len()
        );
        // Pixels where sweepCrossed's rules change the dot dragged: every
        // one as the reference draws it.
        let on_runs: Vec<usize> = (0..W * H)
            .filter(|&i| {
                fiber_runs
                    && crossed_pixels
                    && g0[i][3] < 1.0
                    && gpu_n[i][2] >= 0.0
                    && !no_run.contains(&i)
                    && !lone.contains(&i)
            })
            .collect();
        let rules: Vec<(usize, reference::Crossed)> = on_runs
            .iter()
            .map(|&i| (i, reference::crossed_rules(&target(&g0), &target(&gpu_n), (i % W, i / W), params_common)))
            .collect();
        let with = |chosen: fn(&reference::Crossed) -> bool| -> Vec<usize> {
            rules.iter().filter(|(_, c)| chosen(c)).map(|&(i, _)| i).collect()
        };
        let (again, alone) = (with(|c| c.off_run), with(|c| c.alone));
        for (what, pixels) in [("with a dot off a run in reach", &again), ("with a dot no neighbour draws", &alone)] {
            if fiber_runs && crossed_pixels {
                assert!(!pixels.is_empty(), "no pixel {what}: the test would not see it");
            }
            let off = drawn_otherwise(pixels);
            assert_eq!(off, 0, "{off} of {} pixels {what} are drawn otherwise than the reference", pixels.len());
        }
        // Pixels on a run that SSAO would darken more than every neighbour on
        // their surface, lifted to the least of them: every one as the
        // reference draws it.
        let lifted: Vec<usize> = on_runs
            .iter()
            .copied()
            .filter(|&i| {
                let (x, y) = (i % W, i / W);
                let ao = reference::fiber_run(
                    &target(&g0),
                    &target(&gpu_n),
                    (x as f32 + 0.5, y as f32 + 0.5),
                    params_common,
                )
                .1;
                reference::surface_ao(&target(&g0), &target(&gpu_n), (x, y), params_common)
                    .is_some_and(|(_, least)| least > ao)
            })
            .collect();
        if fiber_runs && crossed_pixels && ssao {
            assert!(!lifted.is_empty(), "no pixel whose SSAO is lifted: the test would not see it");
        }
        let lifted_off = drawn_otherwise(&lifted);
        assert_eq!(
            lifted_off,
            0,
            "{lifted_off} of {} pixels whose SSAO is lifted are drawn otherwise than the reference",
            lifted.len()
        );
        eprintln!("{gbuffer:?} {post:?} kernel {kernel} ssao {ssao} variant {variant}: {fibers} fiber pixels, {outlines} outline, {} lone, {} off a run, {} with a dot off a run in reach, {} with a dot no neighbour draws, {} with SSAO lifted; pass 2 off {off2}, pass 3 off {off3}", lone.len(), no_run.len(), again.len(), alone.len(), lifted.len());
        assert!(off3 * 200 <= W * H, "pass 3: {off3} of {} pixels differ (kernel {kernel}, ssao {ssao})", W * H);
    }
    drop(renderers);
    common::assert_no_validation_messages(&gpu);
    assert_eq!(gpu.live_allocations(), 0, "GPU memory leaked");
}

/// Pass 1 against the CPU, from the G-buffer alone: each fiber pixel's
/// window depth (G-buffer 1 z) and position give back its point on the
/// tube (inverse projection); from that point the CPU computes the linear
/// depth, the texture coordinate, the decoded grey of the level's random
/// texture (thesis 5.4) and the screen direction of its (straight) fiber,
/// and the G-buffer must hold the same: in the thesis's style, and in the
/// pencil style, whose texture repeats and whose directions are in pixels.
///
/// Tolerances, at every fiber pixel: linear depth within 1e-4; direction
/// within 1 degree; the grey exact, except where the point lies within
/// 0.02 texel of a texel's or a dot's edge (the inverse projection's
/// rounding), at most 1 % of the pixels (measured: 0 off; 2, 4 and 0 at
/// an edge of about 2,030).
/// Fused pass 2 (every level in one G-buffer) against the reference's
/// fused mode, with the thesis's outlines of other levels and the pencil
/// style's, fragment and compute: as the thesis-mode test's tolerances.
#[test]
fn fused_pass_2_matches_the_cpu_reference() {
    let gpu = common::gpu();
    let scene = common::thick_scene(common::ukf(), 3);
    let mut camera = common::camera(&scene);
    camera.zoom = 2.0;
    let mut r = common::renderer(&gpu, &scene, W as u32, H as u32, 3);
    for (style, post) in [
        (Settings::default(), Post::Fragment),
        (Settings::default(), Post::Compute),
        (Settings::pencil(), Post::Fragment),
    ] {
        let settings = Settings { mode: Mode::Fused, post, ..style };
        common::draw(&mut r, &scene, &camera, &settings);
        let extent = r.targets().extent;
        let settings = settings.for_view(&camera, extent, scene.radius);
        let (g0, g1) = (r.read_f32(Target::GBuffer0).unwrap(), r.read_f32(Target::GBuffer1).unwrap());
        let gpu_n = r.read_f32(Target::Neighbourhood).unwrap();
        let target = |texels| Texels { width: W, height: H, texels };
        let params = neighbourhood::params(&settings, extent);
        let levels: std::collections::BTreeSet<i32> = g1.iter().map(|t| t[3] as i32).filter(|&l| l >= 0).collect();
        assert!(levels.len() >= 2, "levels {levels:?}: the test would prove little");
        let cpu_n = reference::neighbourhood(&target(&g0), &target(&g1), &params, true);
        let off = pass_2_differing(&cpu_n, &gpu_n);
        let case = format!("{:?} {post:?}, level outlines {}", settings.style, params.level_outlines);
        assert!(off * 200 <= W * H, "fused pass 2, {case}: {off} of {} pixels differ", W * H);
        assert!(gpu_n.iter().any(|p| p[2] < 0.0 && p[0] >= 0.0), "{case}: no outline with its level");
    }
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn pass_1_matches_the_cpu() {
    use fiberpencil::camera::Camera;
    use fiberpencil::fibers::Scalar;
    use fiberpencil::scene::{Scene, SceneOptions};
    use fiberpencil::texture::{random_texture, TEXTURE_SIZE};
    use glam::{Mat4, Vec3, Vec4};

    let gpu = common::gpu();
    let (w, h) = (160u32, 120u32);
    // Five straight fibers, apart, in different directions, seen from +x.
    let v = Vec3::new;
    let lines = [
        (v(0.0, -40.0, -30.0), v(0.0, 40.0, -30.0)),
        (v(0.0, -40.0, -10.0), v(0.0, 30.0, 20.0)),
        (v(-20.0, -30.0, 30.0), v(20.0, 35.0, 35.0)),
        (v(0.0, 20.0, -40.0), v(0.0, 20.0, 0.0)),
        (v(10.0, -40.0, 10.0), v(-10.0, -10.0, 40.0)),
    ];
    let polylines: Vec<Vec<Vec3>> =
        lines.iter().map(|&(a, b)| (0..=20).map(|t| a.lerp(b, t as f32 / 20.0)).collect()).collect();
    let mut f = common::polylines(&polylines);
    f.fiber_scalars.push(Scalar { name: "u".into(), values: vec![0.0; lines.len()] });
    let scene = Scene::new(f, &SceneOptions { levels: Some(1), radius: Some(2.0), ..Default::default() }).unwrap();
    let seed = 3;
    let mut r = common::renderer(&gpu, &scene, w, h, seed);
    let texels = random_texture(&scene.levels[0].texture, seed);
    let n = TEXTURE_SIZE as f32;

    // The pencil style at zoom 8 repeats the texture (scale above 1).
    for (base, zoom) in [(Settings::default(), 1.0), (Settings::pencil(), 1.0), (Settings::pencil(), 8.0)] {
        let camera = Camera::framing(scene.aabb.0, scene.aabb.1, 0.0, 0.0, zoom);
        let extent = ash::vk::Extent2D { width: w, height: h };
        let settings = base.for_view(&camera, extent, scene.radius);
        common::draw(&mut r, &scene, &camera, &base);
        let (g0, g1) = (r.read_f32(Target::GBuffer0).unwrap(), r.read_f32(Target::GBuffer1).unwrap());
        let u = camera.uniform(w as f32 / h as f32);
        let mv = Mat4::from_cols_array_2d(&u.model_view);
        let mvp = Mat4::from_cols_array_2d(&u.model_view_projection);
        let inverse = mvp.inverse();
        // The camera's box: the scene's, padded by a thousandth.
        let (lo, hi) = (camera.aabb_min, camera.aabb_max);
        let project = |p: Vec3| {
            let c = mvp * p.extend(1.0);
            glam::Vec2::new(c.x / c.w, c.y / c.w)
        };
        let (mut fiber_pixels, mut depth_off, mut direction_off, mut grey_off, mut edge) = (0, 0, 0, 0, 0);
        for py in 0..h as usize {
            for px in 0..w as usize {
                let i = py * w as usize + px;
                if g0[i][3] >= 1.0 {
                    continue;
                }
                fiber_pixels += 1;
                let ndc = Vec4::new(
                    (px as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                    (py as f32 + 0.5) / h as f32 * 2.0 - 1.0,
                    g1[i][2],
                    1.0,
                );
                let world = inverse * ndc;
                let p = world.truncate() / world.w;
                // Linear depth.
                let view = mv * p.extend(1.0);
                let linear = (-view.z - u.z_near) / (u.z_far - u.z_near);
                depth_off += ((linear - g0[i][3]).abs() > 1e-4) as usize;
                // Direction: of the nearest fiber, projected and normalised.
                let (a, b) = lines
                    .iter()
                    .min_by(|x, y| {
                        let d = |&(a, b): &&(Vec3, Vec3)| {
                            let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                            (a + (b - a) * t).distance(p)
                        };
                        d(x).total_cmp(&d(y))
                    })
                    .unwrap();
                let d = (*b - *a).normalize();
                let mut screen = project(p + d) - project(p);
                screen *= glam::Vec2::new(u.direction_scale[0], u.direction_scale[1]);
                if settings.pixel_directions {
                    screen *= glam::Vec2::new(w as f32 * 0.5, h as f32 * 0.5);
                }
                let got = glam::Vec2::new(g1[i][0], g1[i][1]).normalize();
                direction_off += (got.angle_to(screen.normalize()).abs().to_degrees() > 1.0) as usize;
                // Texture coordinate and the decoded grey (thesis 5.4).
                let t = (p - lo) / (hi - lo) * settings.texture_scale;
                let (tx, tz) = (t.x * n, t.z * n);
                let texel = texels
                    [(tz.floor().rem_euclid(n) as usize) * TEXTURE_SIZE as usize + tx.floor().rem_euclid(n) as usize];
                let mut grey = 1.0;
                let mut near_edge = [tx, tz].iter().any(|c| (c - c.round()).abs() < 0.02);
                if texel[0] < 0.999 {
                    let rest = (t.y / texel[2]).fract();
                    near_edge |= (rest - texel[1] / texel[2]).abs() < 0.02 || !(0.02..=0.98).contains(&rest);
                    if rest < texel[1] / texel[2] {
                        grey = texel[0];
                    }
                }
                if (grey - g0[i][0]).abs() > 1e-6 {
                    if near_edge {
                        edge += 1;
                    } else {
                        grey_off += 1;
                    }
                }
            }
        }
        eprintln!(
            "texture scale {}, pixel directions {}: {fiber_pixels} fiber pixels; depth off {depth_off}, direction off {direction_off}, grey off {grey_off} (+{edge} at an edge)",
            settings.texture_scale, settings.pixel_directions
        );
        assert!(fiber_pixels > (w * h) as usize / 20, "too few fiber pixels to judge: {fiber_pixels}");
        assert_eq!(depth_off, 0, "linear depth off at {depth_off} of {fiber_pixels} pixels");
        assert_eq!(direction_off, 0, "direction off at {direction_off} of {fiber_pixels} pixels");
        assert!((grey_off + edge) * 100 <= fiber_pixels, "grey: {grey_off} + {edge} at an edge of {fiber_pixels}");
        assert_eq!(grey_off, 0, "grey away from an edge");
    }
    drop(r);
    common::assert_no_validation_messages(&gpu);
}
