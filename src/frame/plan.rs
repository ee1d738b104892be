//! A frame as a plan: the list of steps it runs (which pass, reading which
//! targets, writing which, timed under which name), made from the settings
//! and the levels to draw by one function per kind of frame. The recorder
//! (src/frame/record.rs) runs any plan and places its barriers;
//! `fiberpencil render --print-plan` prints one.

use std::fmt;

use ash::vk;

use super::targets::Target;
use crate::camera::{Camera, CameraUniform};
use crate::passes::geometry::{CLEAR_GBUFFER0, CLEAR_GBUFFER1};
use crate::passes::slices::CLEAR_SLICE_LAYER;
use crate::passes::{neighbourhood, sweep, PassId, Program, Push};
use crate::scene::Drawn;
use crate::settings::{ColorBy, Mode, Post, Settings, Tubes};
use crate::shaders::interface::SliceOverParams;

/// What a pass finds in an attachment or storage image when it starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    /// Cleared to this value (depth in the first component).
    Clear([f32; 4]),
    /// What the steps before wrote.
    Keep,
    /// Anything: the pass writes every pixel.
    Discard,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    pub target: Target,
    pub load: Load,
}

#[derive(Clone, Debug, PartialEq)]
pub struct PassStep {
    pub pass: PassId,
    /// The levels whose tubes a tube pass draws, by scene index.
    pub levels: Vec<usize>,
    /// Sampled images, each by the name of the pass's binding it is bound
    /// at (`Plan::check`: every sampled binding once, no other name).
    pub inputs: Vec<(&'static str, Target)>,
    /// Attachments (graphics) or storage images (compute), in order.
    pub outputs: Vec<Output>,
    pub push: Push,
    /// The name of the span this step ends in the frame's timings.
    pub timestamp: Option<String>,
}

// A frame has a dozen steps at most, made once a frame: a clear as large
// as a pass (its push constants, 128 bytes at most) costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Step {
    /// Clears a colour target outside any pass; the last of the frame's
    /// clears ends the span "clear", so that their time is not the next
    /// pass's.
    Clear {
        target: Target,
        value: [f32; 4],
        timestamp: Option<String>,
    },
    Pass(PassStep),
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    pub steps: Vec<Step>,
    /// What the frame's view resolved to (`Plan::resolve`); none for a
    /// plan of steps alone, which can be printed and checked, not drawn.
    pub view: Option<Resolved>,
}

/// What a frame needs of its view besides its steps, resolved once.
#[derive(Clone, Debug, PartialEq)]
pub struct Resolved {
    /// The camera, with a depth range that holds the slices too.
    pub camera: Camera,
    /// The settings for this view (`Settings::for_view`): the pencil
    /// style's scales turned into the thesis's parameters.
    pub settings: Settings,
    /// The tube passes' uniform block.
    pub uniform: CameraUniform,
}

impl Plan {
    /// The timestamps the plan takes, in order.
    pub fn timestamps(&self) -> impl Iterator<Item = &str> {
        self.steps.iter().filter_map(|s| match s {
            Step::Pass(p) => p.timestamp.as_deref(),
            Step::Clear { timestamp, .. } => timestamp.as_deref(),
        })
    }

    /// Everything a frame of `levels` seen by `camera` at `extent` needs,
    /// from `settings` and the tubes' `radius`, with slices whose corners
    /// are `slice_corners` at `slice_opacity`: the view's camera, settings
    /// and uniform block, and the steps with their push constants. The
    /// renderer draws only plans made here.
    pub fn resolve(
        settings: &Settings,
        camera: &Camera,
        extent: vk::Extent2D,
        radius: f32,
        levels: &[Drawn],
        (slice_corners, slice_opacity): (&[glam::Vec3], f32),
    ) -> Plan {
        let camera = camera.holding(slice_corners);
        let view = settings.for_view(&camera, extent, radius);
        let (w, h) = (extent.width as f32, extent.height as f32);
        let mut uniform = camera.uniform(w / h);
        if view.pixel_directions {
            uniform.direction_scale = [w * 0.5, h * 0.5];
        }
        uniform.tube_radius = view.tube_radius(&camera, extent, radius);
        uniform.texture_scale = view.texture_scale;
        let slices = (!slice_corners.is_empty()).then_some(slice_opacity);
        let plan = Plan::frame(&view, levels, extent, camera.zoom, slices);
        Plan { view: Some(Resolved { camera, settings: view, uniform }), ..plan }
    }

    /// The frame of `settings` drawing `levels` on a target of `extent`,
    /// the camera at `zoom`: the thesis's three passes per level, or the
    /// fused mode's three for all; fragment or compute passes 2 and 3; the
    /// occluder pre-pass of `--ssao global`; with `slices` at opacity 1,
    /// the slice pass before every geometry pass, into the same targets;
    /// below 1, the slice layer and slices-over passes after the last
    /// sweep (src/passes/slices.rs). No level: a cleared image.
    pub fn frame(settings: &Settings, levels: &[Drawn], extent: vk::Extent2D, zoom: f32, slices: Option<f32>) -> Plan {
        let [r, g, b] = settings.background;
        let background = [r, g, b, 1.0];
        let mut steps = Vec::new();
        if levels.is_empty() {
            steps.push(Step::Clear { target: Target::Color, value: background, timestamp: Some("clear".into()) });
            return Plan { steps, view: None };
        }
        let compute = settings.post == Post::Compute;
        if compute {
            steps.push(Step::Clear { target: Target::Color, value: background, timestamp: None });
            let clear = Some("clear".into());
            steps.push(Step::Clear { target: Target::ComputeDepth, value: [1.0; 4], timestamp: clear });
        }
        let neighbourhood = Push::Neighbourhood(neighbourhood::params(settings, extent));
        let direction = settings.color_by == ColorBy::Direction;
        let see_through = slices.filter(|&opacity| opacity < 1.0);
        let slices = slices.is_some() && see_through.is_none();
        match settings.mode {
            Mode::Fused => {
                let all: Vec<usize> = levels.iter().map(|l| l.index).collect();
                let mut colors = vec![[0.0; 3]; all.iter().max().map_or(0, |m| m + 1)];
                for l in levels {
                    colors[l.index] = l.color;
                }
                let sweep = Push::FusedSweep(sweep::fused_params(settings, extent, zoom, &colors));
                steps.extend(geometry(all, Target::GBuffer0, "fused", slices, direction, settings.tubes));
                let (n, s) = if compute {
                    (PassId::NeighbourhoodFusedCompute, PassId::SweepFusedCompute)
                } else {
                    (PassId::NeighbourhoodFused, PassId::SweepFused)
                };
                steps.push(neighbourhood_step(n, Target::GBuffer0, neighbourhood, "fused/neighbourhood".into()));
                steps.extend(runs_step(PassId::RunsFused, settings, extent, zoom, "fused/runs".into()));
                steps.push(sweep_step(s, background, true, settings.rules.read_runs(), sweep, "fused/sweep".into()));
            }
            Mode::Thesis => {
                let occluders = if settings.ssao && settings.ssao_global {
                    // Every level's geometry: G-buffer 0 into the occluders; G-buffer 1 and the
                    // depth serve as scratch, cleared again by each level's pass.
                    let all = levels.iter().map(|l| l.index).collect();
                    steps.extend(geometry(all, Target::Occluders, "occluders", slices, false, settings.tubes));
                    Target::Occluders
                } else {
                    Target::GBuffer0
                };
                let (n, s) = if compute {
                    (PassId::NeighbourhoodCompute, PassId::SweepCompute)
                } else {
                    (PassId::Neighbourhood, PassId::Sweep)
                };
                for (i, level) in levels.iter().enumerate() {
                    let name = |pass: &str| format!("level{}/{pass}", level.index + 1);
                    let sweep = Push::Sweep(sweep::params(settings, extent, zoom, level.color));
                    let prefix = format!("level{}", level.index + 1);
                    steps.extend(geometry(
                        vec![level.index],
                        Target::GBuffer0,
                        &prefix,
                        slices,
                        direction,
                        settings.tubes,
                    ));
                    steps.push(neighbourhood_step(n, occluders, neighbourhood, name("neighbourhood")));
                    steps.extend(runs_step(PassId::Runs, settings, extent, zoom, name("runs")));
                    steps.push(sweep_step(s, background, i == 0, settings.rules.read_runs(), sweep, name("sweep")));
                }
            }
        }
        if let Some(opacity) = see_through {
            steps.extend(slices_over(opacity, compute));
        }
        Plan { steps, view: None }
    }

    /// The benchmark's floor: `levels`' tubes alone, with a trivial shader
    /// into the final image.
    pub fn floor(levels: &[Drawn]) -> Plan {
        if levels.is_empty() {
            let clear = Step::Clear { target: Target::Color, value: [1.0; 4], timestamp: Some("clear".into()) };
            return Plan { steps: vec![clear], view: None };
        }
        Plan {
            steps: vec![Step::Pass(PassStep {
                pass: PassId::Floor,
                levels: levels.iter().map(|l| l.index).collect(),
                inputs: vec![],
                outputs: vec![
                    Output { target: Target::Color, load: Load::Clear([1.0; 4]) },
                    Output { target: Target::ColorDepth, load: Load::Clear([1.0; 4]) },
                ],
                push: Push::Levels { direction_colors: false },
                timestamp: Some("floor".into()),
            })],
            view: None,
        }
    }

    /// Fails where a step binds targets its pass cannot take (count,
    /// format, usage, push constants) or reads a target that nothing in
    /// the frame wrote before; with the renderer's `formats`.
    pub fn check(&self, formats: crate::passes::Formats) -> Result<(), String> {
        let mut written = std::collections::BTreeSet::new();
        for (n, step) in self.steps.iter().enumerate() {
            let p = match step {
                Step::Clear { target, .. } => {
                    written.insert(*target);
                    continue;
                }
                Step::Pass(p) => p,
            };
            let desc = p.pass.desc();
            let at = |what: String| format!("step {} ({}): {what}", n + 1, desc.name);
            let tubes = matches!(desc.program, Program::Tubes { .. });
            // The tube and slice passes' sampled binding is each level's or
            // slice's texture, not a target.
            let own_texture = tubes || matches!(desc.program, Program::Slices { .. });
            let sampled: &[(&str, &str)] = if own_texture { &[] } else { desc.interface.sampled };
            if let Some((name, _)) = p.inputs.iter().find(|(n, _)| !sampled.iter().any(|(b, _)| b == n)) {
                return Err(at(format!(
                    "binds {name}, which is no sampled binding of the {} interface",
                    desc.interface.name
                )));
            }
            for (binding, _) in sampled {
                match p.inputs.iter().filter(|(n, _)| n == binding).count() {
                    1 => {}
                    0 => return Err(at(format!("leaves its sampled binding {binding} unbound"))),
                    _ => return Err(at(format!("binds {binding} more than once"))),
                }
            }
            if let Some((_, t)) = p.inputs.iter().find(|(_, t)| !written.contains(t)) {
                return Err(at(format!("reads {}, which nothing wrote before", t.name())));
            }
            let compute = matches!(desc.program, Program::Compute { .. });
            let slots = if compute { desc.interface.storage.len() } else { desc.attachments.len() };
            if p.outputs.len() != slots {
                return Err(at(format!("{} outputs for {slots} slots", p.outputs.len())));
            }
            for (i, o) in p.outputs.iter().enumerate() {
                if o.load == Load::Keep && !written.contains(&o.target) {
                    return Err(at(format!("keeps {}, which nothing wrote before", o.target.name())));
                }
                if !compute && desc.attachments[i].resolve(formats) != o.target.format(formats) {
                    return Err(at(format!("{} has the wrong format for attachment {i}", o.target.name())));
                }
                let need = if compute {
                    vk::ImageUsageFlags::STORAGE
                } else if o.target.is_depth() {
                    vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                } else {
                    vk::ImageUsageFlags::COLOR_ATTACHMENT
                };
                let storage = if o.target.computed() { vk::ImageUsageFlags::STORAGE } else { Default::default() };
                if !(o.target.usage() | storage).contains(need) {
                    return Err(at(format!("{} cannot be used as {need:?}", o.target.name())));
                }
            }
            if let Some((_, t)) = p.inputs.iter().find(|(_, t)| !t.usage().contains(vk::ImageUsageFlags::SAMPLED)) {
                return Err(at(format!("{} cannot be sampled", t.name())));
            }
            if desc.interface.push.map(|b| b.rust_name) != Some(p.push.block()) {
                return Err(at(format!("pushes {}, the interface takes another block", p.push.block())));
            }
            if tubes == p.levels.is_empty() {
                return Err(at("levels are drawn by the tube passes, and only by them".into()));
            }
            written.extend(p.outputs.iter().map(|o| o.target));
        }
        Ok(())
    }
}

/// See-through slices after the last sweep: the nearest slice's colour
/// and depth into the slice layer, then mixed by `opacity` over the final
/// image where nothing the sweeps drew is in front (their depth: the
/// compute sweeps' own with `compute`).
fn slices_over(opacity: f32, compute: bool) -> [Step; 2] {
    let layer = Step::Pass(PassStep {
        pass: PassId::SliceLayer,
        levels: vec![],
        inputs: vec![],
        outputs: vec![
            Output { target: Target::SliceLayer, load: Load::Clear(CLEAR_SLICE_LAYER) },
            Output { target: Target::SliceDepth, load: Load::Clear([1.0; 4]) },
        ],
        push: Push::Slices,
        timestamp: Some("slices/layer".into()),
    });
    let depth = if compute { Target::ComputeDepth } else { Target::ColorDepth };
    let over = Step::Pass(PassStep {
        pass: PassId::SlicesOver,
        levels: vec![],
        inputs: vec![("sliceLayer", Target::SliceLayer), ("fiberDepth", depth)],
        outputs: vec![Output { target: Target::Color, load: Load::Keep }],
        push: Push::SliceOver(SliceOverParams { opacity }),
        timestamp: Some("slices/over".into()),
    });
    [layer, over]
}

/// Pass 1 for `levels`, G-buffer 0 into `gbuffer0`, timed as
/// `<prefix>/geometry`, with tubes of `tubes`; with `slices`, after the
/// slice pass into the same targets (`<prefix>/slices`).
fn geometry(
    levels: Vec<usize>,
    gbuffer0: Target,
    prefix: &str,
    slices: bool,
    direction_colors: bool,
    tubes: Tubes,
) -> Vec<Step> {
    let outputs = |load: [Load; 3]| {
        vec![
            Output { target: gbuffer0, load: load[0] },
            Output { target: Target::GBuffer1, load: load[1] },
            Output { target: Target::GBufferDepth, load: load[2] },
        ]
    };
    let cleared = [Load::Clear(CLEAR_GBUFFER0), Load::Clear(CLEAR_GBUFFER1), Load::Clear([1.0; 4])];
    let mut steps = Vec::new();
    if slices {
        steps.push(Step::Pass(PassStep {
            pass: PassId::Slices,
            levels: vec![],
            inputs: vec![],
            outputs: outputs(cleared),
            push: Push::Slices,
            timestamp: Some(format!("{prefix}/slices")),
        }));
    }
    steps.push(Step::Pass(PassStep {
        pass: match tubes {
            Tubes::Sided => PassId::Geometry,
            Tubes::Round => PassId::GeometryRound,
        },
        levels,
        inputs: vec![],
        outputs: outputs(if slices { [Load::Keep; 3] } else { cleared }),
        push: Push::Levels { direction_colors },
        timestamp: Some(format!("{prefix}/geometry")),
    }));
    steps
}

/// Pass 2 reading the G-buffers and SSAO's `occluders`.
fn neighbourhood_step(pass: PassId, occluders: Target, push: Push, timestamp: String) -> Step {
    Step::Pass(PassStep {
        pass,
        levels: vec![],
        inputs: vec![("depthTex", Target::GBuffer0), ("directionTex", Target::GBuffer1), ("occluderTex", occluders)],
        outputs: vec![Output { target: Target::Neighbourhood, load: Load::Discard }],
        push,
        timestamp: Some(timestamp),
    })
}

/// With fiber runs (the pencil style's), the fiber runs pass, reading what
/// pass 3 reads but its output.
fn runs_step(pass: PassId, settings: &Settings, extent: vk::Extent2D, zoom: f32, timestamp: String) -> Option<Step> {
    settings.rules.read_runs().then(|| {
        Step::Pass(PassStep {
            pass,
            levels: vec![],
            inputs: vec![
                ("colorTex", Target::GBuffer0),
                ("directionTex", Target::Neighbourhood),
                ("levelTex", Target::GBuffer1),
            ],
            outputs: vec![Output { target: Target::Runs, load: Load::Discard }],
            push: Push::Runs(sweep::common(settings, extent, zoom)),
            timestamp: Some(timestamp),
        })
    })
}

/// Pass 3 into the final image; the fragment pass clears it to
/// `background` first when `first`, the compute pass finds it cleared. It
/// reads the fiber runs pass's output where `runs`; elsewhere its shaders
/// never read that binding, which takes pass 2's output instead.
fn sweep_step(pass: PassId, background: [f32; 4], first: bool, runs: bool, push: Push, timestamp: String) -> Step {
    let outputs = if matches!(pass.desc().program, Program::Compute { .. }) {
        vec![
            Output { target: Target::Color, load: Load::Keep },
            Output { target: Target::ComputeDepth, load: Load::Keep },
        ]
    } else {
        let (color, depth) =
            if first { (Load::Clear(background), Load::Clear([1.0; 4])) } else { (Load::Keep, Load::Keep) };
        vec![Output { target: Target::Color, load: color }, Output { target: Target::ColorDepth, load: depth }]
    };
    Step::Pass(PassStep {
        pass,
        levels: vec![],
        inputs: vec![
            ("colorTex", Target::GBuffer0),
            ("directionTex", Target::Neighbourhood),
            ("levelTex", Target::GBuffer1),
            ("runTex", if runs { Target::Runs } else { Target::Neighbourhood }),
        ],
        outputs,
        push,
        timestamp: Some(timestamp),
    })
}

impl PassStep {
    /// The targets at the pass's sampled bindings, in binding order (each
    /// bound once: `Plan::check`).
    pub fn sampled(&self) -> Vec<Target> {
        self.sampled_named().into_iter().map(|(_, t)| t).collect()
    }

    fn sampled_named(&self) -> Vec<(&'static str, Target)> {
        let bindings = self.pass.desc().interface.sampled;
        bindings.iter().filter_map(|(b, _)| self.inputs.iter().find(|(n, _)| n == b).copied()).collect()
    }
}

impl Output {
    fn describe(&self) -> String {
        let depth = self.target.is_depth() || self.target == Target::ComputeDepth;
        let load = match self.load {
            Load::Clear(v) if depth => format!("cleared to {}", v[0]),
            Load::Clear([r, g, b, a]) => format!("cleared to ({r}, {g}, {b}, {a})"),
            Load::Keep => "kept".into(),
            Load::Discard => "overwritten".into(),
        };
        format!("{} ({load})", self.target.name())
    }
}

impl fmt::Display for Plan {
    /// One line a step: what it reads and writes and the span it ends.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, step) in self.steps.iter().enumerate() {
            match step {
                Step::Clear { target, value, timestamp } => {
                    let [r, g, b, a] = value;
                    write!(f, "{:>2}. clear {} to ({r}, {g}, {b}, {a})", n + 1, target.name())?;
                    match timestamp {
                        Some(t) => writeln!(f, "; timed as {t}")?,
                        None => writeln!(f)?,
                    }
                }
                Step::Pass(p) => {
                    let desc = p.pass.desc();
                    let mut reads: Vec<String> = Vec::new();
                    if !p.levels.is_empty() {
                        let levels: Vec<String> = p.levels.iter().map(|l| (l + 1).to_string()).collect();
                        let s = if levels.len() > 1 { "s" } else { "" };
                        let round = matches!(desc.program, Program::Tubes { kind: Tubes::Round, .. });
                        let tubes = if round { "round tubes" } else { "tubes" };
                        reads.push(format!("the {tubes} of level{s} {}", levels.join(", ")));
                    }
                    if matches!(desc.program, Program::Slices { .. }) {
                        reads.push("each slice's image".into());
                    }
                    for (name, t) in p.sampled_named() {
                        reads.push(format!("{name} = {}", t.name()));
                    }
                    let writes: Vec<String> = p.outputs.iter().map(Output::describe).collect();
                    write!(f, "{:>2}. {}: reads {}; writes {}", n + 1, desc.name, reads.join(", "), writes.join(", "))?;
                    match &p.timestamp {
                        Some(t) => writeln!(f, "; timed as {t}")?,
                        None => writeln!(f)?,
                    }
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests;
