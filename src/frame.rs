//! What one frame records: per enabled level, the geometry, neighbourhood
//! and sweep passes, with a timestamp after each. The same recording serves
//! the headless renderer here and a window later.

use std::sync::Arc;
use std::time::Instant;

use ash::vk;
use gpu_allocator::MemoryLocation;

use crate::camera::{Camera, CameraUniform};
use crate::error::{Result, VkContext};
use crate::gpu::memory::texel_size;
use crate::gpu::pipeline::{self, DescriptorPool, Sampler};
use crate::gpu::{Buffer, Gpu, Image, PassTime, Timestamps};
use crate::passes::compute::{self, ComputePass};
use crate::passes::floor::FloorPass;
use crate::passes::geometry::{GeometryPass, Mesh};
use crate::passes::neighbourhood::{NeighbourhoodParams, NeighbourhoodPass};
use crate::passes::sweep::{FusedSweepParams, SweepCommon, SweepParams, SweepPass};
use crate::passes::{Framebuffer, DEPTH_FORMAT, FINAL_FORMAT, FLOAT4_FORMAT, GBUFFER_FORMAT};
use crate::scene::Scene;
use crate::shaders::Shaders;
use crate::texture::{self, TextureParams, TEXTURE_SIZE};

pub const FRAMES_IN_FLIGHT: usize = 2;

/// How a frame runs the passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The thesis: the three passes per enabled level.
    Thesis,
    /// One geometry pass for every level into one G-buffer, then one
    /// neighbourhood and one sweep pass for all of them.
    Fused,
}

/// The format of the two G-buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum GBuffer {
    /// 4 x 32-bit float (the default).
    Rgba32f,
    /// 4 x 16-bit float: half the bandwidth.
    Rgba16f,
}

impl GBuffer {
    pub fn format(self) -> vk::Format {
        match self {
            GBuffer::Rgba32f => GBUFFER_FORMAT,
            GBuffer::Rgba16f => vk::Format::R16G16B16A16_SFLOAT,
        }
    }
}

/// What runs passes 2 and 3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Post {
    /// Full-screen fragment shaders (the thesis).
    Fragment,
    /// Compute shaders; pass 2 loads its tile and apron into shared memory.
    Compute,
}

/// Everything a frame's passes read besides the geometry; the defaults
/// make pictures like the thesis's figures on a brain-sized model.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Half the neighbourhood: 2 for 5x5, 3 for 7x7.
    pub kernel_size: i32,
    /// Linear-depth difference under which neighbours count as the same fiber.
    pub depth_threshold: f32,
    /// Radius in pixels within which a nearer neighbour makes an outline.
    pub outline_size: i32,
    /// Linear-depth difference that makes an outline.
    pub outline_depth_threshold: f32,
    pub ssao: bool,
    /// In thesis mode, SSAO finds occluders in a depth pre-pass over every
    /// level instead of only in the level's own G-buffer (fused mode
    /// always sees every level).
    pub ssao_global: bool,
    pub mode: Mode,
    pub post: Post,
    /// Directions in pixels, and neighbours flipped to agree in sign with
    /// the centre before averaging (the thesis: NDC, summed as they are).
    pub aligned_directions: bool,
    /// Sweep length scaled by the zoom, so strokes keep their length on
    /// the model (the thesis: a fixed number of pixels). The dots of the
    /// random texture already live on the model.
    pub strokes_model: bool,
    pub ssao_depth_threshold: f32,
    pub ssao_min_depth_distance: f32,
    pub ssao_max_depth_distance: f32,
    pub background: [f32; 3],
    /// Per level: its colour, and whether it is drawn.
    pub colors: Vec<[f32; 3]>,
    pub enabled: Vec<bool>,
}

impl Settings {
    pub fn new(levels: usize) -> Self {
        Settings {
            kernel_size: 3,
            depth_threshold: 0.01,
            outline_size: 1,
            outline_depth_threshold: 0.01,
            ssao: true,
            ssao_global: false,
            mode: Mode::Thesis,
            post: Post::Fragment,
            aligned_directions: false,
            strokes_model: false,
            ssao_depth_threshold: 0.0005,
            ssao_min_depth_distance: 0.01,
            ssao_max_depth_distance: 0.05,
            background: [1.0, 1.0, 1.0],
            colors: crate::fibers::levels::default_colors(levels),
            enabled: vec![true; levels],
        }
    }
}

impl Settings {
    /// Pass 2's push constants for a target of `extent`.
    pub fn neighbourhood_params(&self, extent: vk::Extent2D) -> NeighbourhoodParams {
        NeighbourhoodParams {
            screen_width: extent.width as f32,
            screen_height: extent.height as f32,
            kernel_size: self.kernel_size,
            depth_threshold: self.depth_threshold,
            outline_size: self.outline_size,
            outline_depth_threshold: self.outline_depth_threshold,
            ssao_depth_threshold: self.ssao_depth_threshold,
            ssao_min_depth_distance: self.ssao_min_depth_distance,
            ssao_max_depth_distance: self.ssao_max_depth_distance,
            align_directions: self.aligned_directions as i32,
            global_occluders: (self.ssao && self.ssao_global && self.mode == Mode::Thesis) as i32,
        }
    }

    /// Pixels per sweep step for a camera at `zoom`.
    pub fn sweep_step(&self, zoom: f32) -> f32 {
        if self.strokes_model {
            zoom
        } else {
            1.0
        }
    }

    fn sweep_common(&self, extent: vk::Extent2D, zoom: f32) -> SweepCommon {
        SweepCommon {
            screen_width: extent.width as f32,
            screen_height: extent.height as f32,
            kernel_size: self.kernel_size,
            depth_threshold: self.depth_threshold,
            ssao_enabled: self.ssao as i32,
            sweep_step: self.sweep_step(zoom),
            _pad: [0.0; 2],
        }
    }

    /// Pass 3's push constants for `level` on a target of `extent`, the
    /// camera at `zoom`.
    pub fn sweep_params(&self, extent: vk::Extent2D, level: usize, zoom: f32) -> SweepParams {
        let [r, g, b] = self.colors[level];
        SweepParams { common: self.sweep_common(extent, zoom), uncertain_color: [r, g, b, 1.0] }
    }

    /// Pass 3's push constants in fused mode: every level's colour.
    pub fn fused_sweep_params(&self, extent: vk::Extent2D, zoom: f32) -> FusedSweepParams {
        let mut level_colors = [[0.0; 4]; 4];
        for (slot, &[r, g, b]) in level_colors.iter_mut().zip(&self.colors) {
            *slot = [r, g, b, 1.0];
        }
        FusedSweepParams { common: self.sweep_common(extent, zoom), level_colors }
    }
}

/// What the GPU and the clock say about one frame.
#[derive(Clone, Debug, Default)]
pub struct FrameReport {
    /// One span per pass per enabled level, in order; empty where the
    /// device has no timestamps.
    pub passes: Vec<PassTime>,
    /// From the frame's first to its last timestamp.
    pub gpu_ms: Option<f64>,
    /// From submit until the fence signalled.
    pub wall_ms: f64,
    /// The enabled levels' triangles (the --ssao global pre-pass draws
    /// them once more).
    pub triangles: usize,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum FrameKind {
    Thesis,
    Floor,
}

struct Level {
    mesh: Mesh,
    _texture: Image,
    set: vk::DescriptorSet,
}

/// The images a frame renders into, at one size.
pub struct Targets {
    gpu: Arc<Gpu>,
    pub extent: vk::Extent2D,
    /// G-buffer 0: grey (rgb), linear depth (w).
    pub gbuffer0: Image,
    /// G-buffer 1: screen direction (xy), window depth (z).
    pub gbuffer1: Image,
    pub gbuffer_depth: Image,
    /// Pass 2's output: mean direction (xy), depth or -outline depth (z), AO (w).
    pub neighbourhood: Image,
    /// The final image and its depth.
    pub color: Image,
    pub color_depth: Image,
    /// Every level's geometry for `--ssao global` (G-buffer 0's layout; the
    /// second target and the depth only serve the render pass).
    pub occluders: [Image; 3],
    /// The compute sweep's depth (depth formats cannot be storage images).
    pub compute_depth: Image,
    /// Geometry, neighbourhood, sweep, occluder pre-pass.
    framebuffers: [vk::Framebuffer; 4],
    _pool: DescriptorPool,
    /// Pass 2's inputs with G-buffer 0 as SSAO's occluders, and with the
    /// occluder pre-pass instead.
    neighbourhood_set: vk::DescriptorSet,
    neighbourhood_global_set: vk::DescriptorSet,
    sweep_set: vk::DescriptorSet,
    /// The same for the compute passes.
    compute_sets: [vk::DescriptorSet; 3],
}

impl Targets {
    fn new(gpu: &Arc<Gpu>, passes: &Passes, sampler: &Sampler, extent: vk::Extent2D) -> Result<Self> {
        use vk::ImageUsageFlags as U;
        let sampled = U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_SRC;
        let format = passes.gbuffer_format;
        let gbuffer0 = Image::new(gpu, "gbuffer0", format, extent, sampled)?;
        let gbuffer1 = Image::new(gpu, "gbuffer1", format, extent, sampled)?;
        let gbuffer_depth = Image::new(gpu, "gbuffer depth", DEPTH_FORMAT, extent, U::DEPTH_STENCIL_ATTACHMENT)?;
        let storage = sampled | U::STORAGE | U::TRANSFER_DST;
        let neighbourhood = Image::new(gpu, "neighbourhood", FLOAT4_FORMAT, extent, storage)?;
        let color = Image::new(gpu, "final colour", FINAL_FORMAT, extent, storage)?;
        let compute_depth =
            Image::new(gpu, "compute depth", vk::Format::R32_SFLOAT, extent, U::STORAGE | U::TRANSFER_DST)?;
        let color_depth = Image::new(gpu, "final depth", DEPTH_FORMAT, extent, U::DEPTH_STENCIL_ATTACHMENT)?;
        let occluders = [
            Image::new(gpu, "occluders", format, extent, sampled)?,
            Image::new(gpu, "occluders (unused)", format, extent, sampled)?,
            Image::new(gpu, "occluder depth", DEPTH_FORMAT, extent, U::DEPTH_STENCIL_ATTACHMENT)?,
        ];
        let framebuffer = |pass: vk::RenderPass, views: &[vk::ImageView]| {
            let info = vk::FramebufferCreateInfo::default()
                .render_pass(pass)
                .attachments(views)
                .width(extent.width)
                .height(extent.height)
                .layers(1);
            unsafe { gpu.device.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")
        };
        let framebuffers = [
            framebuffer(passes.geometry.objects.render_pass, &[gbuffer0.view, gbuffer1.view, gbuffer_depth.view])?,
            framebuffer(passes.neighbourhood.objects.render_pass, &[neighbourhood.view])?,
            framebuffer(passes.sweep.objects.render_pass, &[color.view, color_depth.view])?,
            framebuffer(
                passes.geometry.objects.render_pass,
                &[occluders[0].view, occluders[1].view, occluders[2].view],
            )?,
        ];
        let pool = DescriptorPool::new(
            gpu,
            6,
            &[(vk::DescriptorType::COMBINED_IMAGE_SAMPLER, 18), (vk::DescriptorType::STORAGE_IMAGE, 4)],
        )?;
        // The fused passes' set layouts are defined like these, so the sets serve both modes.
        let neighbourhood_set = pool.allocate(passes.neighbourhood.objects.set_layout)?;
        let neighbourhood_global_set = pool.allocate(passes.neighbourhood.objects.set_layout)?;
        let sweep_set = pool.allocate(passes.sweep.objects.set_layout)?;
        let s = sampler.sampler;
        let (g0, g1) = (gbuffer0.view, gbuffer1.view);
        pipeline::write_images(gpu, neighbourhood_set, &[(0, g0, s), (1, g1, s), (2, g0, s)]);
        pipeline::write_images(gpu, neighbourhood_global_set, &[(0, g0, s), (1, g1, s), (2, occluders[0].view, s)]);
        pipeline::write_images(gpu, sweep_set, &[(0, g0, s), (1, neighbourhood.view, s), (2, g1, s)]);
        let compute_sets = [
            pool.allocate(passes.compute_neighbourhood.set_layout)?,
            pool.allocate(passes.compute_neighbourhood.set_layout)?,
            pool.allocate(passes.compute_sweep.set_layout)?,
        ];
        pipeline::write_images(gpu, compute_sets[0], &[(0, g0, s), (1, g1, s), (2, g0, s)]);
        pipeline::write_images(gpu, compute_sets[1], &[(0, g0, s), (1, g1, s), (2, occluders[0].view, s)]);
        pipeline::write_images(gpu, compute_sets[2], &[(0, g0, s), (1, neighbourhood.view, s), (2, g1, s)]);
        for set in &compute_sets[..2] {
            pipeline::write_storage(gpu, *set, 3, neighbourhood.view);
        }
        pipeline::write_storage(gpu, compute_sets[2], 3, color.view);
        pipeline::write_storage(gpu, compute_sets[2], 4, compute_depth.view);
        Ok(Targets {
            gpu: gpu.clone(),
            extent,
            gbuffer0,
            gbuffer1,
            gbuffer_depth,
            neighbourhood,
            color,
            color_depth,
            occluders,
            compute_depth,
            framebuffers,
            _pool: pool,
            neighbourhood_set,
            neighbourhood_global_set,
            sweep_set,
            compute_sets,
        })
    }

    /// Clears the final image to `background` and the compute sweep's
    /// depth to far, both left in GENERAL layout for the compute passes.
    fn clear_for_compute(&self, cmd: vk::CommandBuffer, background: [f32; 3]) {
        use vk::ImageLayout as L;
        let range = [crate::gpu::memory::subresource(FINAL_FORMAT)];
        let [r, g, b] = background;
        for (image, value) in [(&self.color, [r, g, b, 1.0]), (&self.compute_depth, [1.0; 4])] {
            image.transition(cmd, L::UNDEFINED, L::GENERAL);
            let clear = vk::ClearColorValue { float32: value };
            unsafe { self.gpu.device.cmd_clear_color_image(cmd, image.image, L::GENERAL, &clear, &range) };
            image.transition(cmd, L::GENERAL, L::GENERAL);
        }
    }

    /// The final image as RGBA8, top row first.
    pub fn read_color(&self) -> Result<Vec<u8>> {
        self.color.read_back(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
    }

    /// An RGBA32F or RGBA16F target (a G-buffer or pass 2's output) as floats.
    pub fn read_f32(image: &Image) -> Result<Vec<[f32; 4]>> {
        let bytes = image.read_back(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)?;
        Ok(match texel_size(image.format) {
            8 => bytes
                .chunks_exact(8)
                .map(|t| std::array::from_fn(|i| half::f16::from_le_bytes([t[2 * i], t[2 * i + 1]]).to_f32()))
                .collect(),
            _ => bytemuck::pod_collect_to_vec(&bytes),
        })
    }
}

impl Drop for Targets {
    fn drop(&mut self) {
        for fb in self.framebuffers {
            unsafe { self.gpu.device.destroy_framebuffer(fb, None) };
        }
    }
}

struct Passes {
    gbuffer_format: vk::Format,
    geometry: GeometryPass,
    neighbourhood: NeighbourhoodPass,
    sweep: SweepPass,
    neighbourhood_fused: NeighbourhoodPass,
    sweep_fused: SweepPass,
    compute_neighbourhood: ComputePass,
    compute_sweep: ComputePass,
    compute_neighbourhood_fused: ComputePass,
    compute_sweep_fused: ComputePass,
    floor: FloorPass,
}

struct FrameSlot {
    cmd: vk::CommandBuffer,
    fence: vk::Fence,
    timestamps: Timestamps,
    /// The frame submitted from this slot and not yet read back: when it
    /// was submitted and the triangles it draws.
    pending: Option<(Instant, usize)>,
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
    passes: Passes,
    gbuffer_sampler: Sampler,
    texture_sampler: Sampler,
    camera: Buffer,
    camera_stride: u64,
    levels: Vec<Level>,
    level_pool: Option<DescriptorPool>,
    targets: Option<Targets>,
    frames: Vec<FrameSlot>,
    frame: usize,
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
    pub fn with_shaders(gpu: &Arc<Gpu>, gbuffer: GBuffer, shaders: &Shaders) -> Result<Self> {
        let format = gbuffer.format();
        let s = shaders;
        let geometry = GeometryPass::new(gpu, s, format)?;
        let sweep = SweepPass::new(gpu, s, "sweep.frag", std::mem::size_of::<SweepParams>())?;
        let compute = |shader, bindings: &[vk::DescriptorType], push| ComputePass::new(gpu, s, shader, bindings, push);
        let passes = Passes {
            gbuffer_format: format,
            floor: FloorPass::new(gpu, s, &geometry, &sweep)?,
            neighbourhood: NeighbourhoodPass::new(gpu, s, "neighbourhood.frag")?,
            neighbourhood_fused: NeighbourhoodPass::new(gpu, s, "neighbourhood_fused.frag")?,
            sweep_fused: SweepPass::new(gpu, s, "sweep_fused.frag", std::mem::size_of::<FusedSweepParams>())?,
            compute_neighbourhood: compute(
                compute::NEIGHBOURHOOD,
                &compute::NEIGHBOURHOOD_BINDINGS,
                std::mem::size_of::<NeighbourhoodParams>(),
            )?,
            compute_sweep: compute(compute::SWEEP, &compute::SWEEP_BINDINGS, std::mem::size_of::<SweepParams>())?,
            compute_neighbourhood_fused: compute(
                compute::NEIGHBOURHOOD_FUSED,
                &compute::NEIGHBOURHOOD_BINDINGS,
                std::mem::size_of::<NeighbourhoodParams>(),
            )?,
            compute_sweep_fused: compute(
                compute::SWEEP_FUSED,
                &compute::SWEEP_BINDINGS,
                std::mem::size_of::<FusedSweepParams>(),
            )?,
            geometry,
            sweep,
        };
        let align = unsafe { gpu.instance.get_physical_device_properties(gpu.physical) }
            .limits
            .min_uniform_buffer_offset_alignment
            .max(1);
        let camera_stride = (std::mem::size_of::<CameraUniform>() as u64).div_ceil(align) * align;
        let camera = Buffer::new(
            gpu,
            "camera",
            camera_stride * FRAMES_IN_FLIGHT as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let mut frames = Vec::new();
        for _ in 0..FRAMES_IN_FLIGHT {
            let fence_info = vk::FenceCreateInfo::default().flags(vk::FenceCreateFlags::SIGNALED);
            frames.push(FrameSlot {
                cmd: gpu.allocate_command_buffer()?,
                fence: unsafe { gpu.device.create_fence(&fence_info, None) }.vk("vkCreateFence")?,
                // 3 passes x 4 levels, plus the start.
                timestamps: Timestamps::new(gpu, 16)?,
                pending: None,
            });
        }
        Ok(Renderer {
            gpu: gpu.clone(),
            passes,
            gbuffer_sampler: Sampler::nearest(gpu, vk::SamplerAddressMode::CLAMP_TO_EDGE)?,
            texture_sampler: Sampler::nearest(gpu, vk::SamplerAddressMode::REPEAT)?,
            camera,
            camera_stride,
            levels: Vec::new(),
            level_pool: None,
            targets: None,
            frames,
            frame: 0,
        })
    }

    /// Uploads the scene's level meshes and a random texture per level
    /// (from `seed`), replacing what was there.
    pub fn set_scene(&mut self, scene: &Scene, textures: &[TextureParams], seed: u64) -> Result<()> {
        self.gpu.wait_idle();
        self.levels.clear();
        let n = scene.meshes.len() as u32;
        let pool = DescriptorPool::new(
            &self.gpu,
            n,
            &[(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, n), (vk::DescriptorType::COMBINED_IMAGE_SAMPLER, n)],
        )?;
        for (i, mesh) in scene.meshes.iter().enumerate() {
            use vk::BufferUsageFlags as B;
            let vertices =
                Buffer::with_data(&self.gpu, "tube vertices", bytemuck::cast_slice(&mesh.vertices), B::VERTEX_BUFFER)?;
            let indices =
                Buffer::with_data(&self.gpu, "tube indices", bytemuck::cast_slice(&mesh.indices), B::INDEX_BUFFER)?;
            let texels = texture::random_texture(&textures[i], seed.wrapping_add(i as u64));
            let extent = vk::Extent2D { width: TEXTURE_SIZE, height: TEXTURE_SIZE };
            let tex =
                Image::with_data(&self.gpu, "random texture", FLOAT4_FORMAT, extent, bytemuck::cast_slice(&texels))?;
            let set = pool.allocate(self.passes.geometry.objects.set_layout)?;
            let buffer_info = [vk::DescriptorBufferInfo {
                buffer: self.camera.buffer,
                offset: 0,
                range: std::mem::size_of::<CameraUniform>() as u64,
            }];
            let write = [vk::WriteDescriptorSet::default()
                .dst_set(set)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
                .buffer_info(&buffer_info)];
            unsafe { self.gpu.device.update_descriptor_sets(&write, &[]) };
            pipeline::write_images(&self.gpu, set, &[(1, tex.view, self.texture_sampler.sampler)]);
            self.levels.push(Level {
                mesh: Mesh { vertices, indices, index_count: mesh.indices.len() as u32 },
                _texture: tex,
                set,
            });
        }
        self.level_pool = Some(pool);
        Ok(())
    }

    /// (Re)creates the render targets at `width` x `height`.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        self.gpu.wait_idle();
        self.targets = None;
        let extent = vk::Extent2D { width, height };
        self.targets = Some(Targets::new(&self.gpu, &self.passes, &self.gbuffer_sampler, extent)?);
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

    /// Records one frame into its slot's command buffer: per enabled level,
    /// the three passes; or, for the floor, the enabled levels' tubes alone.
    fn record(&mut self, slot: usize, camera: &Camera, settings: &Settings, kind: FrameKind) -> usize {
        let gpu = &self.gpu;
        let targets = self.targets.as_ref().expect("resize() before rendering");
        let extent = targets.extent;
        let mut uniform = camera.uniform(extent.width as f32 / extent.height as f32);
        if settings.aligned_directions {
            uniform.direction_scale = [extent.width as f32 * 0.5, extent.height as f32 * 0.5];
        }
        let offset = slot as u64 * self.camera_stride;
        self.camera.write(offset as usize, bytemuck::bytes_of(&uniform));

        let frame = &mut self.frames[slot];
        let cmd = frame.cmd;
        frame.timestamps.begin(cmd);
        let neighbourhood = settings.neighbourhood_params(extent);
        let [gfb, nfb, sfb, ofb] = targets.framebuffers.map(|handle| Framebuffer { handle, extent });
        let enabled: Vec<(vk::DescriptorSet, &Mesh, usize)> = (0..self.levels.len())
            .filter(|&i| settings.enabled.get(i).copied().unwrap_or(false))
            .map(|i| (self.levels[i].set, &self.levels[i].mesh, i))
            .collect();
        let triangles = enabled.iter().map(|(_, m, _)| m.index_count as usize / 3).sum();
        let camera_offset = offset as u32;
        let p = &self.passes;
        match (kind, settings.mode) {
            (FrameKind::Floor, _) => {
                p.floor.record(cmd, p.sweep.clearing, p.geometry.objects.layout, sfb, camera_offset, &enabled);
                frame.timestamps.mark(cmd, "floor".to_string());
            }
            (FrameKind::Thesis, Mode::Fused) => {
                p.geometry.record(gpu, cmd, gfb, camera_offset, &enabled);
                frame.timestamps.mark(cmd, "fused/geometry".to_string());
                let sweep = settings.fused_sweep_params(extent, camera.zoom);
                if settings.post == Post::Compute {
                    use vk::ImageLayout as L;
                    targets.clear_for_compute(cmd, settings.background);
                    targets.neighbourhood.transition(cmd, L::UNDEFINED, L::GENERAL);
                    let n = bytemuck::bytes_of(&neighbourhood);
                    p.compute_neighbourhood_fused.dispatch(cmd, targets.compute_sets[0], n, extent);
                    frame.timestamps.mark(cmd, "fused/neighbourhood".to_string());
                    targets.neighbourhood.transition(cmd, L::GENERAL, L::SHADER_READ_ONLY_OPTIMAL);
                    p.compute_sweep_fused.dispatch(cmd, targets.compute_sets[2], bytemuck::bytes_of(&sweep), extent);
                    frame.timestamps.mark(cmd, "fused/sweep".to_string());
                    targets.color.transition(cmd, L::GENERAL, L::COLOR_ATTACHMENT_OPTIMAL);
                } else {
                    p.neighbourhood_fused.record(gpu, cmd, nfb, targets.neighbourhood_set, &neighbourhood);
                    frame.timestamps.mark(cmd, "fused/neighbourhood".to_string());
                    let clear = Some(settings.background);
                    p.sweep_fused.record(gpu, cmd, sfb, targets.sweep_set, Some(bytemuck::bytes_of(&sweep)), clear);
                    frame.timestamps.mark(cmd, "fused/sweep".to_string());
                }
            }
            (FrameKind::Thesis, Mode::Thesis) => {
                let global = settings.ssao && settings.ssao_global;
                if global {
                    p.geometry.record(gpu, cmd, ofb, camera_offset, &enabled);
                    frame.timestamps.mark(cmd, "occluders/geometry".to_string());
                }
                let set = if global { targets.neighbourhood_global_set } else { targets.neighbourhood_set };
                let compute = settings.post == Post::Compute;
                if compute {
                    targets.clear_for_compute(cmd, settings.background);
                }
                for (n, &level) in enabled.iter().enumerate() {
                    let name = |pass: &str| format!("level{}/{pass}", level.2 + 1);
                    p.geometry.record(gpu, cmd, gfb, camera_offset, &[level]);
                    frame.timestamps.mark(cmd, name("geometry"));
                    let sweep = settings.sweep_params(extent, level.2, camera.zoom);
                    if compute {
                        use vk::ImageLayout as L;
                        let image = &targets.neighbourhood;
                        image.transition(cmd, L::UNDEFINED, L::GENERAL);
                        let set = targets.compute_sets[global as usize];
                        p.compute_neighbourhood.dispatch(cmd, set, bytemuck::bytes_of(&neighbourhood), extent);
                        frame.timestamps.mark(cmd, name("neighbourhood"));
                        image.transition(cmd, L::GENERAL, L::SHADER_READ_ONLY_OPTIMAL);
                        p.compute_sweep.dispatch(cmd, targets.compute_sets[2], bytemuck::bytes_of(&sweep), extent);
                        frame.timestamps.mark(cmd, name("sweep"));
                        // The next level's sweep reads what this one wrote.
                        targets.color.transition(cmd, L::GENERAL, L::GENERAL);
                        targets.compute_depth.transition(cmd, L::GENERAL, L::GENERAL);
                        continue;
                    }
                    p.neighbourhood.record(gpu, cmd, nfb, set, &neighbourhood);
                    frame.timestamps.mark(cmd, name("neighbourhood"));
                    let clear = (n == 0).then_some(settings.background);
                    p.sweep.record(gpu, cmd, sfb, targets.sweep_set, Some(bytemuck::bytes_of(&sweep)), clear);
                    frame.timestamps.mark(cmd, name("sweep"));
                }
                if compute {
                    use vk::ImageLayout as L;
                    targets.color.transition(cmd, L::GENERAL, L::COLOR_ATTACHMENT_OPTIMAL);
                } else if enabled.is_empty() {
                    p.sweep.record(gpu, cmd, sfb, targets.sweep_set, None, Some(settings.background));
                }
            }
        }
        triangles
    }

    /// Renders one frame offscreen and waits for it.
    pub fn render(&mut self, camera: &Camera, settings: &Settings) -> Result<FrameReport> {
        self.submit(camera, settings, FrameKind::Thesis)
    }

    /// Draws only the enabled levels' tubes, with a trivial shader into the
    /// final image: what the geometry alone costs.
    pub fn render_floor(&mut self, camera: &Camera, settings: &Settings) -> Result<FrameReport> {
        self.submit(camera, settings, FrameKind::Floor)
    }

    fn submit(&mut self, camera: &Camera, settings: &Settings, kind: FrameKind) -> Result<FrameReport> {
        let slot = self.frame % FRAMES_IN_FLIGHT;
        self.record_and_submit(camera, settings, kind, |_, _| Ok(()), FrameSync::default())?;
        Ok(self.finish(slot)?.expect("a frame was just submitted"))
    }

    /// Waits for the slot's fence and reads back its frame, if one is pending.
    fn finish(&mut self, slot: usize) -> Result<Option<FrameReport>> {
        let frame = &mut self.frames[slot];
        unsafe { self.gpu.device.wait_for_fences(&[frame.fence], true, u64::MAX) }.vk("vkWaitForFences")?;
        let Some((submitted, triangles)) = frame.pending.take() else {
            return Ok(None);
        };
        let wall_ms = submitted.elapsed().as_secs_f64() * 1e3;
        let (passes, gpu_ms) = frame.timestamps.read()?;
        Ok(Some(FrameReport { passes, gpu_ms, wall_ms, triangles }))
    }

    /// Waits until the slot the next frame records into is free, and
    /// returns what was measured of the frame that used it last (None the
    /// first time). Its `wall_ms` runs from that frame's submission until now.
    pub fn wait_next_slot(&mut self) -> Result<Option<FrameReport>> {
        self.finish(self.frame % FRAMES_IN_FLIGHT)
    }

    /// Records a frame, then `after` into the same command buffer (a
    /// window's blit and panel, with the final image in
    /// COLOR_ATTACHMENT_OPTIMAL), and submits it with `sync` without
    /// waiting for it: up to `FRAMES_IN_FLIGHT` frames run at once. Call
    /// `wait_next_slot` first to get the measurements of the frame the
    /// slot held, or they are dropped.
    pub fn render_async(
        &mut self,
        camera: &Camera,
        settings: &Settings,
        after: impl FnOnce(vk::CommandBuffer, &Targets) -> Result<()>,
        sync: FrameSync,
    ) -> Result<()> {
        self.record_and_submit(camera, settings, FrameKind::Thesis, after, sync)
    }

    fn record_and_submit(
        &mut self,
        camera: &Camera,
        settings: &Settings,
        kind: FrameKind,
        after: impl FnOnce(vk::CommandBuffer, &Targets) -> Result<()>,
        sync: FrameSync,
    ) -> Result<()> {
        let slot = self.frame % FRAMES_IN_FLIGHT;
        self.finish(slot)?;
        self.frame += 1;
        let (cmd, fence) = (self.frames[slot].cmd, self.frames[slot].fence);
        let device = &self.gpu.device;
        unsafe {
            device.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty()).vk("vkResetCommandBuffer")?;
            device
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .vk("vkBeginCommandBuffer")?;
        }
        let triangles = self.record(slot, camera, settings, kind);
        after(cmd, self.targets())?;
        let device = &self.gpu.device;
        unsafe {
            device.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
            // Reset only now: a failure above leaves the fence signalled for the next wait.
            device.reset_fences(&[fence]).vk("vkResetFences")?;
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default()
                .command_buffers(&cmds)
                .wait_semaphores(sync.wait)
                .wait_dst_stage_mask(sync.wait_stages)
                .signal_semaphores(sync.signal)];
            let submitted = Instant::now();
            device.queue_submit(self.gpu.queue, &submit, fence).vk("vkQueueSubmit")?;
            self.frames[slot].pending = Some((submitted, triangles));
        }
        Ok(())
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        for f in &self.frames {
            unsafe { self.gpu.device.destroy_fence(f.fence, None) };
            self.gpu.free_command_buffer(f.cmd);
        }
    }
}
