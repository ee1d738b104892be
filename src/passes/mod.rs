//! The passes as data. Each file declares its passes (`PassDesc`): which
//! shaders, which interface (descriptor bindings and push constants, from
//! src/shaders/interface.rs) and which attachments. `Passes::new` derives
//! every Vulkan object from these declarations: one set layout and
//! pipeline layout per interface, one pipeline per pass (two for the sweep
//! passes: without and with the pencil style's rules), and render passes
//! per combination of load operations (made when first asked for). A frame
//! (src/frame/plan.rs) says which targets feed each pass.
//!
//! To add a pass: write its shaders (including their interface's
//! `<name>.glsl`), declare the interface in src/shaders/interface.rs if it
//! is a new one, add a `PassDesc` and a `PassId`, and let a plan use it.

pub mod floor;
pub mod geometry;
pub mod neighbourhood;
pub mod runs;
pub mod slices;
pub mod sweep;

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{Gpu, Owned};
use crate::settings::Tubes;
use crate::shaders::interface::{
    self, BindingKind, FusedSweepParams, Interface, NeighbourhoodParams, SliceOverParams, SweepCommon, SweepParams,
};
use crate::shaders::{reflect, Shaders};

/// The neighbourhood pass's output (Table 5.2) and the random textures.
pub const FLOAT4_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const FINAL_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// The shaders a pass runs and how.
#[derive(Clone, Copy, Debug)]
pub enum Program {
    /// The levels' tubes of `kind`, pulled from their points by the vertex
    /// shader (shaders-glsl/tube.glsl), with depth test and writes; a sided
    /// tube's back faces culled (a round tube's quad has none).
    Tubes { vertex: &'static str, fragment: &'static str, kind: Tubes },
    /// Each slice as a rectangle of 6 vertices (gl_VertexIndex) with its
    /// texture, both faces drawn, with depth test and writes.
    Slices { vertex: &'static str, fragment: &'static str },
    /// One triangle over the viewport (fullscreen.vert); with `depth`, the
    /// fragment shader writes depth, tested LESS.
    FullScreen { fragment: &'static str, depth: bool },
    /// One invocation per pixel in 16x16 workgroups (8x8 where the device takes no more).
    Compute { shader: &'static str },
}

impl Program {
    pub fn shaders(&self) -> Vec<&'static str> {
        match *self {
            Program::Tubes { vertex, fragment, .. } | Program::Slices { vertex, fragment } => vec![vertex, fragment],
            Program::FullScreen { fragment, .. } => vec!["fullscreen.vert", fragment],
            Program::Compute { shader } => vec![shader],
        }
    }
}

/// An attachment's format: the G-buffers' (chosen per renderer) or a fixed one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    GBuffer,
    /// The depth targets': `DEPTH_FORMAT`, or D16_UNORM where a device's
    /// D32_SFLOAT cannot be a sampled depth attachment (src/gpu/limits.rs).
    Depth,
    Fixed(vk::Format),
}

/// The formats a renderer chose: its G-buffers' and the device's depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Formats {
    pub gbuffer: vk::Format,
    pub depth: vk::Format,
}

impl Format {
    pub fn resolve(self, formats: Formats) -> vk::Format {
        match self {
            Format::GBuffer => formats.gbuffer,
            Format::Depth => formats.depth,
            Format::Fixed(f) => f,
        }
    }
}

/// One pass, declared once.
#[derive(Clone, Copy, Debug)]
pub struct PassDesc {
    pub name: &'static str,
    pub interface: &'static Interface,
    pub program: Program,
    /// Colour attachments, then the depth attachment; none for compute.
    pub attachments: &'static [Format],
    /// Whether its shaders hold the pencil style's rules behind
    /// specialisation constant 0 (shaders-glsl/sweep_pencil.glsl): the
    /// pass has a pipeline without them and one with them.
    pub pencil_rules: bool,
    /// Its shaders' fused-mode variant (specialisation constant
    /// `interface::FUSED`): one G-buffer holds every level.
    pub fused: bool,
}

/// Every pass of the program.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PassId {
    Geometry,
    GeometryRound,
    Slices,
    SliceLayer,
    SlicesOver,
    Floor,
    Neighbourhood,
    NeighbourhoodFused,
    NeighbourhoodCompute,
    NeighbourhoodFusedCompute,
    Runs,
    RunsFused,
    Sweep,
    SweepFused,
    SweepCompute,
    SweepFusedCompute,
}

impl PassId {
    pub const ALL: [PassId; 16] = [
        PassId::Geometry,
        PassId::GeometryRound,
        PassId::Slices,
        PassId::SliceLayer,
        PassId::SlicesOver,
        PassId::Floor,
        PassId::Neighbourhood,
        PassId::NeighbourhoodFused,
        PassId::NeighbourhoodCompute,
        PassId::NeighbourhoodFusedCompute,
        PassId::Runs,
        PassId::RunsFused,
        PassId::Sweep,
        PassId::SweepFused,
        PassId::SweepCompute,
        PassId::SweepFusedCompute,
    ];

    /// Whether occlusion culling may leave spans out of its draws (the
    /// geometry pass's, src/frame/occlusion.rs; the floor draws every one).
    pub fn culled(self) -> bool {
        matches!(self, PassId::Geometry | PassId::GeometryRound)
    }

    pub fn desc(self) -> &'static PassDesc {
        match self {
            PassId::Geometry => &geometry::GEOMETRY,
            PassId::GeometryRound => &geometry::GEOMETRY_ROUND,
            PassId::Slices => &slices::SLICE_PASS,
            PassId::SliceLayer => &slices::SLICE_LAYER,
            PassId::SlicesOver => &slices::SLICES_OVER_PASS,
            PassId::Floor => &floor::FLOOR,
            PassId::Neighbourhood => &neighbourhood::NEIGHBOURHOOD,
            PassId::NeighbourhoodFused => &neighbourhood::NEIGHBOURHOOD_FUSED,
            PassId::NeighbourhoodCompute => &neighbourhood::NEIGHBOURHOOD_COMPUTE,
            PassId::NeighbourhoodFusedCompute => &neighbourhood::NEIGHBOURHOOD_FUSED_COMPUTE,
            PassId::Runs => &runs::RUNS,
            PassId::RunsFused => &runs::RUNS_FUSED,
            PassId::Sweep => &sweep::SWEEP,
            PassId::SweepFused => &sweep::SWEEP_FUSED,
            PassId::SweepCompute => &sweep::SWEEP_COMPUTE,
            PassId::SweepFusedCompute => &sweep::SWEEP_FUSED_COMPUTE,
        }
    }
}

/// A pass's push constants, typed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Push {
    /// The tube passes push each level's index with its draw, and whether
    /// G-buffer 0 keeps the fibers' directions (`LevelParams`).
    Levels {
        direction_colors: bool,
    },
    /// The slice pass pushes each slice's rectangle with its draw.
    Slices,
    /// The see-through slices' opacity.
    SliceOver(SliceOverParams),
    Neighbourhood(NeighbourhoodParams),
    Runs(SweepCommon),
    Sweep(SweepParams),
    FusedSweep(FusedSweepParams),
}

impl Push {
    /// The Rust struct pushed, as the interfaces name their blocks.
    pub fn block(&self) -> &'static str {
        use interface::Block;
        match self {
            Push::Levels { .. } => interface::LevelParams::RUST_NAME,
            Push::Slices => interface::SliceParams::RUST_NAME,
            Push::SliceOver(_) => SliceOverParams::RUST_NAME,
            Push::Neighbourhood(_) => NeighbourhoodParams::RUST_NAME,
            Push::Runs(_) => SweepCommon::RUST_NAME,
            Push::Sweep(_) => SweepParams::RUST_NAME,
            Push::FusedSweep(_) => FusedSweepParams::RUST_NAME,
        }
    }

    /// Whether the push constants turn on any of the pencil style's rules
    /// of pass 3.
    pub fn pencil_rules(&self) -> bool {
        let rules = |c: &interface::SweepCommon| c.rules != 0;
        match self {
            Push::Sweep(p) => rules(&p.common),
            Push::FusedSweep(p) => rules(&p.common),
            _ => false,
        }
    }

    pub fn bytes(&self) -> &[u8] {
        match self {
            Push::Levels { .. } | Push::Slices => &[],
            Push::SliceOver(p) => bytemuck::bytes_of(p),
            Push::Neighbourhood(p) => bytemuck::bytes_of(p),
            Push::Runs(p) => bytemuck::bytes_of(p),
            Push::Sweep(p) => bytemuck::bytes_of(p),
            Push::FusedSweep(p) => bytemuck::bytes_of(p),
        }
    }
}

pub fn descriptor_type(kind: BindingKind) -> vk::DescriptorType {
    match kind {
        BindingKind::Uniform => vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
        BindingKind::Sampled => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        BindingKind::Storage { .. } => vk::DescriptorType::STORAGE_IMAGE,
        BindingKind::Buffer => vk::DescriptorType::STORAGE_BUFFER,
    }
}

/// The layouts an interface's shaders share.
pub struct Layout {
    pub pipeline: Owned<vk::PipelineLayout>,
    pub set: Owned<vk::DescriptorSetLayout>,
    /// The descriptor type at each binding.
    pub types: Vec<vk::DescriptorType>,
    pub push_stages: vk::ShaderStageFlags,
}

impl Layout {
    pub fn new(gpu: &Arc<Gpu>, interface: &Interface, compute: bool) -> Result<Layout> {
        let types: Vec<_> = interface.bindings().into_iter().map(|(_, _, kind)| descriptor_type(kind)).collect();
        let set = pipeline::set_layout(gpu, interface.name, &types)?;
        let push_stages = if compute {
            vk::ShaderStageFlags::COMPUTE
        } else {
            vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT
        };
        let push_bytes = interface.push.map_or(0, |b| b.size as u32);
        let pipeline = pipeline::pipeline_layout(gpu, interface.name, *set, push_bytes, push_stages)?;
        Ok(Layout { pipeline, set, types, push_stages })
    }
}

/// A pass's pipelines and the render passes it records with.
pub struct Pass {
    pub desc: &'static PassDesc,
    /// By whether they have the pencil style's rules (`PassDesc::pencil_rules`)
    /// and pass 2's kernelSize specialised (0: not).
    pipelines: BTreeMap<(bool, u32), Owned<vk::Pipeline>>,
    /// By the attachments' load operations; all compatible with the pipeline.
    render_passes: BTreeMap<Vec<vk::AttachmentLoadOp>, Owned<vk::RenderPass>>,
    /// The attachments' formats.
    pub formats: Vec<vk::Format>,
}

/// Every pass and every interface's layouts, for one G-buffer format.
pub struct Passes {
    gpu: Arc<Gpu>,
    passes: BTreeMap<PassId, Pass>,
    layouts: BTreeMap<&'static str, Layout>,
}

impl Passes {
    /// Checks every shader against its pass's interface, then makes the
    /// layouts and pipelines.
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders, formats: Formats) -> Result<Self> {
        let mut problems = Vec::new();
        for id in PassId::ALL {
            let desc = id.desc();
            for shader in desc.program.shaders() {
                if let Err(e) = reflect::check(shader, shaders.get(shader), desc.interface) {
                    problems.push(e);
                }
            }
        }
        if !problems.is_empty() {
            return Err(Error::Shader(format!("the shaders disagree with their interfaces:\n{}", problems.join("\n"))));
        }
        let mut passes = Passes { gpu: gpu.clone(), passes: BTreeMap::new(), layouts: BTreeMap::new() };
        for id in PassId::ALL {
            let desc = id.desc();
            let compute = matches!(desc.program, Program::Compute { .. });
            if !passes.layouts.contains_key(desc.interface.name) {
                passes.layouts.insert(desc.interface.name, Layout::new(gpu, desc.interface, compute)?);
            }
            let pass = passes.make(desc, shaders, formats)?;
            passes.passes.insert(id, pass);
        }
        Ok(passes)
    }

    fn make(&self, desc: &'static PassDesc, shaders: &Shaders, formats: Formats) -> Result<Pass> {
        let gpu = &self.gpu;
        let layout = *self.layouts[desc.interface.name].pipeline;
        let formats: Vec<_> = desc.attachments.iter().map(|f| f.resolve(formats)).collect();
        let module = |name| pipeline::shader_module(gpu, name, shaders.get(name));
        let mut render_passes = BTreeMap::new();
        let rules: &[bool] = if desc.pencil_rules { &[false, true] } else { &[false] };
        let specialised =
            desc.interface.constants.iter().any(|(_, c)| matches!(c, interface::Constant::Specialised { .. }));
        // Pass 2's kernelSize as a constant, so that a compiler can unroll its loops (0: the push constant's).
        let kernels: &[u32] = if specialised && gpu.specialise_kernel { &[2, 3] } else { &[0] };
        let mut pipelines = BTreeMap::new();
        for (rules, kernel) in rules.iter().flat_map(|&r| kernels.iter().map(move |&k| (r, k))) {
            let side = gpu.workgroup_side;
            let constants = interface::specialisation_data(&[
                (interface::PENCIL_RULES, rules as u32),
                (interface::WORKGROUP_X, side),
                (interface::WORKGROUP_Y, side),
                (interface::TILE, side),
                (interface::SPECIALISE_KERNEL, (kernel > 0) as u32),
                (interface::SPECIALISED_KERNEL, kernel),
                (interface::FUSED, desc.fused as u32),
            ]);
            let mut name = if rules { format!("{} (pencil)", desc.name) } else { desc.name.to_string() };
            if kernel > 0 {
                name += &format!(" ({0}x{0})", 2 * kernel + 1);
            }
            pipelines.insert(
                (rules, kernel),
                match desc.program {
                    Program::Compute { shader } => {
                        pipeline::compute_pipeline(gpu, &name, &module(shader)?, layout, &constants)?
                    }
                    program => {
                        let loads = vec![vk::AttachmentLoadOp::CLEAR; formats.len()];
                        if !render_passes.contains_key(&loads) {
                            let attachments: Vec<_> =
                                formats.iter().map(|&f| (f, vk::AttachmentLoadOp::CLEAR)).collect();
                            let rp = pipeline::render_pass(gpu, &format!("{} render pass", desc.name), &attachments)?;
                            render_passes.insert(loads.clone(), rp);
                        }
                        let (vertex, fragment, depth, cull_back) = match program {
                            Program::Tubes { vertex, fragment, kind } => (vertex, fragment, true, kind == Tubes::Sided),
                            Program::Slices { vertex, fragment } => (vertex, fragment, true, false),
                            Program::FullScreen { fragment, depth } => ("fullscreen.vert", fragment, depth, false),
                            Program::Compute { .. } => unreachable!("handled above"),
                        };
                        let color_targets =
                            formats.iter().filter(|&&f| !crate::gpu::memory::is_depth(f)).count() as u32;
                        pipeline::graphics_pipeline(
                            gpu,
                            &GraphicsDesc {
                                name: &name,
                                vertex: &module(vertex)?,
                                fragment: &module(fragment)?,
                                layout,
                                render_pass: *render_passes[&loads],
                                color_targets,
                                depth,
                                cull_back,
                                constants: &constants,
                            },
                        )?
                    }
                },
            );
        }
        Ok(Pass { desc, pipelines, render_passes, formats })
    }

    /// The pass's pipeline for `push`: with the pencil style's rules where
    /// its push constants turn any of them on, and its kernel size
    /// specialised where the pass has such pipelines.
    pub fn pipeline(&self, id: PassId, push: &Push) -> vk::Pipeline {
        let pass = &self.passes[&id];
        let rules = push.pencil_rules();
        assert!(!rules || pass.desc.pencil_rules, "{} has no pencil style's rules", pass.desc.name);
        let kernel = match push {
            Push::Neighbourhood(p) => p.kernel_size as u32,
            _ => 0,
        };
        let pipeline = pass.pipelines.get(&(rules, kernel)).or_else(|| pass.pipelines.get(&(rules, 0)));
        **pipeline.unwrap_or_else(|| panic!("{} has no pipeline for kernel size {kernel}", pass.desc.name))
    }

    pub fn layout(&self, interface: &Interface) -> &Layout {
        &self.layouts[interface.name]
    }

    /// The pass's render pass that loads its attachments with `loads`.
    pub fn render_pass(&mut self, id: PassId, loads: &[vk::AttachmentLoadOp]) -> Result<vk::RenderPass> {
        let pass = self.passes.get_mut(&id).expect("every pass is made");
        if let Some(rp) = pass.render_passes.get(loads) {
            return Ok(**rp);
        }
        let attachments: Vec<_> = pass.formats.iter().copied().zip(loads.iter().copied()).collect();
        let name = format!("{} render pass {loads:?}", pass.desc.name);
        let rp = pipeline::render_pass(&self.gpu, &name, &attachments)?;
        let handle = *rp;
        pass.render_passes.insert(loads.to_vec(), rp);
        Ok(handle)
    }
}
