//! Occlusion culling of the geometry pass. Its spans are drawn in depth
//! slabs, nearest first, by the mean distance from the eye of their
//! chunks (`OCCLUSION_CHUNK` segments each), the slabs' bounds put where
//! they hold as many of a sample of the spans each (`slab_bounds`).
//! Before each slab but the first, occlusion_tiles.comp takes the largest
//! depth of every 16 x 16 tile of what is drawn so far, and
//! occlusion_cull.comp keeps a span of the slab only where, for some
//! chunk's box, some tile the box covers holds nothing nearer than the
//! box: each draw's instances become the spans kept
//! (`Batch::culled_draws`, `Batch::culled_spans`). A span left out has no
//! fragment that would pass the depth test, so the picture is the one
//! drawn without culling, but where two tubes' depths tie exactly and the
//! order decides.
//!
//! Dense bundles and large tractograms, whose inner fibers hide behind
//! the outer ones, draw a fraction of their tubes (docs/BENCHMARKS.md).

use std::sync::Arc;

use ash::vk;
use glam::Mat4;
use gpu_allocator::MemoryLocation;

use super::record::memory_barrier;
use super::targets::{Target, Targets};
use super::tubes::GpuTubes;
use crate::error::{Error, Result};
use crate::gpu::pipeline::{self, Descriptor, DescriptorSet};
use crate::gpu::{Buffer, Gpu, Owned};
use crate::passes::Layout;
use crate::settings::Tubes;
use crate::shaders::interface::{CameraUniform, OcclusionParams, OCCLUSION, OCCLUSION_TILE};
use crate::shaders::{reflect, Shaders};

/// The depth slabs a geometry pass is drawn in.
pub const SLABS: u32 = 8;

/// How many tube radii a tube's vertices lie from its points at most, by
/// kind of tube: a sided tube's mitred corners slide along their segment
/// by up to 4 radii (`MITRE_LIMIT` in tube.glsl and src/fibers/tubes.rs),
/// sqrt(1 + 4^2) radii from the point; a round tube's capsule is a radius
/// from its segment.
const REACH: [f32; 2] = [4.124, 1.0];

/// The invocations of a workgroup of the occlusion shaders.
const GROUP: u32 = 64;

/// The most spans one culling dispatch tests: as many groups as every
/// device allows (maxComputeWorkGroupCount[0] is at least 65,535).
const DISPATCH_SPANS: u32 = 65_535 * GROUP;

pub(crate) struct Occlusion {
    layout: Layout,
    tiles: Owned<vk::Pipeline>,
    cull: Owned<vk::Pipeline>,
    /// Made for the scene's batches and the targets' size, on the first
    /// frame that culls; dropped when either changes.
    bound: Option<Bound>,
}

/// What binds the scene's buffers and the targets' depth.
struct Bound {
    /// The largest depth of each tile.
    _tiles: Buffer,
    extent: vk::Extent2D,
    wide: u32,
    high: u32,
    /// Per batch, per kind of tube.
    sets: Vec<[DescriptorSet; 2]>,
}

impl Occlusion {
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders) -> Result<Occlusion> {
        let layout = Layout::new(gpu, &OCCLUSION, true)?;
        let pipeline = |name: &str| -> Result<Owned<vk::Pipeline>> {
            let spirv = shaders.get(name);
            reflect::check(name, spirv, &OCCLUSION).map_err(Error::Shader)?;
            let module = pipeline::shader_module(gpu, name, spirv)?;
            pipeline::compute_pipeline(gpu, name, &module, *layout.pipeline, &[])
        };
        let (tiles, cull) = (pipeline("occlusion_tiles.comp")?, pipeline("occlusion_cull.comp")?);
        Ok(Occlusion { layout, tiles, cull, bound: None })
    }

    /// Forgets the sets: the scene's buffers or the targets changed. No
    /// frame may be using them.
    pub fn unbind(&mut self) {
        self.bound = None;
    }

    /// Makes the sets for `tubes` and the depth of `targets`, unless made.
    pub fn bind(
        &mut self,
        gpu: &Arc<Gpu>,
        tubes: &GpuTubes,
        targets: &mut Targets,
        (camera, sampler): (vk::Buffer, vk::Sampler),
    ) -> Result<()> {
        if self.bound.is_some() {
            return Ok(());
        }
        let extent = targets.extent;
        let (wide, high) = (extent.width.div_ceil(OCCLUSION_TILE), extent.height.div_ceil(OCCLUSION_TILE));
        let bytes = 4 * wide as u64 * high as u64;
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let tiles = Buffer::new(gpu, "occlusion tiles", bytes, usage, MemoryLocation::GpuOnly)?;
        let depth = *targets.image(Target::GBufferDepth)?.view;
        let mut sets = Vec::with_capacity(tubes.batches.len());
        for (b, batch) in tubes.batches.iter().enumerate() {
            let set = |kind: Tubes| {
                let k = kind as usize;
                let descriptors = [
                    Descriptor::Uniform(camera, std::mem::size_of::<CameraUniform>() as u64),
                    Descriptor::Sampled(depth, sampler),
                    Descriptor::Buffer(*batch.spans.buffer),
                    Descriptor::Buffer(*batch.chunks.buffer),
                    Descriptor::Buffer(*batch.span_chunks.buffer),
                    Descriptor::Buffer(*batch.draws[k].buffer),
                    Descriptor::Buffer(*tiles.buffer),
                    Descriptor::Buffer(*batch.culled_draws[k].buffer),
                    Descriptor::Buffer(*batch.culled_spans.buffer),
                ];
                let name = format!("batch{b} {kind:?} occlusion");
                DescriptorSet::new(gpu, &name, *self.layout.set, &self.layout.types, &descriptors)
            };
            sets.push([set(Tubes::Sided)?, set(Tubes::Round)?]);
        }
        self.bound = Some(Bound { _tiles: tiles, extent, wide, high, sets });
        Ok(())
    }

    /// Records the tiles' depths from the geometry pass's depth (sampled
    /// by compute shaders), after the culling before read and wrote the
    /// tiles, then a barrier before the culling reads them. Outside a
    /// render pass; returns the barriers recorded.
    pub fn record_tiles(&self, gpu: &Gpu, cmd: vk::CommandBuffer, camera_offset: u32) -> usize {
        let bound = self.bound.as_ref().expect("bind() before recording");
        let stage = vk::PipelineStageFlags::COMPUTE_SHADER;
        memory_barrier(gpu, cmd, (stage, vk::AccessFlags::SHADER_WRITE), (stage, vk::AccessFlags::SHADER_WRITE));
        let push = OcclusionParams { tiles_wide: bound.wide, tiles_high: bound.high, ..bytemuck::Zeroable::zeroed() };
        let tiles = bound.wide * bound.high;
        let compute = vk::PipelineBindPoint::COMPUTE;
        let d = &gpu.device;
        // SAFETY: `cmd` is recording outside a render pass; the set binds the tiles and the depth (in
        // SHADER_READ_ONLY_OPTIMAL, transitioned by the caller), which live until the frame's fence.
        unsafe {
            d.cmd_bind_pipeline(cmd, compute, *self.tiles);
            d.cmd_bind_descriptor_sets(
                cmd,
                compute,
                *self.layout.pipeline,
                0,
                &[bound.sets[0][0].set],
                &[camera_offset],
            );
            d.cmd_push_constants(cmd, *self.layout.pipeline, self.layout.push_stages, 0, bytemuck::bytes_of(&push));
            d.cmd_dispatch(cmd, tiles.div_ceil(GROUP), 1, 1);
        }
        memory_barrier(gpu, cmd, (stage, vk::AccessFlags::SHADER_WRITE), (stage, vk::AccessFlags::SHADER_READ));
        2
    }

    /// The distances from the eye (`model_view`) that bound the slabs of
    /// the spans of `levels`: `SLABS + 1` of them, so that each slab holds
    /// as many of the sampled spans, the first and the last open-ended.
    /// Without samples, the first slab holds every span.
    pub fn slab_bounds(tubes: &GpuTubes, levels: &[usize], model_view: Mat4) -> [f32; SLABS as usize + 1] {
        let samples = levels.iter().filter_map(|&l| tubes.level_samples.get(l)).flatten();
        let mut distances: Vec<f32> = samples.map(|&c| -model_view.transform_point3(c).z).collect();
        distances.sort_unstable_by(f32::total_cmp);
        let mut bounds = [f32::MAX; SLABS as usize + 1];
        bounds[0] = f32::MIN;
        for (s, bound) in bounds.iter_mut().enumerate().take(SLABS as usize).skip(1) {
            *bound = distances.get(s * distances.len() / SLABS as usize).copied().unwrap_or(f32::MAX);
        }
        bounds
    }

    /// Records the culling of slab `slab` (its bounds `slab_bounds`) of the spans of `levels`: each
    /// batch's draws of `kind` without instances, then the spans of the
    /// slab kept added to them, then a barrier before the draws read them.
    /// The previous slab's draws must be recorded (this waits for them).
    /// Outside a render pass; returns the barriers recorded.
    pub fn record_cull(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        (tubes, kind, levels): (&GpuTubes, Tubes, &[usize]),
        (slab, bounds): (u32, (f32, f32)),
        camera_offset: u32,
    ) -> usize {
        use vk::{AccessFlags as A, PipelineStageFlags as P};
        let bound = self.bound.as_ref().expect("bind() before recording");
        let k = kind as usize;
        // The draws of the slab before read, and its culling wrote, what is rewritten now.
        let readers = P::DRAW_INDIRECT | P::VERTEX_SHADER | P::COMPUTE_SHADER;
        let rewriters = (P::TRANSFER | P::COMPUTE_SHADER, A::TRANSFER_WRITE | A::SHADER_WRITE);
        memory_barrier(gpu, cmd, (readers, A::SHADER_WRITE), rewriters);
        let d = &gpu.device;
        for batch in &tubes.batches {
            let region = [vk::BufferCopy { src_offset: 0, dst_offset: 0, size: batch.culled_draws[k].size() }];
            // SAFETY: `cmd` is recording outside a render pass; both buffers hold the batch's draws of
            // `kind` and live until the frame's fence.
            unsafe { d.cmd_copy_buffer(cmd, *batch.zeroed[k].buffer, *batch.culled_draws[k].buffer, &region) };
        }
        memory_barrier(
            gpu,
            cmd,
            (P::TRANSFER, A::TRANSFER_WRITE),
            (P::COMPUTE_SHADER, A::SHADER_READ | A::SHADER_WRITE),
        );
        let compute = vk::PipelineBindPoint::COMPUTE;
        // SAFETY: as above; the pipeline and its layout are this struct's.
        unsafe { d.cmd_bind_pipeline(cmd, compute, *self.cull) };
        for (batch, sets) in tubes.batches.iter().zip(&bound.sets) {
            // SAFETY: the set binds the batch's buffers, which live until the frame's fence.
            unsafe {
                d.cmd_bind_descriptor_sets(cmd, compute, *self.layout.pipeline, 0, &[sets[k].set], &[camera_offset])
            };
            for &level in levels {
                let (Some(spans), Some(draws)) = (batch.span_ranges.get(level), batch.levels[k].get(level)) else {
                    continue;
                };
                for first in spans.clone().step_by(DISPATCH_SPANS as usize) {
                    let push = OcclusionParams {
                        first_span: first,
                        span_count: DISPATCH_SPANS.min(spans.end - first),
                        first_draw: draws.start,
                        draw_count: draws.len() as u32,
                        nearest: bounds.0,
                        farthest: bounds.1,
                        tested: (slab > 0) as u32,
                        reach: REACH[k],
                        tiles_wide: bound.wide,
                        tiles_high: bound.high,
                        width: bound.extent.width,
                        height: bound.extent.height,
                    };
                    // SAFETY: the push constants are the interface's block.
                    unsafe {
                        d.cmd_push_constants(
                            cmd,
                            *self.layout.pipeline,
                            self.layout.push_stages,
                            0,
                            bytemuck::bytes_of(&push),
                        );
                        d.cmd_dispatch(cmd, push.span_count.div_ceil(GROUP), 1, 1);
                    }
                }
            }
        }
        let (draws, reads) = (P::DRAW_INDIRECT | P::VERTEX_SHADER, A::INDIRECT_COMMAND_READ | A::SHADER_READ);
        memory_barrier(gpu, cmd, (P::COMPUTE_SHADER, A::SHADER_WRITE), (draws, reads));
        3
    }
}
