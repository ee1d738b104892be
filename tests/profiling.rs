//! What a GPU engineer reads off a frame: counters per pass that agree with
//! the scene, names and labels that capture tools and the validation layer
//! show.

mod common;

use fiberpencil::frame::FrameSync;
use fiberpencil::settings::{Mode, Post, Settings};

#[test]
fn counters_agree_with_the_scene() {
    let gpu = common::gpu();
    assert!(gpu.info.pipeline_statistics, "lavapipe has pipeline-statistics queries");
    let mut scene = common::thick_scene(common::ukf(), 2);
    scene.levels[1].shown = false;
    let (w, h) = (96u32, 80u32);
    let mut r = common::renderer(&gpu, &scene, w, h, 1);
    assert!(r.set_counters(true));
    let camera = common::camera(&scene);
    // Every tube drawn (culling leaves some out: tests/culling.rs).
    let every = Settings { occlusion_culling: false, ..Default::default() };
    for settings in [every.clone(), Settings { post: Post::Compute, ..every.clone() }] {
        let report = r.render(&scene, &camera, &settings).unwrap();
        // Compute mode's clears are a span of their own, which counts nothing.
        let (clears, passes): (Vec<_>, Vec<_>) = report.passes.iter().partition(|p| p.name == "clear");
        assert_eq!(clears.len(), (settings.post == Post::Compute) as usize);
        for c in clears {
            let n = c.counters.unwrap();
            assert_eq!(
                (n.input_assembly_primitives, n.fragment_shader_invocations, n.compute_shader_invocations),
                (0, 0, 0)
            );
        }
        let counted: Vec<_> = passes.iter().map(|p| (p.name.as_str(), p.counters.unwrap())).collect();
        eprintln!("{:?}: {counted:#?}", settings.post);
        let [geometry, neighbourhood, sweep] = [counted[0].1, counted[1].1, counted[2].1];
        // Pass 1 takes every triangle of the level before any is clipped or culled.
        assert_eq!(geometry.input_assembly_primitives as usize, scene.levels[0].triangles);
        // Rings are shared between segments: each tube has 4 vertices per point and its end
        // cap's 4, each shaded at least once and at most once per index drawn (a device
        // without a post-transform cache; lavapipe shades 53,793 for 52,172 here).
        let triangles = scene.levels[0].triangles as u64;
        let vertices: u64 = (0..scene.tubes.len())
            .filter(|&f| scene.level_of(f) == 0)
            .map(|f| 4 * (scene.tubes[f].points + scene.tubes[f].pieces) as u64)
            .sum();
        let shaded = geometry.vertex_shader_invocations;
        assert!((vertices..=3 * triangles).contains(&shaded), "{shaded} shaded, {vertices} vertices: {geometry:?}");
        assert!(geometry.fragment_shader_invocations > 0);
        match settings.post {
            // Passes 2 and 3 shade every pixel: one triangle over the viewport.
            // Vulkan lets a device count helper invocations too: lavapipe clips
            // the triangle into 3 and counts the 4x4 blocks along their 2 inner
            // edges twice (w*h + 512 here), so the bound is those blocks.
            Post::Fragment => {
                let pixels = (w * h) as u64;
                let bound = pixels + 8 * (w + h) as u64 + 32;
                for pass in [neighbourhood, sweep] {
                    assert_eq!(pass.input_assembly_primitives, 1);
                    let n = pass.fragment_shader_invocations;
                    assert!((pixels..=bound).contains(&n), "{n} fragments for {pixels} pixels");
                }
            }
            // As compute: one invocation per pixel of whole 16x16 groups.
            Post::Compute => {
                let groups = w.div_ceil(16) * h.div_ceil(16);
                assert_eq!(neighbourhood.compute_shader_invocations, (groups * 256) as u64);
                assert_eq!(neighbourhood.fragment_shader_invocations, 0);
                assert_eq!(sweep.compute_shader_invocations, (groups * 256) as u64);
            }
        }
    }
    // Fused mode: one geometry pass over every shown level.
    scene.levels[1].shown = true;
    let report = r.render(&scene, &camera, &Settings { mode: Mode::Fused, ..every }).unwrap();
    let geometry = report.passes[0].counters.unwrap();
    assert_eq!(geometry.input_assembly_primitives as usize, scene.triangles());
    drop(r);
    common::assert_no_validation_messages(&gpu);
}

#[test]
fn objects_have_names_and_frames_labels_for_capture_tools() {
    let gpu = common::gpu();
    assert!(gpu.info.debug_names);
    let scene = common::thick_scene(common::ukf(), 2);
    let mut r = common::renderer(&gpu, &scene, 64, 48, 1);
    let camera = common::camera(&scene);
    r.render(&scene, &camera, &Settings::default()).unwrap();
    // A deliberate, harmless mistake inside the frame (a line width the
    // device does not support) makes the validation layer say what it
    // knows of the command buffer and its labels.
    let device = gpu.device.clone();
    r.render_async(
        &scene,
        &camera,
        &Settings::default(),
        |cmd, _| {
            // SAFETY: a recording command buffer; the value is invalid on purpose and no pipeline uses it.
            unsafe { device.cmd_set_line_width(cmd, 2.0) };
            Ok(())
        },
        FrameSync::default(),
    )
    .unwrap();
    r.wait_next_slot().unwrap();
    let messages = gpu.validation_messages();
    assert!(messages.iter().all(|m| m.contains("vkCmdSetLineWidth")), "messages beside the mistake's: {messages:#?}");
    let probe = messages.first().expect("the layer saw the mistake");
    eprintln!("{probe}");
    assert!(probe.contains("[objects: frame slot 1]"), "the command buffer is named: {probe}");
    assert!(probe.contains("[labels: frame 2]"), "the frame's label is open: {probe}");
}
