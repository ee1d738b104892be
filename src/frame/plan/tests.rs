//! Plans: every frame binds what its passes take, and a plan that binds wrongly is rejected.

use super::*;
use crate::settings::GBuffer;

/// Every combination of the frame's choices, over every subset of 4 levels.
fn every_frame() -> Vec<(Settings, Vec<Drawn>, Option<f32>)> {
    let mut frames = Vec::new();
    for mode in [Mode::Thesis, Mode::Fused] {
        for post in [Post::Fragment, Post::Compute] {
            for (ssao, ssao_global) in [(true, false), (true, true), (false, true), (false, false)] {
                for subset in 0..16usize {
                    let levels: Vec<Drawn> = (0..4)
                        .filter(|i| subset & (1 << i) != 0)
                        .map(|index| Drawn { index, color: [index as f32 / 4.0, 0.5, 0.5] })
                        .collect();
                    for slices in [None, Some(1.0), Some(0.5)] {
                        let settings = Settings { mode, post, ssao, ssao_global, ..Default::default() };
                        frames.push((settings, levels.clone(), slices));
                    }
                }
            }
        }
    }
    frames
}

#[test]
fn every_plan_binds_what_its_passes_take() {
    let extent = vk::Extent2D { width: 64, height: 48 };
    for (settings, levels, slices) in every_frame() {
        let plan = Plan::frame(&settings, &levels, extent, 1.0, slices);
        for gbuffer in [GBuffer::Rgba32f, GBuffer::Rgba16f] {
            let formats = crate::passes::Formats { gbuffer: gbuffer.format(), depth: crate::passes::DEPTH_FORMAT };
            if let Err(e) = plan.check(formats) {
                panic!("{e}\n{settings:?}, levels {levels:?}:\n{plan}");
            }
        }
        let writes_color = plan.steps.iter().any(|s| match s {
            Step::Clear { target, .. } => *target == Target::Color,
            Step::Pass(p) => p.outputs.iter().any(|o| o.target == Target::Color),
        });
        assert!(writes_color, "the plan never writes the final image");
        let names: Vec<&str> = plan.timestamps().collect();
        // Each geometry pass follows the slice pass where there are opaque slices; see-through
        // ones are drawn after the last sweep.
        let geometry = |prefix: &str| {
            let slices = (slices == Some(1.0)).then(|| format!("{prefix}/slices"));
            slices.into_iter().chain([format!("{prefix}/geometry")]).collect::<Vec<_>>()
        };
        let over: Vec<String> = match slices {
            Some(o) if o < 1.0 && !levels.is_empty() => vec!["slices/layer".into(), "slices/over".into()],
            _ => vec![],
        };
        let expected: Vec<String> = match (levels.len(), settings.mode) {
            (0, _) => vec![],
            (_, Mode::Fused) => {
                geometry("fused").into_iter().chain(["fused/neighbourhood".into(), "fused/sweep".into()]).collect()
            }
            (_, Mode::Thesis) => {
                let occluders = settings.ssao && settings.ssao_global;
                let pre = if occluders { geometry("occluders") } else { vec![] };
                pre.into_iter()
                    .chain(levels.iter().flat_map(|l| {
                        let level = format!("level{}", l.index + 1);
                        geometry(&level).into_iter().chain(["neighbourhood", "sweep"].map(|p| format!("{level}/{p}")))
                    }))
                    .collect()
            }
        };
        let cleared = levels.is_empty() || settings.post == Post::Compute;
        let clear = cleared.then(|| "clear".to_string());
        let expected: Vec<String> = clear.into_iter().chain(expected).chain(over).collect();
        assert_eq!(names, expected, "{settings:?}");
    }
    let formats = crate::passes::Formats { gbuffer: GBuffer::Rgba32f.format(), depth: crate::passes::DEPTH_FORMAT };
    assert!(Plan::floor(&[Drawn { index: 2, color: [0.0; 3] }]).check(formats).is_ok());
}

#[test]
fn a_plan_that_binds_wrongly_is_rejected() {
    let levels = [Drawn { index: 0, color: [1.0, 0.5, 0.0] }];
    let extent = vk::Extent2D { width: 64, height: 48 };
    let format = crate::passes::Formats { gbuffer: GBuffer::Rgba32f.format(), depth: crate::passes::DEPTH_FORMAT };
    let good = Plan::frame(&Settings::default(), &levels, extent, 1.0, None);
    let mut wrong = good.clone();
    wrong.steps.swap(0, 1);
    assert_eq!(wrong.check(format).unwrap_err(), "step 1 (neighbourhood): reads gbuffer0, which nothing wrote before");
    let mut wrong = good.clone();
    if let Step::Pass(p) = &mut wrong.steps[2] {
        p.push = Push::Neighbourhood(neighbourhood::params(&Settings::default(), extent));
    }
    assert!(wrong.check(format).unwrap_err().contains("pushes NeighbourhoodParams"));
    let mut wrong = good;
    if let Step::Pass(p) = &mut wrong.steps[0] {
        p.outputs[2].target = Target::Color;
    }
    assert_eq!(
        wrong.check(format).unwrap_err(),
        "step 1 (geometry): final colour has the wrong format for attachment 2"
    );
    // Inputs are matched to bindings by name: a name the pass lacks, a binding left unbound.
    let good = Plan::frame(&Settings::default(), &levels, extent, 1.0, None);
    let mut wrong = good.clone();
    if let Step::Pass(p) = &mut wrong.steps[1] {
        p.inputs[0].0 = "depthTexture";
    }
    assert_eq!(
        wrong.check(format).unwrap_err(),
        "step 2 (neighbourhood): binds depthTexture, which is no sampled binding of the neighbourhood interface"
    );
    let mut wrong = good.clone();
    if let Step::Pass(p) = &mut wrong.steps[1] {
        p.inputs.remove(2);
    }
    assert_eq!(
        wrong.check(format).unwrap_err(),
        "step 2 (neighbourhood): leaves its sampled binding occluderTex unbound"
    );
    // Their order is free: the binding order comes from the interface.
    let mut reordered = good.clone();
    if let Step::Pass(p) = &mut reordered.steps[1] {
        p.inputs.reverse();
        assert_eq!(p.sampled(), [Target::GBuffer0, Target::GBuffer1, Target::GBuffer0]);
    }
    assert_eq!(reordered.check(format), Ok(()));
}
