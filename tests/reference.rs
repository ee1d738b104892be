//! The GPU's pass 2 and pass 3 against the plain-Rust reference, on
//! G-buffers of real fibers read back from the GPU.
//!
//! Tolerances: pass 2 direction within 1e-4, depth within 1e-6, AO within
//! 1e-3; pass 3 colour within 2/255 (the 8-bit target rounds). Pixels may
//! exceed them only where a comparison sits on its threshold or a sweep
//! sample on a texel edge, at most 0.5% of the image.

mod common;

use common::reference::{self, Texels};
use fiberpencil::frame::targets::Target;
use fiberpencil::passes::{neighbourhood, sweep};
use fiberpencil::settings::{GBuffer, Post, Settings};

const W: usize = 96;
const H: usize = 96;

#[test]
fn passes_2_and_3_match_the_cpu_reference() {
    let gpu = common::gpu();
    let scene = common::thick_scene(common::ukf(), 1);
    let mut camera = common::camera(&scene);
    camera.zoom = 2.0;
    // (kernel half size, SSAO, variant): 0 the thesis's values, 1 aligned
    // pixel directions and model strokes, 2 the pencil style.
    let cases = [(2, true, 0), (3, true, 0), (3, false, 0), (3, true, 1), (3, true, 2)];
    let cases = cases.into_iter().flat_map(|c| [(c, Post::Fragment), (c, Post::Compute)]);
    // Every case on RGBA32F G-buffers; one fragment and one compute case on RGBA16F.
    let runs = cases
        .map(|c| (c, GBuffer::Rgba32f))
        .chain([(((3, true, 0), Post::Fragment), GBuffer::Rgba16f), (((3, true, 0), Post::Compute), GBuffer::Rgba16f)]);
    let mut renderers = std::collections::HashMap::new();
    for (((kernel, ssao, variant), post), gbuffer) in runs {
        let r = renderers
            .entry(gbuffer)
            .or_insert_with(|| common::renderer_with(&gpu, &scene, W as u32, H as u32, 3, gbuffer));
        let aligned = variant == 1; // covers the scaled sweep too (zoom 2: 2 pixels a step)
        let base = if variant == 2 { Settings::pencil() } else { Settings::default() };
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
        let (color, _) = common::draw(r, &scene, &camera, &settings);
        let extent = r.targets().extent;
        // The values the passes ran with: the pencil style's for this view.
        let settings = settings.for_view(&camera, extent, scene.radius);
        if variant == 2 {
            assert!(settings.wash > 0.0 && settings.sweep_size != Some(kernel), "{settings:?}");
        }
        let g0 = r.read_f32(Target::GBuffer0).unwrap();
        let g1 = r.read_f32(Target::GBuffer1).unwrap();
        let gpu_n = r.read_f32(Target::Neighbourhood).unwrap();
        let target = |texels| Texels { width: W, height: H, texels };
        let fibers = g0.iter().filter(|p| p[3] < 1.0).count();
        assert!(fibers > W * H / 10, "only {fibers} fiber pixels: the test would prove little");

        let cpu_n = reference::neighbourhood(&target(&g0), &target(&g1), &neighbourhood::params(&settings, extent));
        let off2 = cpu_n
            .iter()
            .zip(&gpu_n)
            .filter(|(c, g)| {
                (c[0] - g[0]).abs() > 1e-4
                    || (c[1] - g[1]).abs() > 1e-4
                    || (c[2] - g[2]).abs() > 1e-6
                    || (c[3] - g[3]).abs() > 1e-3
            })
            .count();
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
        eprintln!("{gbuffer:?} {post:?} kernel {kernel} ssao {ssao} variant {variant}: {fibers} fiber pixels, {outlines} outline; pass 2 off {off2}, pass 3 off {off3}");
        assert!(off3 * 200 <= W * H, "pass 3: {off3} of {} pixels differ (kernel {kernel}, ssao {ssao})", W * H);
    }
    drop(renderers);
    common::assert_no_validation_messages(&gpu);
    assert_eq!(gpu.live_allocations(), 0, "GPU memory leaked");
}
