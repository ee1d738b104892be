//! The scene's fibers on the GPU, for the tube passes to pull their
//! vertices from (shaders-glsl/tube.glsl): each fiber's points once, 16
//! bytes a point, in batches that each fit one storage-buffer binding; per
//! batch a table of where each fiber starts (its spans), sorted by level
//! and then by length, so that the fibers of one level and one length are
//! one instanced draw (an instance a fiber) of one index pattern that
//! serves every fiber. A draw per fiber would cost lavapipe about 3 KB of
//! host memory each until the frame ends (3 GB for a million fibers); this
//! makes a few hundred draws a level. New thresholds rewrite the spans and
//! the draws, never the points. Occlusion culling (occlusion.rs) gets a
//! box per `OCCLUSION_CHUNK` segments (2 bytes a point) and, per span,
//! the draws it rewrites with the spans it keeps.

use std::ops::Range;
use std::sync::Arc;

use ash::vk;
use glam::Vec3;
use gpu_allocator::MemoryLocation;

use crate::error::{Error, Result};
use crate::fibers::tubes::{self, FiberSpan, TubePoint};
use crate::gpu::pipeline::{self, Descriptor, DescriptorSet};
use crate::gpu::{Buffer, Gpu};
use crate::passes::Layout;
use crate::progress::Step;
use crate::scene::Scene;
use crate::settings::Tubes;
use crate::shaders::interface::{
    ChunkBound, ChunkRange, DrawCommand, ProbeParams, ProbeVertex, OCCLUSION_CHUNK, TUBE_PROBE,
};
use crate::shaders::{reflect, Shaders};

/// A span of a batch as `set_levels` sorts them (by level, then length).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
struct Entry {
    level: u32,
    points: u32,
    first: u32,
    fiber: u32,
    /// The chunks of its segments.
    chunks: (u32, u32),
}

/// The runs of equal level and length in sorted `order`: (start, length).
fn runs(order: &[Entry]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut start = 0;
    std::iter::from_fn(move || {
        if start == order.len() {
            return None;
        }
        let key = (order[start].level, order[start].points);
        let len = order[start..].iter().take_while(|e| (e.level, e.points) == key).count();
        let run = (start, len);
        start += len;
        Some(run)
    })
}

/// The most bytes of points one batch holds, whatever the device allows.
const MAX_BATCH_BYTES: u64 = 1 << 30;

/// The most triangles one draw holds, so that a CPU device's geometry
/// pass can be split between draws (`CPU_PASS_TRIANGLES`).
const MAX_DRAW_TRIANGLES: u64 = 1 << 19;

/// The most points one instance draws: a longer tube is drawn in splits
/// of this many, each overlapping the next by a point (the caps between
/// them are inside the tube), so that neither the index pattern nor one
/// instance grows with the longest fiber (8 (n - 1) + 4 triangles a piece:
/// about `MAX_DRAW_TRIANGLES`).
const PIECE_POINTS: u32 = 1 << 16;

/// The draws of a tube piece of `n` points: (first point, points).
fn splits(n: u32) -> impl Iterator<Item = (u32, u32)> {
    (0..n.saturating_sub(1)).step_by(PIECE_POINTS as usize - 1).map(move |start| (start, PIECE_POINTS.min(n - start)))
}

/// Fibers whose points share one storage buffer.
pub(crate) struct Batch {
    pub points: Buffer,
    /// Each fiber's points in `points`, by level and length (`slots`).
    pub spans: Buffer,
    /// The scene's index of each fiber in `points`, in order.
    fibers: Vec<u32>,
    /// The points of each of their tubes' pieces, in order (the scene's
    /// `TubeSize::pieces` of each fiber).
    lengths: Vec<u32>,
    /// The scene's index of the fiber of each span (a fiber in pieces, or
    /// in splits, has a span each), and the span's points.
    slots: Vec<(u32, u32)>,
    /// Per kind of tube (`Tubes as usize`): one instanced draw per level
    /// and length (of at most `MAX_DRAW_TRIANGLES`), each level's together.
    pub draws: [Buffer; 2],
    /// The same draws without instances, which occlusion culling copies
    /// into `culled_draws` and adds the instances it keeps to
    /// (src/frame/occlusion.rs).
    pub zeroed: [Buffer; 2],
    pub culled_draws: [Buffer; 2],
    /// The spans occlusion culling keeps, at their draws' first instances.
    pub culled_spans: Buffer,
    /// The box of each chunk of `OCCLUSION_CHUNK` segments of each piece
    /// of `lengths`, in order.
    pub chunks: Buffer,
    /// The chunks of each span, in the order of `spans`.
    pub span_chunks: Buffer,
    /// Each level's range of spans.
    pub span_ranges: Vec<Range<u32>>,
    /// The triangles of each draw.
    triangles: [Vec<u64>; 2],
    /// Each level's range of `draws`.
    pub levels: [Vec<Range<u32>>; 2],
}

pub(crate) struct GpuTubes {
    /// The scene model uploaded.
    pub model: u64,
    pub batches: Vec<Batch>,
    /// The index pattern of each kind of tube (`Tubes as usize`).
    patterns: [Buffer; 2],
    /// Up to `SAMPLES` pieces' fibers and the mean of their chunks'
    /// centres, evenly through the scene: where occlusion culling puts
    /// its slabs' bounds.
    samples: Vec<(u32, Vec3)>,
    /// The same centres, by level (`set_levels`).
    pub level_samples: Vec<Vec<Vec3>>,
}

/// The most pieces `GpuTubes::samples` holds.
const SAMPLES: usize = 16384;

impl GpuTubes {
    /// Uploads the scene's points, staged in bounded chunks, and its
    /// levels' draws.
    pub fn new(gpu: &Arc<Gpu>, scene: &Scene) -> Result<GpuTubes> {
        let size = std::mem::size_of::<TubePoint>() as u64;
        let per_batch = (gpu.info.max_storage_buffer_range.min(MAX_BATCH_BYTES) / size) as u32;
        let fibers = &scene.fibers;
        let mut groups: Vec<Vec<u32>> = Vec::new();
        let mut in_batch = u32::MAX;
        let mut longest = 2;
        for (i, size) in scene.tubes.iter().enumerate() {
            let n = size.points;
            if n == 0 {
                continue;
            }
            if n > per_batch {
                return Err(Error::NoDevice(format!(
                    "fiber {i} has {n} points, more than the {per_batch} one storage buffer holds on this device"
                )));
            }
            if groups.is_empty() || in_batch + n > per_batch {
                groups.push(Vec::new());
                in_batch = 0;
            }
            groups.last_mut().expect("pushed above").push(i as u32);
            in_batch += n;
        }
        use vk::BufferUsageFlags as B;
        let mut batches = Vec::with_capacity(groups.len());
        let mut scratch: Vec<TubePoint> = Vec::new();
        let mut lines = (Vec::new(), Vec::new());
        let total: u64 = scene.tubes.iter().map(|t| t.points as u64).sum();
        let step = Step::start(&format!("uploading {total} points"), Some(total));
        let mut uploaded = 0u64;
        let pieces: usize = scene.tubes.iter().map(|t| t.pieces as usize).sum();
        let (stride, mut sampled, mut samples) = (pieces.div_ceil(SAMPLES).max(1), 0, Vec::new());
        for (b, group) in groups.into_iter().enumerate() {
            let name = |what: &str| format!("batch{b} {what}");
            let points: u64 = group.iter().map(|&f| scene.tubes[f as usize].points as u64).sum();
            let mut upload = Buffer::upload(gpu, &name("points"), points * size, B::STORAGE_BUFFER)?;
            // At most a chunk per OCCLUSION_CHUNK points and one more per piece.
            let most_chunks: u64 = group
                .iter()
                .map(|&f| (scene.tubes[f as usize].points / OCCLUSION_CHUNK + scene.tubes[f as usize].pieces) as u64)
                .sum();
            let chunk_bytes = most_chunks.max(1) * std::mem::size_of::<ChunkBound>() as u64;
            let mut chunks = Buffer::upload(gpu, &name("chunk bounds"), chunk_bytes, B::STORAGE_BUFFER)?;
            let (mut lengths, mut piece, mut bounds) = (Vec::new(), Vec::new(), Vec::new());
            for &f in &group {
                scratch.clear();
                let fiber = fibers.fiber(f as usize);
                let lines = (&mut lines.0, &mut lines.1);
                uploaded += tubes::push_points(fiber, scene.lod_mm, &scene.cut, lines, &mut piece, &mut scratch) as u64;
                longest = piece.iter().fold(longest, |l, &n| l.max(n.min(PIECE_POINTS)));
                lengths.extend_from_slice(&piece);
                bounds.clear();
                let mut at = 0;
                for &n in &piece {
                    let first = bounds.len();
                    bounds.extend(chunk_ranges(n).map(|(start, end)| bound(&scratch[at + start..=at + end])));
                    let centres = bounds[first..].iter().map(|b| Vec3::from_slice(&b.centre[..3]));
                    if sampled % stride == 0 && bounds.len() > first {
                        samples.push((f, centres.sum::<Vec3>() / (bounds.len() - first) as f32));
                    }
                    sampled += 1;
                    at += n as usize;
                }
                chunks.push(bytemuck::cast_slice(&bounds))?;
                upload.push(bytemuck::cast_slice(&scratch))?;
                if f % 4096 == 0 {
                    step.set(uploaded);
                }
            }
            let points = upload.finish()?;
            let spans: u64 = lengths.iter().map(|&n| splits(n).count() as u64).sum();
            let gpu_only =
                |what: &str, bytes: u64, usage| Buffer::new(gpu, &name(what), bytes, usage, MemoryLocation::GpuOnly);
            let span_bytes = spans * std::mem::size_of::<FiberSpan>() as u64;
            let range_bytes = spans * std::mem::size_of::<ChunkRange>() as u64;
            let empty = || Buffer::new(gpu, &name("draws"), 4, B::INDIRECT_BUFFER, MemoryLocation::CpuToGpu);
            batches.push(Batch {
                points,
                spans: gpu_only("fiber spans", span_bytes, B::STORAGE_BUFFER | B::TRANSFER_DST)?,
                fibers: group,
                lengths,
                slots: Vec::new(),
                draws: [empty()?, empty()?],
                zeroed: [empty()?, empty()?],
                culled_draws: [empty()?, empty()?],
                culled_spans: gpu_only("culled fiber spans", span_bytes, B::STORAGE_BUFFER)?,
                chunks: chunks.finish()?,
                span_chunks: gpu_only("span chunks", range_bytes, B::STORAGE_BUFFER | B::TRANSFER_DST)?,
                span_ranges: Vec::new(),
                triangles: Default::default(),
                levels: Default::default(),
            });
        }
        step.finish();
        let pattern =
            |name, indices: Vec<u32>| Buffer::with_data(gpu, name, bytemuck::cast_slice(&indices), B::INDEX_BUFFER);
        let patterns = [
            pattern("tube index pattern", tubes::index_pattern(longest))?,
            pattern("round tube index pattern", tubes::round_index_pattern(longest))?,
        ];
        let mut gpu_tubes = GpuTubes { model: scene.model(), batches, patterns, samples, level_samples: Vec::new() };
        gpu_tubes.set_levels(gpu, scene)?;
        Ok(gpu_tubes)
    }

    /// Bytes of every buffer here.
    pub fn bytes(&self) -> u64 {
        let batches: u64 = self
            .batches
            .iter()
            .map(|b| {
                let draws: u64 = b.draws.iter().chain(&b.zeroed).chain(&b.culled_draws).map(Buffer::size).sum();
                b.points.size()
                    + b.spans.size()
                    + b.culled_spans.size()
                    + b.chunks.size()
                    + b.span_chunks.size()
                    + draws
            })
            .sum();
        batches + self.patterns.iter().map(Buffer::size).sum::<u64>()
    }

    /// Rewrites the spans and draws for the scene's levels. No frame may
    /// be using them.
    pub fn set_levels(&mut self, gpu: &Arc<Gpu>, scene: &Scene) -> Result<()> {
        use vk::BufferUsageFlags as B;
        self.level_samples = vec![Vec::new(); scene.levels.len()];
        for &(fiber, centre) in &self.samples {
            if let Some(samples) = self.level_samples.get_mut(scene.level_of(fiber as usize)) {
                samples.push(centre);
            }
        }
        for (b, batch) in self.batches.iter_mut().enumerate() {
            // Sorted: each run of one level and one length is one draw.
            let (mut first, mut chunk, mut lengths) = (0, 0, batch.lengths.iter());
            let mut order: Vec<Entry> = Vec::with_capacity(batch.lengths.len());
            for &fiber in &batch.fibers {
                let level = scene.level_of(fiber as usize) as u32;
                for &n in lengths.by_ref().take(scene.tubes[fiber as usize].pieces as usize) {
                    order.extend(splits(n).map(|(start, points)| {
                        let (at, count) = span_chunks(start, points);
                        Entry { level, points, first: first + start, fiber, chunks: (chunk + at, count) }
                    }));
                    first += n;
                    chunk += chunk_ranges(n).count() as u32;
                }
            }
            order.sort_unstable();
            let spans: Vec<FiberSpan> = order.iter().map(|e| FiberSpan { first: e.first, count: e.points }).collect();
            batch.spans.write_staged(gpu, bytemuck::cast_slice(&spans))?;
            let chunks: Vec<ChunkRange> =
                order.iter().map(|e| ChunkRange { first: e.chunks.0, count: e.chunks.1 }).collect();
            batch.span_chunks.write_staged(gpu, bytemuck::cast_slice(&chunks))?;
            batch.slots = order.iter().map(|e| (e.fiber, e.points)).collect();
            batch.span_ranges = vec![0..0; scene.levels.len()];
            for (level, range) in batch.span_ranges.iter_mut().enumerate() {
                let start = order.partition_point(|e| (e.level as usize) < level) as u32;
                *range = start..order.partition_point(|e| (e.level as usize) <= level) as u32;
            }
            for kind in [Tubes::Sided, Tubes::Round] {
                let k = kind as usize;
                let (draws, triangles) = draws(&order, kind, scene.levels.len(), &mut batch.levels[k]);
                batch.triangles[k] = triangles;
                let bytes = (draws.len() * std::mem::size_of::<DrawCommand>()) as u64;
                let name = |what: &str| format!("batch{b} {kind:?} {what}");
                let host = |what: &str, usage| Buffer::new(gpu, &name(what), bytes, usage, MemoryLocation::CpuToGpu);
                batch.draws[k] = host("draws", B::INDIRECT_BUFFER | B::STORAGE_BUFFER)?;
                batch.draws[k].write(0, bytemuck::cast_slice(&draws));
                let zeroed: Vec<DrawCommand> = draws.iter().map(|d| DrawCommand { instance_count: 0, ..*d }).collect();
                batch.zeroed[k] = host("zeroed draws", B::TRANSFER_SRC)?;
                batch.zeroed[k].write(0, bytemuck::cast_slice(&zeroed));
                let usage = B::INDIRECT_BUFFER | B::STORAGE_BUFFER | B::TRANSFER_DST;
                batch.culled_draws[k] = Buffer::new(gpu, &name("culled draws"), bytes, usage, MemoryLocation::GpuOnly)?;
            }
        }
        Ok(())
    }

    /// Binds the index pattern of `kind`; for every tube draw of a render pass.
    pub fn bind(&self, gpu: &Gpu, cmd: vk::CommandBuffer, kind: Tubes) {
        let pattern = &self.patterns[kind as usize];
        // SAFETY: `cmd` is recording; the pattern lives until the frame's fence.
        unsafe { gpu.device.cmd_bind_index_buffer(cmd, *pattern.buffer, 0, vk::IndexType::UINT32) };
    }

    /// The level's draws of one batch in groups of at most `most` triangles
    /// each (a draw larger than that alone), with their triangles.
    pub fn groups(&self, kind: Tubes, batch: usize, level: usize, most: u64) -> Vec<(Range<u32>, u64)> {
        let (batch, k) = (&self.batches[batch], kind as usize);
        let Some(range) = batch.levels[k].get(level).filter(|r| !r.is_empty()) else { return Vec::new() };
        let mut groups: Vec<(Range<u32>, u64)> = Vec::new();
        for d in range.clone() {
            let t = batch.triangles[k][d as usize];
            match groups.last_mut() {
                Some((r, sum)) if *sum + t <= most => {
                    r.end = d + 1;
                    *sum += t;
                }
                _ => groups.push((d..d + 1, t)),
            }
        }
        groups
    }

    /// Draws `range` of one batch's draws (with `culled`, as occlusion
    /// culling left them); the pipeline, the batch's set for the level and
    /// the index pattern are bound.
    pub fn draw(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        kind: Tubes,
        (batch, culled): (usize, bool),
        range: Range<u32>,
    ) {
        let batch = &self.batches[batch];
        let draws = if culled { &batch.culled_draws[kind as usize] } else { &batch.draws[kind as usize] };
        if range.is_empty() {
            return;
        }
        let stride = std::mem::size_of::<DrawCommand>() as u32;
        // SAFETY: `cmd` is inside a tube pass's render pass; the draws are within the buffer, which
        // lives until the frame's fence (the renderer waits before rewriting or dropping it).
        unsafe {
            gpu.device.cmd_draw_indexed_indirect(
                cmd,
                *draws.buffer,
                (range.start * stride) as u64,
                range.end - range.start,
                stride,
            )
        };
    }
}

/// The draws of `kind` of sorted `order` (each run of one level and one length is one draw of at
/// most `MAX_DRAW_TRIANGLES`), with the triangles of each, and each of
/// `levels` levels' range of them into `ranges`.
fn draws(order: &[Entry], kind: Tubes, levels: usize, ranges: &mut Vec<Range<u32>>) -> (Vec<DrawCommand>, Vec<u64>) {
    let (mut draws, mut triangles) = (Vec::new(), Vec::new());
    *ranges = vec![0..0; levels];
    for (start, run) in runs(order) {
        let Entry { level, points: count, .. } = order[start];
        let commands = &mut ranges[level as usize];
        if commands.start == commands.end {
            *commands = draws.len() as u32..draws.len() as u32;
        }
        let index_count = match kind {
            Tubes::Sided => tubes::index_count(count),
            Tubes::Round => tubes::round_index_count(count),
        };
        let per_fiber = (index_count / 3) as u64;
        let most = (MAX_DRAW_TRIANGLES / per_fiber.max(1)).max(1) as usize;
        for first in (start..start + run).step_by(most) {
            let instances = most.min(start + run - first);
            draws.push(DrawCommand {
                index_count,
                instance_count: instances as u32,
                first_index: 0,
                vertex_offset: 0,
                first_instance: first as u32,
            });
            triangles.push(per_fiber * instances as u64);
            commands.end += 1;
        }
    }
    (draws, triangles)
}

/// The chunks of the segments of a piece of `n` points: the first and
/// last point of each.
fn chunk_ranges(n: u32) -> impl Iterator<Item = (usize, usize)> {
    let last = n.saturating_sub(1) as usize;
    (0..last).step_by(OCCLUSION_CHUNK as usize).map(move |start| (start, (start + OCCLUSION_CHUNK as usize).min(last)))
}

/// The chunks (of `chunk_ranges`) holding the segments of the span of
/// `points` points from point `start` of its piece: the first, and how
/// many.
fn span_chunks(start: u32, points: u32) -> (u32, u32) {
    let last_segment = start + points - 2;
    (start / OCCLUSION_CHUNK, last_segment / OCCLUSION_CHUNK + 1 - start / OCCLUSION_CHUNK)
}

/// The box of the points.
fn bound(points: &[TubePoint]) -> ChunkBound {
    let at = |p: &TubePoint| Vec3::from_array(p.position);
    let (lo, hi) = points.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(at(p)), hi.max(at(p))));
    ChunkBound { centre: ((lo + hi) / 2.0).extend(0.0).to_array(), extent: ((hi - lo) / 2.0).extend(0.0).to_array() }
}

/// What the tube passes' vertex shader makes of every fiber with a tube
/// (of each piece of a fiber in pieces), in the order drawn: (the fiber's
/// index, its vertices: 4 per point, then the end cap's 4), as
/// tube_probe.comp (the same code, as a compute shader) writes them. For
/// the tests, which compare them with the CPU's.
pub(crate) fn probe(gpu: &Arc<Gpu>, tubes: &GpuTubes, scene: &Scene) -> Result<Vec<(u32, Vec<ProbeVertex>)>> {
    let shaders = Shaders::builtin();
    let spirv = shaders.get("tube_probe.comp");
    reflect::check("tube_probe.comp", spirv, &TUBE_PROBE).map_err(Error::Shader)?;
    let layout = Layout::new(gpu, &TUBE_PROBE, true)?;
    let module = pipeline::shader_module(gpu, "tube_probe.comp", spirv)?;
    let compute = pipeline::compute_pipeline(gpu, "tube probe", &module, *layout.pipeline, &[])?;
    let mut out = Vec::new();
    for (b, batch) in tubes.batches.iter().enumerate() {
        let counts: Vec<u32> = batch.slots.iter().map(|&(_, n)| n).collect();
        let stride = 4 * counts.iter().copied().max().unwrap_or(0) + 4;
        let slots = batch.slots.len() as u32 * stride;
        let bytes = slots as u64 * std::mem::size_of::<ProbeVertex>() as u64;
        let written = Buffer::new(
            gpu,
            &format!("batch{b} probe"),
            bytes,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::GpuToCpu,
        )?;
        let descriptors = [
            Descriptor::Buffer(*batch.points.buffer),
            Descriptor::Buffer(*batch.spans.buffer),
            Descriptor::Buffer(*written.buffer),
        ];
        let set = DescriptorSet::new(gpu, &format!("batch{b} probe"), *layout.set, &layout.types, &descriptors)?;
        let push = ProbeParams { tube_radius: scene.radius, fiber_count: batch.slots.len() as u32, stride };
        gpu.one_shot(|cmd| {
            let bind = vk::PipelineBindPoint::COMPUTE;
            // SAFETY: the pipeline, set and buffers live until one_shot has waited; the push
            // constants are the interface's block.
            unsafe {
                gpu.device.cmd_bind_pipeline(cmd, bind, *compute);
                gpu.device.cmd_bind_descriptor_sets(cmd, bind, *layout.pipeline, 0, &[set.set], &[]);
                gpu.device.cmd_push_constants(cmd, *layout.pipeline, layout.push_stages, 0, bytemuck::bytes_of(&push));
                gpu.device.cmd_dispatch(cmd, slots.div_ceil(64), 1, 1);
            }
        })?;
        let vertices: &[ProbeVertex] = bytemuck::cast_slice(&written.read()[..bytes as usize]);
        for (slot, &(f, n)) in batch.slots.iter().enumerate() {
            let first = slot * stride as usize;
            out.push((f, vertices[first..first + 4 * n as usize + 4].to_vec()));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each span's chunks hold its points and no chunk of another piece,
    /// for pieces about the chunk size and split ones.
    #[test]
    fn a_spans_chunks_hold_its_points() {
        for n in (2..3 * OCCLUSION_CHUNK + 3).chain([PIECE_POINTS, PIECE_POINTS + 1, 2 * PIECE_POINTS + 5]) {
            let chunks: Vec<(usize, usize)> = chunk_ranges(n).collect();
            assert_eq!(chunks.first().map(|c| c.0), Some(0), "a piece of {n} points");
            assert_eq!(chunks.last().map(|c| c.1), Some(n as usize - 1), "a piece of {n} points");
            for (start, points) in splits(n) {
                let (first, count) = span_chunks(start, points);
                let held = &chunks[first as usize..(first + count) as usize];
                let (lo, hi) = (held[0].0, held[held.len() - 1].1);
                assert!(
                    lo <= start as usize && hi >= (start + points - 1) as usize,
                    "{n}: {start}+{points} in {held:?}"
                );
                // No chunk more than the span's segments need.
                assert!(
                    held.iter().all(|c| c.1 > start as usize && c.0 < (start + points - 1) as usize),
                    "{n}: {held:?}"
                );
            }
        }
    }
}
