//! The renderer: a scene on the GPU, the frame's targets, and frames in
//! flight. A frame is a plan (plan.rs) made from the settings and the
//! scene's levels, recorded by one recorder that places its barriers
//! (record.rs) into the targets (targets.rs); the headless renderer and
//! the viewer's window run the same frames.

mod occlusion;
pub mod plan;
mod record;
pub mod targets;
mod tubes;

use std::sync::Arc;
use std::time::Instant;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::camera::Camera;
use crate::error::{Error, Result, VkContext};
use crate::gpu::pipeline::{sampler, Descriptor, DescriptorSet};
use crate::gpu::{Buffer, Gpu, Image, Owned, PassTime, Statistics, Timestamps};
use crate::passes::{PassId, Passes, FLOAT4_FORMAT};
use crate::scene::Scene;
use crate::settings::{GBuffer, Settings, Tubes};
use crate::shaders::interface::{CameraUniform, SliceParams, SLICES, TUBES};
use crate::shaders::Shaders;
use crate::slices::Slice;
use crate::texture::{self, TEXTURE_SIZE};
use occlusion::Occlusion;
use plan::Plan;
use record::{Bindings, Recorder};
use targets::{Target, Targets};
use tubes::GpuTubes;

pub const FRAMES_IN_FLIGHT: usize = 2;

/// What the GPU and the clock say about one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// One span per timed step, in order; empty where the device has no
    /// timestamps.
    pub passes: Vec<PassTime>,
    /// From the frame's first to its last timestamp.
    pub gpu_ms: Option<f64>,
    /// From submit until the fence signalled.
    pub wall_ms: f64,
    /// The drawn levels' triangles (the --ssao global pre-pass draws them
    /// once more).
    pub triangles: usize,
    /// The pipeline barriers the frame's plan recorded (with `set_isolate`,
    /// one more before each timestamp); not those a viewer records after
    /// it to present.
    pub barriers: usize,
}

/// A level of the scene on the GPU: its texture, and a set per batch of
/// points binding both.
pub(crate) struct GpuLevel {
    sets: Vec<DescriptorSet>,
    /// The same, binding the spans occlusion culling keeps instead.
    culled_sets: Vec<DescriptorSet>,
    /// Its triangles, by kind of tube (`Tubes as usize`).
    triangles: [usize; 2],
    _texture: Image,
}

/// A slice on the GPU: its image, the set binding it, its rectangle.
pub(crate) struct GpuSlice {
    set: DescriptorSet,
    rectangle: SliceParams,
    corners: [glam::Vec3; 4],
    _texture: Image,
}

/// The uploaded scene: its points, and per level its texture and sets, or
/// nothing for a level without triangles.
struct GpuScene {
    revision: u64,
    // Before `tubes`: the sets bind its buffers.
    levels: Vec<Option<GpuLevel>>,
    tubes: GpuTubes,
}

struct FrameSlot {
    cmd: vk::CommandBuffer,
    fence: Owned<vk::Fence>,
    timestamps: Timestamps,
    /// The passes' counters, where the renderer counts them.
    statistics: Statistics,
    /// The frame submitted from this slot and not yet read back.
    pending: Option<Pending>,
}

/// What is known of a submitted frame before it completes.
struct Pending {
    submitted: Instant,
    triangles: usize,
    barriers: usize,
    /// Whether its passes were counted.
    counted: bool,
}

/// Semaphores a frame's submission waits for (each at its stage) and
/// signals: a window's acquired image and its presentation.
#[derive(Clone, Copy, Default)]
pub struct FrameSync<'a> {
    pub wait: &'a [vk::Semaphore],
    pub wait_stages: &'a [vk::PipelineStageFlags],
    pub signal: &'a [vk::Semaphore],
}

pub struct Renderer {
    pub gpu: Arc<Gpu>,
    // Field order is drop order (after `Drop::drop` waited for the GPU).
    /// Binds the scene's buffers and the targets' depth.
    occlusion: Occlusion,
    scene: Option<GpuScene>,
    /// The slices drawn behind the fibers (`set_slices`).
    slices: Vec<GpuSlice>,
    /// Their opacity: 1 hides what is behind them.
    slice_opacity: f32,
    targets: Option<Targets>,
    frames: Vec<FrameSlot>,
    /// Frames' command buffers; used by this renderer's thread only.
    _command_pool: Owned<vk::CommandPool>,
    passes: Passes,
    gbuffer: GBuffer,
    gbuffer_sampler: Owned<vk::Sampler>,
    texture_sampler: Owned<vk::Sampler>,
    slice_sampler: Owned<vk::Sampler>,
    camera: Buffer,
    camera_stride: u64,
    frame: usize,
    /// Whether frames count their passes' work (pipeline statistics).
    counters: bool,
    /// Whether each timestamp waits for all work before it (`set_isolate`).
    isolate: bool,
}

impl Renderer {
    /// A renderer with RGBA32F G-buffers.
    pub fn new(gpu: &Arc<Gpu>) -> Result<Self> {
        Renderer::with_gbuffer(gpu, GBuffer::Rgba32f)
    }

    /// A renderer whose two G-buffers have the given format.
    pub fn with_gbuffer(gpu: &Arc<Gpu>, gbuffer: GBuffer) -> Result<Self> {
        Renderer::with_shaders(gpu, gbuffer, &Shaders::builtin())
    }

    /// A renderer with the given G-buffer format and shaders (the built-in
    /// ones, or shaders-glsl/ compiled at run time).
    /// The targets' formats: the G-buffers' and the device's depth.
    fn formats_of(gpu: &Gpu, gbuffer: GBuffer) -> crate::passes::Formats {
        crate::passes::Formats { gbuffer: gbuffer.format(), depth: gpu.depth_format }
    }

    pub fn with_shaders(gpu: &Arc<Gpu>, gbuffer: GBuffer, shaders: &Shaders) -> Result<Self> {
        let passes = Passes::new(gpu, shaders, Renderer::formats_of(gpu, gbuffer))?;
        let align = gpu.info.min_uniform_offset;
        let camera_stride = (std::mem::size_of::<CameraUniform>() as u64).div_ceil(align) * align;
        let size = camera_stride * FRAMES_IN_FLIGHT as u64;
        let camera = Buffer::new(gpu, "camera", size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)?;
        let info = vk::CommandPoolCreateInfo::default()
            .queue_family_index(gpu.queue_family)
            .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER);
        // SAFETY: a plain create on a live device.
        let command_pool = Owned::new(
            gpu,
            unsafe { gpu.device.create_command_pool(&info, None) }.vk("vkCreateCommandPool")?,
            "renderer commands",
        );
        let mut frames = Vec::new();
        for _ in 0..FRAMES_IN_FLIGHT {
            let info = vk::CommandBufferAllocateInfo::default()
                .command_pool(*command_pool)
                .level(vk::CommandBufferLevel::PRIMARY)
                .command_buffer_count(1);
            // SAFETY: the pool is this renderer's; its buffers are freed with it.
            let cmd = unsafe { gpu.device.allocate_command_buffers(&info) }.vk("vkAllocateCommandBuffers")?[0];
            let info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            // SAFETY: a plain create on a live device.
            let fence = Owned::new(
                gpu,
                unsafe { gpu.device.create_fence(&info, None) }.vk("vkCreateFence")?,
                &format!("frame slot {} done", frames.len()),
            );
            gpu.name(cmd, &format!("frame slot {}", frames.len()));
            frames.push(FrameSlot {
                cmd,
                fence,
                timestamps: Timestamps::new(gpu),
                statistics: Statistics::new(gpu),
                pending: None,
            });
        }
        let (nearest, clamp) = (vk::Filter::NEAREST, vk::SamplerAddressMode::CLAMP_TO_EDGE);
        Ok(Renderer {
            gpu: gpu.clone(),
            occlusion: Occlusion::new(gpu, shaders)?,
            scene: None,
            targets: None,
            frames,
            _command_pool: command_pool,
            passes,
            gbuffer,
            gbuffer_sampler: sampler(gpu, "targets (nearest, clamped)", nearest, clamp)?,
            texture_sampler: sampler(
                gpu,
                "random textures (nearest, repeated)",
                nearest,
                vk::SamplerAddressMode::REPEAT,
            )?,
            slice_sampler: sampler(gpu, "slices (linear, clamped)", vk::Filter::LINEAR, clamp)?,
            slices: Vec::new(),
            slice_opacity: 1.0,
            camera,
            camera_stride,
            frame: 0,
            counters: false,
            isolate: false,
        })
    }

    /// Counts each pass's work in the frames from now on (pipeline-statistics
    /// queries), where the device can; returns whether it counts.
    pub fn set_counters(&mut self, on: bool) -> bool {
        self.counters = on && self.gpu.info.pipeline_statistics;
        self.counters
    }

    /// With `on`, a full barrier before each timestamp (the frame's first
    /// included): every pass's span holds its own work only, on any device,
    /// where otherwise a GPU may overlap a pass with the one before it
    /// (`--isolate-passes`). Off by default: frames as a viewer runs them.
    pub fn set_isolate(&mut self, on: bool) {
        self.isolate = on;
    }

    /// Waits for every frame in flight.
    fn wait_frames(&mut self) -> Result<()> {
        for slot in 0..FRAMES_IN_FLIGHT {
            self.finish(slot)?;
        }
        Ok(())
    }

    /// Uploads the scene's points (unless they are there already, from a
    /// scene of the same model), its levels' draws, and each level's random
    /// texture (from `seed`), replacing what was there. Levels without
    /// triangles get nothing: no sets, no passes.
    pub fn set_scene(&mut self, scene: &Scene, seed: u64) -> Result<()> {
        self.wait_frames()?;
        self.occlusion.unbind();
        let old = self.scene.take();
        let tubes = match old {
            Some(GpuScene { tubes: mut kept, levels, .. }) if kept.model == scene.model() => {
                drop(levels);
                kept.set_levels(&self.gpu, scene)?;
                kept
            }
            old => {
                drop(old);
                GpuTubes::new(&self.gpu, scene)?
            }
        };
        let layout = self.passes.layout(&TUBES);
        let (set_layout, types) = (*layout.set, layout.types.clone());
        let mut levels = Vec::new();
        for (i, level) in scene.levels.iter().enumerate() {
            if level.triangles == 0 {
                levels.push(None);
                continue;
            }
            let gpu = &self.gpu;
            let texels = texture::random_texture(&level.texture, seed.wrapping_add(i as u64));
            let extent = vk::Extent2D { width: TEXTURE_SIZE, height: TEXTURE_SIZE };
            let name = format!("level{} random texture", i + 1);
            let texture = Image::with_data(gpu, &name, FLOAT4_FORMAT, extent, bytemuck::cast_slice(&texels))?;
            let (mut sets, mut culled_sets) = (Vec::new(), Vec::new());
            for (b, batch) in tubes.batches.iter().enumerate() {
                for (spans, sets, what) in
                    [(&batch.spans, &mut sets, ""), (&batch.culled_spans, &mut culled_sets, " culled")]
                {
                    let descriptors = [
                        Descriptor::Uniform(*self.camera.buffer, std::mem::size_of::<CameraUniform>() as u64),
                        Descriptor::Sampled(*texture.view, *self.texture_sampler),
                        Descriptor::Buffer(*batch.points.buffer),
                        Descriptor::Buffer(*spans.buffer),
                    ];
                    let name = format!("level{} batch{b}{what} tubes", i + 1);
                    sets.push(DescriptorSet::new(gpu, &name, set_layout, &types, &descriptors)?);
                }
            }
            let triangles = [level.triangles, level.round_triangles];
            levels.push(Some(GpuLevel { sets, culled_sets, triangles, _texture: texture }));
        }
        self.scene = Some(GpuScene { revision: scene.revision(), levels, tubes });
        Ok(())
    }

    /// What the tube passes' vertex shader makes of each fiber of the
    /// uploaded scene (`scene`), as a compute shader with the same code
    /// writes it: (the fiber's index, 4 vertices per point, then the end
    /// cap's 4), for the tests to compare with src/fibers/tubes.rs.
    pub fn probe_tubes(&self, scene: &Scene) -> Result<Vec<(u32, Vec<crate::shaders::interface::ProbeVertex>)>> {
        match &self.scene {
            Some(s) if s.tubes.model == scene.model() => tubes::probe(&self.gpu, &s.tubes, scene),
            _ => Err(Error::Usage("the scene is not the one uploaded: call set_scene first".into())),
        }
    }

    /// Bytes on the device for the uploaded scene's fibers (points, spans,
    /// draws, index pattern), not counting the targets and textures.
    pub fn scene_bytes(&self) -> u64 {
        self.scene.as_ref().map_or(0, |s| s.tubes.bytes())
    }

    /// Whether frames draw see-through slices (and so their targets).
    fn see_through(&self) -> bool {
        !self.slices.is_empty() && self.slice_opacity < 1.0
    }

    /// Refuses targets of `extent` (with the see-through slices' where
    /// `see_through`) past the memory budget (`--max-memory`, else what
    /// the machine has), before any is made.
    fn check_budget(&self, extent: vk::Extent2D, see_through: bool) -> Result<()> {
        let bytes = Targets::bytes(extent, self.gbuffer.format(), see_through);
        let what = format!("a {}x{} picture's targets", extent.width, extent.height);
        crate::fibers::budget::check(&what, bytes).map_err(Error::Usage)
    }

    /// Uploads `slices` to draw behind the fibers in every frame from now
    /// on, replacing those there (none: no slice pass).
    pub fn set_slices(&mut self, slices: &[Slice]) -> Result<()> {
        if let Some(extent) = self.extent() {
            self.check_budget(extent, slices.first().is_some_and(|s| s.opacity < 1.0))?;
        }
        self.wait_frames()?;
        self.slices.clear();
        self.slice_opacity = slices.first().map_or(1.0, |s| s.opacity);
        let layout = self.passes.layout(&SLICES);
        let (set_layout, types) = (*layout.set, layout.types.clone());
        for slice in slices {
            let gpu = &self.gpu;
            let name = format!("{} slice", slice.at.axis.name());
            let extent = vk::Extent2D { width: slice.width, height: slice.height };
            let texels = bytemuck::cast_slice(&slice.texels);
            let texture = Image::with_data(gpu, &name, vk::Format::R8G8B8A8_UNORM, extent, texels)?;
            let descriptors = [
                Descriptor::Uniform(*self.camera.buffer, std::mem::size_of::<CameraUniform>() as u64),
                Descriptor::Sampled(*texture.view, *self.slice_sampler),
            ];
            let set = DescriptorSet::new(gpu, &name, set_layout, &types, &descriptors)?;
            let w = |v: glam::Vec3| v.extend(0.0).to_array();
            let rectangle = SliceParams { origin: w(slice.origin), u: w(slice.u), v: w(slice.v) };
            self.slices.push(GpuSlice { set, rectangle, corners: slice.corners(), _texture: texture });
        }
        Ok(())
    }

    /// `camera` with a depth range that holds the slices too.
    /// (Re)creates the render targets at `width` x `height`.
    /// The targets' bytes are checked against the memory budget
    /// (`--max-memory`, else what the machine has) before any is made.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        self.check_budget(vk::Extent2D { width, height }, self.see_through())?;
        self.wait_frames()?;
        self.occlusion.unbind();
        self.targets = None;
        let formats = Renderer::formats_of(&self.gpu, self.gbuffer);
        self.targets = Some(Targets::new(&self.gpu, vk::Extent2D { width, height }, formats));
        Ok(())
    }

    /// The render targets' size, once `resize` made them.
    pub fn extent(&self) -> Option<vk::Extent2D> {
        self.targets.as_ref().map(|t| t.extent)
    }

    /// The frame slot the next frame records into.
    pub fn next_slot(&self) -> usize {
        self.frame % FRAMES_IN_FLIGHT
    }

    pub fn targets(&self) -> &Targets {
        self.targets.as_ref().expect("resize() before rendering")
    }

    /// The final image of the last frame, RGBA8, top row first.
    pub fn read_color(&self) -> Result<Vec<u8>> {
        self.targets().read_back(Target::Color)
    }

    /// A float target of the last frame (a G-buffer or pass 2's output).
    pub fn read_f32(&self, target: Target) -> Result<Vec<[f32; 4]>> {
        self.targets().read_f32(target)
    }

    /// The plan of a frame of `scene` seen by `camera` at the targets'
    /// size, its view resolved once (`Plan::resolve`).
    pub fn plan(&self, scene: &Scene, camera: &Camera, settings: &Settings) -> Plan {
        let corners: Vec<glam::Vec3> = self.slices.iter().flat_map(|s| s.corners).collect();
        let slices = (&corners[..], self.slice_opacity);
        Plan::resolve(settings, camera, self.targets().extent, scene.radius, &scene.drawn(), slices)
    }

    /// Renders one frame offscreen and waits for it.
    pub fn render(&mut self, scene: &Scene, camera: &Camera, settings: &Settings) -> Result<FrameReport> {
        let plan = self.plan(scene, camera, settings);
        self.render_plan(scene, &plan)
    }

    /// Draws only the shown levels' tubes, with a trivial shader into the
    /// final image: what the geometry alone costs.
    pub fn render_floor(&mut self, scene: &Scene, camera: &Camera, settings: &Settings) -> Result<FrameReport> {
        let view = self.plan(scene, camera, settings).view;
        self.render_plan(scene, &Plan { view, ..Plan::floor(&scene.drawn()) })
    }

    /// Renders `plan` (a frame's, or part of one, from `plan`) offscreen
    /// and waits for it.
    pub fn render_plan(&mut self, scene: &Scene, plan: &Plan) -> Result<FrameReport> {
        let slot = self.next_slot();
        self.record_and_submit(scene, plan, |_, _| Ok(()), FrameSync::default())?;
        Ok(self.finish(slot)?.expect("a frame was just submitted"))
    }

    /// Waits for the slot's fence and reads back its frame, if one is pending.
    fn finish(&mut self, slot: usize) -> Result<Option<FrameReport>> {
        let frame = &mut self.frames[slot];
        // SAFETY: the fence is alive; waiting has no other requirement.
        unsafe { self.gpu.device.wait_for_fences(&[*frame.fence], true, u64::MAX) }.vk("vkWaitForFences")?;
        let Some(Pending { submitted, triangles, barriers, counted }) = frame.pending.take() else {
            return Ok(None);
        };
        let wall_ms = submitted.elapsed().as_secs_f64() * 1e3;
        let (mut passes, gpu_ms) = frame.timestamps.read()?;
        if counted {
            for (pass, c) in passes.iter_mut().zip(frame.statistics.read()?) {
                pass.counters = Some(c);
            }
        }
        Ok(Some(FrameReport { passes, gpu_ms, wall_ms, triangles, barriers }))
    }

    /// Waits until the slot the next frame records into is free, and
    /// returns what was measured of the frame that used it last (None the
    /// first time). Its `wall_ms` runs from that frame's submission until now.
    pub fn wait_next_slot(&mut self) -> Result<Option<FrameReport>> {
        self.finish(self.next_slot())
    }

    /// Waits for every frame in flight; their measurements, oldest first.
    pub fn wait_in_flight(&mut self) -> Result<Vec<FrameReport>> {
        let next = self.next_slot();
        let mut reports = Vec::new();
        for k in 0..FRAMES_IN_FLIGHT {
            reports.extend(self.finish((next + k) % FRAMES_IN_FLIGHT)?);
        }
        Ok(reports)
    }

    /// Records a frame, then `after` into the same command buffer (a
    /// window's blit and panel, with the final image in
    /// COLOR_ATTACHMENT_OPTIMAL), and submits it with `sync` without
    /// waiting for it: up to `FRAMES_IN_FLIGHT` frames run at once. Call
    /// `wait_next_slot` first to get the measurements of the frame the
    /// slot held, or they are dropped.
    pub fn render_async(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        settings: &Settings,
        after: impl FnOnce(vk::CommandBuffer, &Image) -> Result<()>,
        sync: FrameSync,
    ) -> Result<()> {
        let plan = self.plan(scene, camera, settings);
        self.record_and_submit(scene, &plan, after, sync)
    }

    fn record_and_submit(
        &mut self,
        scene: &Scene,
        plan: &Plan,
        after: impl FnOnce(vk::CommandBuffer, &Image) -> Result<()>,
        sync: FrameSync,
    ) -> Result<()> {
        if self.scene.as_ref().map(|s| s.revision) != Some(scene.revision()) {
            return Err(Error::Usage("the scene changed since it was uploaded: call set_scene first".into()));
        }
        debug_assert_eq!(plan.check(Renderer::formats_of(&self.gpu, self.gbuffer)), Ok(()), "{plan}");
        // Pass 2's pipelines are made for these (specialised where the device gains by it).
        for step in &plan.steps {
            if let plan::Step::Pass(plan::PassStep { push: crate::passes::Push::Neighbourhood(p), .. }) = step {
                if ![2, 3].contains(&p.kernel_size) {
                    let k = p.kernel_size;
                    return Err(Error::Usage(format!("pass 2's kernel size must be 2 (5x5) or 3 (7x7), not {k}")));
                }
            }
        }
        let slot = self.next_slot();
        self.finish(slot)?;
        self.frame += 1;
        let cmd = self.frames[slot].cmd;
        let device = &self.gpu.device;
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        // SAFETY: the slot's previous frame completed (finish waited), so its command buffer can be reset.
        unsafe {
            device.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
            device.begin_command_buffer(cmd, &begin).vk("vkBeginCommandBuffer")?;
        }
        // One label over the whole frame, its steps' labels inside.
        self.gpu.begin_label(cmd, &format!("frame {}", self.frame));
        let (triangles, barriers) = self.record(slot, plan)?;
        let targets = self.targets.as_mut().expect("resize() before rendering");
        after(cmd, targets.image(Target::Color)?)?;
        self.gpu.end_label(cmd);
        let fence = *self.frames[slot].fence;
        let device = &self.gpu.device;
        // SAFETY: `cmd` was begun above; the fence's last use completed (finish waited).
        unsafe {
            device.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
            // Reset only now: a failure above leaves the fence signalled for the next wait.
            device.reset_fences(&[fence]).vk("vkResetFences")?;
        }
        let cmds = [cmd];
        let submit = [vk::SubmitInfo::default()
            .command_buffers(&cmds)
            .wait_semaphores(sync.wait)
            .wait_dst_stage_mask(sync.wait_stages)
            .signal_semaphores(sync.signal)];
        let submitted = Instant::now();
        self.gpu.submit(&submit, fence)?;
        self.frames[slot].pending = Some(Pending { submitted, triangles, barriers, counted: self.counters });
        Ok(())
    }

    /// Records `plan` into the slot's command buffer; the triangles it
    /// draws and the pipeline barriers it records.
    fn record(&mut self, slot: usize, plan: &Plan) -> Result<(usize, usize)> {
        let Some(view) = &plan.view else {
            return Err(Error::Usage("a plan of steps alone cannot be drawn: make it with Plan::resolve".into()));
        };
        let targets = self.targets.as_mut().expect("resize() before rendering");
        let scene = self.scene.as_ref().expect("checked by the caller");
        let offset = slot as u64 * self.camera_stride;
        self.camera.write(offset as usize, bytemuck::bytes_of(&view.uniform));
        let levels = &scene.levels;
        let frame = &mut self.frames[slot];
        let isolating = self.isolate as usize;
        if self.isolate {
            record::full_barrier(&self.gpu, frame.cmd);
        }
        frame.timestamps.begin(frame.cmd, plan.timestamps().count())?;
        let counters = if self.counters {
            frame.statistics.begin(frame.cmd, plan.timestamps().count())?;
            Some(&mut frame.statistics)
        } else {
            None
        };
        let culls = view.settings.occlusion_culling
            && plan.steps.iter().any(|s| matches!(s, plan::Step::Pass(p) if p.pass.culled()));
        if culls {
            let camera = (*self.camera.buffer, *self.gbuffer_sampler);
            self.occlusion.bind(&self.gpu, &scene.tubes, targets, camera)?;
        }
        let bindings = Bindings {
            levels,
            slices: &self.slices,
            tubes: &scene.tubes,
            occlusion: culls.then_some(&self.occlusion),
            model_view: glam::Mat4::from_cols_array_2d(&view.uniform.model_view),
            camera_offset: offset as u32,
            sampler: *self.gbuffer_sampler,
        };
        let recorder = Recorder::new(&self.gpu, frame.cmd, &mut self.passes, targets);
        let barriers = isolating + recorder.run(plan, &bindings, (&mut frame.timestamps, self.isolate), counters)?;
        let mut drawn: Vec<usize> = plan
            .steps
            .iter()
            .filter_map(|s| match s {
                plan::Step::Pass(p) => Some(p.levels.iter().copied()),
                plan::Step::Clear { .. } => None,
            })
            .flatten()
            .collect();
        drawn.sort_unstable();
        drawn.dedup();
        let round = plan.steps.iter().any(|s| matches!(s, plan::Step::Pass(p) if p.pass == PassId::GeometryRound));
        let kind = if round { Tubes::Round } else { Tubes::Sided } as usize;
        let triangles =
            drawn.iter().filter_map(|&i| levels.get(i).and_then(Option::as_ref)).map(|l| l.triangles[kind]).sum();
        Ok((triangles, barriers))
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // The fields drop after this: nothing may still run on them.
        if self.wait_frames().is_err() {
            self.gpu.wait_idle();
        }
    }
}
