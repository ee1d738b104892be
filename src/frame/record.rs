//! Records a plan into a command buffer. Before each step it places the
//! barriers the step needs, from what the steps before did to each target
//! (layout, stages, accesses); the frame's first use of a target waits for
//! everything submitted before, which covers the other frame in flight.
//! Render passes start and end their attachments in attachment layouts, so
//! every layout change and dependency is here.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use super::plan::{Load, Output, PassStep, Plan, Step};
use super::targets::Target;
use super::GpuLevel;
use crate::error::Result;
use crate::gpu::memory::subresource;
use crate::gpu::{Gpu, Statistics, Timestamps};
use crate::passes::{Passes, Program, Push};
use crate::shaders::interface::LevelParams;

/// The most triangles a tube pass draws in one render pass on a CPU
/// device (about 100 MB of lavapipe's binned triangles; see `draw_tubes`).
const CPU_PASS_TRIANGLES: u64 = 1 << 19;

/// How a target was last used, or is about to be.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Use {
    layout: vk::ImageLayout,
    stages: vk::PipelineStageFlags,
    access: vk::AccessFlags,
}

const WRITES: vk::AccessFlags = vk::AccessFlags::from_raw(
    vk::AccessFlags::SHADER_WRITE.as_raw()
        | vk::AccessFlags::COLOR_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags::TRANSFER_WRITE.as_raw()
        | vk::AccessFlags::MEMORY_WRITE.as_raw(),
);

/// Whatever the frames submitted before did.
const BEFORE_THE_FRAME: Use = Use {
    layout: vk::ImageLayout::UNDEFINED,
    stages: vk::PipelineStageFlags::ALL_COMMANDS,
    access: vk::AccessFlags::MEMORY_WRITE,
};

impl Use {
    fn sampled(stages: vk::PipelineStageFlags) -> Use {
        Use { layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL, stages, access: vk::AccessFlags::SHADER_READ }
    }

    fn storage() -> Use {
        Use {
            layout: vk::ImageLayout::GENERAL,
            stages: vk::PipelineStageFlags::COMPUTE_SHADER,
            access: vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE,
        }
    }

    fn attachment(depth: bool) -> Use {
        use vk::{AccessFlags as A, PipelineStageFlags as P};
        if depth {
            Use {
                layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                stages: P::EARLY_FRAGMENT_TESTS | P::LATE_FRAGMENT_TESTS,
                access: A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
            }
        } else {
            Use {
                layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                stages: P::COLOR_ATTACHMENT_OUTPUT,
                access: A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE,
            }
        }
    }

    fn transfer_write() -> Use {
        Use {
            layout: vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            stages: vk::PipelineStageFlags::TRANSFER,
            access: vk::AccessFlags::TRANSFER_WRITE,
        }
    }
}

/// What a plan's steps bind besides the targets.
pub(super) struct Bindings<'a> {
    pub levels: &'a [Option<GpuLevel>],
    pub slices: &'a [super::GpuSlice],
    pub tubes: &'a super::tubes::GpuTubes,
    /// Where the geometry pass is culled, bound to the scene and targets.
    pub occlusion: Option<&'a super::occlusion::Occlusion>,
    /// The frame's camera's, for the occlusion slabs' bounds.
    pub model_view: glam::Mat4,
    pub camera_offset: u32,
    /// For the targets the passes sample.
    pub sampler: vk::Sampler,
}

pub(super) struct Recorder<'a> {
    gpu: &'a Arc<Gpu>,
    cmd: vk::CommandBuffer,
    passes: &'a mut Passes,
    targets: &'a mut super::targets::Targets,
    uses: BTreeMap<Target, Use>,
    /// The pipeline barriers recorded so far.
    barriers: usize,
}

impl<'a> Recorder<'a> {
    pub fn new(
        gpu: &'a Arc<Gpu>,
        cmd: vk::CommandBuffer,
        passes: &'a mut Passes,
        targets: &'a mut super::targets::Targets,
    ) -> Self {
        Recorder { gpu, cmd, passes, targets, uses: BTreeMap::new(), barriers: 0 }
    }

    /// Records every step of `plan`, each in a label for capture tools,
    /// marking its timestamps and, with `counters`, counting each pass; and
    /// leaves the final image in COLOR_ATTACHMENT_OPTIMAL. The targets
    /// remember the layout each image ends in. The pipeline barriers it
    /// recorded.
    pub fn run(
        mut self,
        plan: &Plan,
        bindings: &Bindings,
        (timestamps, isolate): (&mut Timestamps, bool),
        mut counters: Option<&mut Statistics>,
    ) -> Result<usize> {
        let written = plan.steps.iter().filter_map(|step| match step {
            Step::Pass(p) if matches!(p.pass.desc().program, Program::Compute { .. }) => Some(p.outputs.iter()),
            _ => None,
        });
        self.targets.writes_storage(written.flatten().map(|o| o.target));
        for step in &plan.steps {
            match step {
                Step::Clear { target, value, timestamp } => {
                    self.gpu.begin_label(self.cmd, &format!("clear {}", target.name()));
                    // A span has its counts (none, for a clear), so that they stay in step.
                    let counted = counters.as_deref().filter(|_| timestamp.is_some());
                    if let Some(c) = counted {
                        c.start(self.cmd);
                    }
                    self.clear(*target, *value)?;
                    if let Some(c) = counters.as_deref_mut().filter(|_| timestamp.is_some()) {
                        c.stop(self.cmd);
                    }
                    if let Some(name) = timestamp {
                        self.mark(timestamps, name, isolate);
                    }
                    self.gpu.end_label(self.cmd);
                }
                Step::Pass(p) => {
                    self.gpu.begin_label(self.cmd, p.timestamp.as_deref().unwrap_or(p.pass.desc().name));
                    if let Some(c) = counters.as_deref() {
                        c.start(self.cmd);
                    }
                    self.pass(p, bindings)?;
                    if let Some(c) = counters.as_deref_mut() {
                        c.stop(self.cmd);
                    }
                    if let Some(name) = &p.timestamp {
                        self.mark(timestamps, name, isolate);
                    }
                    self.gpu.end_label(self.cmd);
                }
            }
        }
        self.transition(&[(Target::Color, Use::attachment(false), false)])?;
        self.targets.layouts = self.uses.iter().map(|(t, u)| (*t, u.layout)).collect();
        Ok(self.barriers)
    }

    /// Ends the span `name`; with `isolate`, once everything recorded
    /// before has finished (`full_barrier`), so that the span holds all of
    /// its work on every device.
    fn mark(&mut self, timestamps: &mut Timestamps, name: &str, isolate: bool) {
        if isolate {
            full_barrier(self.gpu, self.cmd);
            self.barriers += 1;
        }
        timestamps.mark(self.cmd, name);
    }

    /// Brings each target to its use, with one barrier for all that need
    /// one; `discard`: the old contents do not matter.
    fn transition(&mut self, wanted: &[(Target, Use, bool)]) -> Result<()> {
        let (mut src, mut dst) = (vk::PipelineStageFlags::empty(), vk::PipelineStageFlags::empty());
        let mut barriers = Vec::new();
        for &(target, want, discard) in wanted {
            let was = self.uses.get(&target).copied().unwrap_or(BEFORE_THE_FRAME);
            let hazard = was.layout != want.layout || was.access.intersects(WRITES) || want.access.intersects(WRITES);
            if !hazard {
                // Read after read: later writers must also wait for this reader. A reader at a
                // stage the last barrier did not reach waits for the readers it did reach, and so
                // for their barrier, which made the last write available (no write to flush).
                let new_stages = want.stages & !was.stages;
                if !new_stages.is_empty() {
                    (src, dst) = (src | was.stages, dst | new_stages);
                    let image = self.targets.image(target)?;
                    barriers.push(
                        vk::ImageMemoryBarrier::default()
                            .dst_access_mask(want.access)
                            .old_layout(was.layout)
                            .new_layout(was.layout)
                            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                            .image(*image.image)
                            .subresource_range(subresource(image.format)),
                    );
                }
                let merged = Use { stages: was.stages | want.stages, access: was.access | want.access, ..was };
                self.uses.insert(target, merged);
                continue;
            }
            let image = self.targets.image(target)?;
            barriers.push(
                vk::ImageMemoryBarrier::default()
                    .src_access_mask(was.access & WRITES)
                    .dst_access_mask(want.access)
                    .old_layout(if discard { vk::ImageLayout::UNDEFINED } else { was.layout })
                    .new_layout(want.layout)
                    .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
                    .image(*image.image)
                    .subresource_range(subresource(image.format)),
            );
            src |= was.stages;
            dst |= want.stages;
            self.uses.insert(target, want);
        }
        if !barriers.is_empty() {
            let d = &self.gpu.device;
            // SAFETY: `cmd` is recording outside a render pass; the images live as long as the targets,
            // which the renderer keeps until the frame's fence.
            unsafe { d.cmd_pipeline_barrier(self.cmd, src, dst, vk::DependencyFlags::empty(), &[], &[], &barriers) };
            self.barriers += 1;
        }
        Ok(())
    }

    fn clear(&mut self, target: Target, value: [f32; 4]) -> Result<()> {
        self.transition(&[(target, Use::transfer_write(), true)])?;
        let image = self.targets.image(target)?;
        let clear = vk::ClearColorValue { float32: value };
        let range = [subresource(image.format)];
        let layout = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        // SAFETY: `cmd` is recording outside a render pass; the image is in TRANSFER_DST_OPTIMAL.
        unsafe { self.gpu.device.cmd_clear_color_image(self.cmd, *image.image, layout, &clear, &range) };
        Ok(())
    }

    fn pass(&mut self, step: &PassStep, bindings: &Bindings) -> Result<()> {
        let program = step.pass.desc().program;
        let compute = matches!(program, Program::Compute { .. });
        let read_stage =
            if compute { vk::PipelineStageFlags::COMPUTE_SHADER } else { vk::PipelineStageFlags::FRAGMENT_SHADER };
        let mut wanted: Vec<(Target, Use, bool)> =
            step.sampled().into_iter().map(|t| (t, Use::sampled(read_stage), false)).collect();
        for o in &step.outputs {
            let using = if compute { Use::storage() } else { Use::attachment(o.target.is_depth()) };
            wanted.push((o.target, using, o.load != Load::Keep));
        }
        self.transition(&wanted)?;
        match program {
            Program::Tubes { .. } => self.draw_tubes(step, bindings),
            Program::Slices { .. } => self.draw_slices(step, bindings),
            Program::FullScreen { .. } => self.draw_full_screen(step, bindings.sampler),
            Program::Compute { .. } => self.dispatch(step, bindings.sampler),
        }
    }

    /// The pass's pipeline, its layout and the stages its push constants reach.
    fn pipeline(&self, step: &PassStep) -> (vk::Pipeline, vk::PipelineLayout, vk::ShaderStageFlags) {
        let layout = self.passes.layout(step.pass.desc().interface);
        (self.passes.pipeline(step.pass, &step.push), *layout.pipeline, layout.push_stages)
    }

    /// The set binding the step's inputs, then its storage images.
    fn set(&mut self, step: &PassStep, storage: &[Target], sampler: vk::Sampler) -> Result<vk::DescriptorSet> {
        let interface = step.pass.desc().interface;
        let layout = self.passes.layout(interface);
        let (set_layout, types) = (*layout.set, layout.types.clone());
        self.targets.set(interface.name, set_layout, &types, &step.sampled(), storage, sampler)
    }

    /// Each level's tubes, batch by batch, with the level's set for the
    /// batch and its index pushed; culled, in depth slabs with the culling
    /// of each before its draws (src/frame/occlusion.rs). On a CPU device
    /// the render pass ends and begins again (keeping its attachments)
    /// every `CPU_PASS_TRIANGLES` triangles: lavapipe bins a render pass's
    /// triangles in host memory and lets them pile up while its rasteriser
    /// threads fall behind.
    fn draw_tubes(&mut self, step: &PassStep, bindings: &Bindings) -> Result<()> {
        let (pipeline, layout, stages) = self.pipeline(step);
        let Program::Tubes { kind, .. } = step.pass.desc().program else { unreachable!("a tube pass") };
        let occlusion = bindings.occlusion.filter(|_| step.pass.culled());
        let slabs = if occlusion.is_some() { super::occlusion::SLABS } else { 1 };
        let bounds = match occlusion {
            Some(_) => super::occlusion::Occlusion::slab_bounds(bindings.tubes, &step.levels, bindings.model_view),
            None => Default::default(),
        };
        let most = if self.gpu.info.cpu { CPU_PASS_TRIANGLES } else { u64::MAX };
        let mut in_pass = 0u64;
        for slab in 0..slabs {
            if let Some(occlusion) = occlusion {
                if slab > 0 {
                    // SAFETY: the render pass begun for the slab before.
                    unsafe { self.gpu.device.cmd_end_render_pass(self.cmd) };
                    let depth = Use::sampled(vk::PipelineStageFlags::COMPUTE_SHADER);
                    self.transition(&[(Target::GBufferDepth, depth, false)])?;
                    self.barriers += occlusion.record_tiles(self.gpu, self.cmd, bindings.camera_offset);
                }
                let culled = (bindings.tubes, kind, &step.levels[..]);
                let bounds = (slab, (bounds[slab as usize], bounds[slab as usize + 1]));
                self.barriers += occlusion.record_cull(self.gpu, self.cmd, culled, bounds, bindings.camera_offset);
                if slab > 0 {
                    self.begin_kept_render_pass(step, pipeline)?;
                    in_pass = 0;
                }
            }
            if slab == 0 {
                self.begin_render_pass(step, pipeline)?;
            }
            bindings.tubes.bind(self.gpu, self.cmd, kind);
            for &index in &step.levels {
                let Some(level) = bindings.levels.get(index).and_then(Option::as_ref) else { continue };
                let Push::Levels { direction_colors } = step.push else { unreachable!("a tube pass pushes Levels") };
                let push = LevelParams { level: index as i32, direction_colors: direction_colors as i32 };
                let offsets = [bindings.camera_offset];
                let sets = if occlusion.is_some() { &level.culled_sets } else { &level.sets };
                for (batch, set) in sets.iter().enumerate() {
                    let (d, cmd) = (&self.gpu.device, self.cmd);
                    // SAFETY: `cmd` is inside the pass's render pass with its pipeline bound; the level's
                    // sets and the buffers they bind live until the frame's fence (the renderer waits
                    // before replacing them). Bound sets and push constants outlast a render pass.
                    unsafe {
                        d.cmd_bind_descriptor_sets(
                            cmd,
                            vk::PipelineBindPoint::GRAPHICS,
                            layout,
                            0,
                            &[set.set],
                            &offsets,
                        );
                        d.cmd_push_constants(cmd, layout, stages, 0, bytemuck::bytes_of(&push));
                    }
                    for (range, triangles) in bindings.tubes.groups(kind, batch, index, most) {
                        if in_pass > 0 && in_pass + triangles > most {
                            self.split_render_pass(step, pipeline)?;
                            in_pass = 0;
                        }
                        bindings.tubes.draw(self.gpu, self.cmd, kind, (batch, occlusion.is_some()), range);
                        in_pass += triangles;
                    }
                }
            }
        }
        // SAFETY: the render pass begun above (or by the last split).
        unsafe { self.gpu.device.cmd_end_render_pass(self.cmd) };
        Ok(())
    }

    /// Ends the step's render pass and begins it again keeping what it drew
    /// (after a barrier between the two passes' attachment writes).
    fn split_render_pass(&mut self, step: &PassStep, pipeline: vk::Pipeline) -> Result<()> {
        // SAFETY: `cmd` is inside the step's render pass.
        unsafe { self.gpu.device.cmd_end_render_pass(self.cmd) };
        self.begin_kept_render_pass(step, pipeline)
    }

    /// Begins the step's render pass keeping what its attachments hold
    /// (after a barrier from what used them last).
    fn begin_kept_render_pass(&mut self, step: &PassStep, pipeline: vk::Pipeline) -> Result<()> {
        let kept = PassStep {
            outputs: step.outputs.iter().map(|o| Output { load: Load::Keep, ..*o }).collect(),
            ..step.clone()
        };
        let wanted: Vec<_> =
            kept.outputs.iter().map(|o| (o.target, Use::attachment(o.target.is_depth()), false)).collect();
        self.transition(&wanted)?;
        self.begin_render_pass(&kept, pipeline)
    }

    /// Each slice's rectangle with its set, its rectangle pushed.
    fn draw_slices(&mut self, step: &PassStep, bindings: &Bindings) -> Result<()> {
        let (pipeline, layout, stages) = self.pipeline(step);
        self.begin_render_pass(step, pipeline)?;
        let (d, cmd) = (&self.gpu.device, self.cmd);
        for slice in bindings.slices {
            // SAFETY: `cmd` is inside the pass's render pass with its pipeline bound; the slice's set and
            // image live until the frame's fence (the renderer waits before replacing them).
            unsafe {
                let offsets = [bindings.camera_offset];
                d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &[slice.set.set], &offsets);
                d.cmd_push_constants(cmd, layout, stages, 0, bytemuck::bytes_of(&slice.rectangle));
                d.cmd_draw(cmd, 6, 1, 0, 0);
            }
        }
        // SAFETY: the render pass begun above.
        unsafe { d.cmd_end_render_pass(cmd) };
        Ok(())
    }

    /// One triangle over the viewport.
    fn draw_full_screen(&mut self, step: &PassStep, sampler: vk::Sampler) -> Result<()> {
        let (pipeline, layout, stages) = self.pipeline(step);
        let set = self.set(step, &[], sampler)?;
        self.begin_render_pass(step, pipeline)?;
        let (d, cmd) = (&self.gpu.device, self.cmd);
        // SAFETY: `cmd` is inside the pass's render pass with its pipeline bound; the set and the images
        // it binds live until the frame's fence; the push constants are the interface's block (Plan::check).
        unsafe {
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &[set], &[]);
            d.cmd_push_constants(cmd, layout, stages, 0, step.push.bytes());
            d.cmd_draw(cmd, 3, 1, 0, 0);
            d.cmd_end_render_pass(cmd);
        }
        Ok(())
    }

    /// One invocation per pixel in square workgroups (16x16, or 8x8 where the device takes no more); the outputs are storage images.
    fn dispatch(&mut self, step: &PassStep, sampler: vk::Sampler) -> Result<()> {
        let (pipeline, layout, stages) = self.pipeline(step);
        let storage: Vec<Target> = step.outputs.iter().map(|o| o.target).collect();
        let set = self.set(step, &storage, sampler)?;
        let (d, cmd, extent) = (&self.gpu.device, self.cmd, self.targets.extent);
        let compute = vk::PipelineBindPoint::COMPUTE;
        // SAFETY: `cmd` is recording outside a render pass; the pipeline, the set and the images it binds
        // live until the frame's fence; the push constants are the interface's block (Plan::check).
        unsafe {
            d.cmd_bind_pipeline(cmd, compute, pipeline);
            d.cmd_bind_descriptor_sets(cmd, compute, layout, 0, &[set], &[]);
            d.cmd_push_constants(cmd, layout, stages, 0, step.push.bytes());
            let side = self.gpu.workgroup_side;
            d.cmd_dispatch(cmd, extent.width.div_ceil(side), extent.height.div_ceil(side), 1);
        }
        Ok(())
    }

    /// Begins the step's render pass, clearing or keeping each attachment
    /// as it says, and binds `pipeline` with a viewport over the targets.
    fn begin_render_pass(&mut self, step: &PassStep, pipeline: vk::Pipeline) -> Result<()> {
        let loads: Vec<_> = step
            .outputs
            .iter()
            .map(|o| match o.load {
                Load::Clear(_) => vk::AttachmentLoadOp::CLEAR,
                Load::Keep => vk::AttachmentLoadOp::LOAD,
                Load::Discard => vk::AttachmentLoadOp::DONT_CARE,
            })
            .collect();
        let clears: Vec<_> = step
            .outputs
            .iter()
            .map(|o| {
                let value = if let Load::Clear(v) = o.load { v } else { [0.0; 4] };
                if o.target.is_depth() {
                    vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: value[0], stencil: 0 } }
                } else {
                    vk::ClearValue { color: vk::ClearColorValue { float32: value } }
                }
            })
            .collect();
        let render_pass = self.passes.render_pass(step.pass, &loads)?;
        let targets: Vec<Target> = step.outputs.iter().map(|o| o.target).collect();
        let framebuffer = self.targets.framebuffer(step.pass, render_pass, &targets)?;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(render_pass)
            .framebuffer(framebuffer)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: self.targets.extent })
            .clear_values(&clears);
        let d = &self.gpu.device;
        // SAFETY: `cmd` is recording outside a render pass; the attachments are in their attachment
        // layouts (transitioned by the caller) and, with the pipeline, live until the fence.
        unsafe {
            d.cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE);
            d.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline);
        }
        set_viewport(d, self.cmd, self.targets.extent);
        Ok(())
    }
}

/// Sets the viewport and scissor to the whole `extent`.
fn set_viewport(device: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let viewport = [vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    }];
    let scissor = [vk::Rect2D { offset: vk::Offset2D::default(), extent }];
    // SAFETY: `cmd` is recording with a graphics pipeline whose viewport and scissor are dynamic.
    unsafe {
        device.cmd_set_viewport(cmd, 0, &viewport);
        device.cmd_set_scissor(cmd, 0, &scissor);
    }
}

/// Everything recorded before finishes, and its writes are visible, before
/// anything recorded after starts (`--isolate-passes`).
pub(crate) fn full_barrier(gpu: &Gpu, cmd: vk::CommandBuffer) {
    use vk::AccessFlags as A;
    let all = vk::PipelineStageFlags::ALL_COMMANDS;
    memory_barrier(gpu, cmd, (all, A::MEMORY_WRITE), (all, A::MEMORY_READ | A::MEMORY_WRITE));
}

/// A global memory barrier from `src` (stages, accesses) to `dst`, recorded
/// outside a render pass (marks follow a pass's end).
pub(super) fn memory_barrier(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    src: (vk::PipelineStageFlags, vk::AccessFlags),
    dst: (vk::PipelineStageFlags, vk::AccessFlags),
) {
    let memory = [vk::MemoryBarrier::default().src_access_mask(src.1).dst_access_mask(dst.1)];
    // SAFETY: `cmd` is recording outside a render pass.
    unsafe { gpu.device.cmd_pipeline_barrier(cmd, src.0, dst.0, vk::DependencyFlags::empty(), &memory, &[], &[]) };
}
