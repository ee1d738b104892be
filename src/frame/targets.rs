//! The images a frame renders into, each declared once with its format and
//! usage, made at the renderer's size when a plan first names it; and the
//! framebuffers and descriptor sets that bind them, made when first used.
//! All of it is dropped and made anew when the size changes.

use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;

use ash::vk;

use crate::error::{Result, VkContext};
use crate::gpu::memory::texel_size;
use crate::gpu::pipeline::{Descriptor, DescriptorSet};
use crate::gpu::{Gpu, Image, Owned};
use crate::passes::runs::RUNS_FORMAT;
use crate::passes::{Formats, PassId, DEPTH_FORMAT, FINAL_FORMAT, FLOAT4_FORMAT};

/// A frame's images.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Target {
    /// G-buffer 0: grey (rgb), linear depth (w).
    GBuffer0,
    /// G-buffer 1: screen direction (xy), window depth (z), level (w).
    GBuffer1,
    GBufferDepth,
    /// Every level's G-buffer 0 (linear depth in w) for `--ssao global`.
    Occluders,
    /// Pass 2's output: mean direction (xy), depth or -outline depth (z), AO (w).
    Neighbourhood,
    /// The fiber runs pass's output: a fiber run (x), SSAO's factor along it (y).
    Runs,
    /// The final image.
    Color,
    ColorDepth,
    /// The compute sweep's depth (depth formats cannot be storage images).
    ComputeDepth,
    /// See-through slices: the nearest slice's colour (rgb), window depth (w).
    SliceLayer,
    SliceDepth,
}

impl Target {
    pub const ALL: [Target; 11] = [
        Target::GBuffer0,
        Target::GBuffer1,
        Target::GBufferDepth,
        Target::Occluders,
        Target::Neighbourhood,
        Target::Runs,
        Target::Color,
        Target::ColorDepth,
        Target::ComputeDepth,
        Target::SliceLayer,
        Target::SliceDepth,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Target::GBuffer0 => "gbuffer0",
            Target::GBuffer1 => "gbuffer1",
            Target::GBufferDepth => "gbuffer depth",
            Target::Occluders => "occluders",
            Target::Neighbourhood => "neighbourhood",
            Target::Runs => "runs",
            Target::Color => "final colour",
            Target::ColorDepth => "final depth",
            Target::ComputeDepth => "compute depth",
            Target::SliceLayer => "slice layer",
            Target::SliceDepth => "slice depth",
        }
    }

    /// A depth attachment (the compute sweep's depth is a colour image).
    pub fn is_depth(self) -> bool {
        matches!(self, Target::GBufferDepth | Target::ColorDepth | Target::SliceDepth)
    }

    /// Whether a compute pass may write it as a storage image.
    pub fn computed(self) -> bool {
        matches!(self, Target::Neighbourhood | Target::Color | Target::ComputeDepth)
    }

    /// The format, for a renderer of `formats`.
    pub fn format(self, formats: Formats) -> vk::Format {
        match self {
            Target::GBuffer0 | Target::GBuffer1 | Target::Occluders => formats.gbuffer,
            Target::GBufferDepth | Target::ColorDepth | Target::SliceDepth => formats.depth,
            Target::Neighbourhood | Target::SliceLayer => FLOAT4_FORMAT,
            Target::Runs => RUNS_FORMAT,
            Target::Color => FINAL_FORMAT,
            Target::ComputeDepth => vk::Format::R32_SFLOAT,
        }
    }

    /// Every way the passes, the clears and the read-backs use it, but
    /// storage where only some modes' compute passes write it
    /// (`Targets::writes_storage`): on some GPUs a storage image loses its
    /// colour compression.
    pub fn usage(self) -> vk::ImageUsageFlags {
        use vk::ImageUsageFlags as U;
        match self {
            Target::GBuffer0 | Target::GBuffer1 => U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_SRC,
            Target::Occluders | Target::Runs => U::COLOR_ATTACHMENT | U::SAMPLED,
            // Sampled by occlusion culling's tiles (src/frame/occlusion.rs).
            Target::GBufferDepth => U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED,
            Target::SliceDepth => U::DEPTH_STENCIL_ATTACHMENT,
            // Sampled by the see-through slices' pass, as the compute depth is.
            Target::ColorDepth => U::DEPTH_STENCIL_ATTACHMENT | U::SAMPLED,
            Target::SliceLayer => U::COLOR_ATTACHMENT | U::SAMPLED,
            Target::Neighbourhood => U::COLOR_ATTACHMENT | U::SAMPLED | U::TRANSFER_SRC,
            Target::Color => U::COLOR_ATTACHMENT | U::TRANSFER_SRC | U::TRANSFER_DST,
            Target::ComputeDepth => U::STORAGE | U::TRANSFER_DST | U::SAMPLED,
        }
    }
}

pub struct Targets {
    // Field order is drop order: what binds the images goes first.
    sets: HashMap<(&'static str, Vec<Target>), DescriptorSet>,
    framebuffers: HashMap<(PassId, Vec<Target>), Owned<vk::Framebuffer>>,
    images: BTreeMap<Target, Image>,
    /// The targets a compute pass has written: made with storage usage.
    storage: std::collections::BTreeSet<Target>,
    /// The layout the last recorded frame left each image in.
    pub(super) layouts: BTreeMap<Target, vk::ImageLayout>,
    gpu: Arc<Gpu>,
    pub extent: vk::Extent2D,
    formats: Formats,
}

impl Targets {
    /// No image is made until a frame needs it.
    /// The most bytes the targets of a frame of `extent` can take, every
    /// one made, with a readback of the final image: what the memory
    /// budget is checked against before any is made.
    /// The see-through slices' two (`see_through`) count only where a
    /// frame draws them.
    pub fn bytes(extent: vk::Extent2D, gbuffer: vk::Format, see_through: bool) -> u64 {
        let drawn = |t: &&Target| see_through || !matches!(t, Target::SliceLayer | Target::SliceDepth);
        // The depth targets at their largest.
        let formats = Formats { gbuffer, depth: DEPTH_FORMAT };
        let per_pixel: u64 =
            Target::ALL.iter().filter(drawn).map(|t| texel_size(t.format(formats)) as u64).sum::<u64>() + 4;
        per_pixel * extent.width as u64 * extent.height as u64
    }

    pub fn new(gpu: &Arc<Gpu>, extent: vk::Extent2D, formats: Formats) -> Self {
        Targets {
            sets: HashMap::new(),
            framebuffers: HashMap::new(),
            images: BTreeMap::new(),
            storage: Default::default(),
            layouts: BTreeMap::new(),
            gpu: gpu.clone(),
            extent,
            formats,
        }
    }

    /// The image of `target`, made now if no frame used it before.
    pub fn image(&mut self, target: Target) -> Result<&Image> {
        if !self.images.contains_key(&target) {
            let format = target.format(self.formats);
            let storage = match self.storage.contains(&target) {
                true => vk::ImageUsageFlags::STORAGE,
                false => vk::ImageUsageFlags::empty(),
            };
            let image = Image::new(&self.gpu, target.name(), format, self.extent, target.usage() | storage)?;
            self.images.insert(target, image);
        }
        Ok(&self.images[&target])
    }

    /// Before a frame whose compute passes write `written`: each of them
    /// is made with storage usage from now on, and one made without it
    /// before is dropped (once the device is idle), with what binds it, to
    /// be made again.
    pub fn writes_storage(&mut self, written: impl IntoIterator<Item = Target>) {
        // Empty (no allocation) in every frame but the first to write a target.
        let new: Vec<Target> = written.into_iter().filter(|t| self.storage.insert(*t)).collect();
        if !new.iter().any(|t| self.images.contains_key(t)) {
            return;
        }
        self.gpu.wait_idle();
        self.sets.retain(|(_, bound), _| !bound.iter().any(|t| new.contains(t)));
        self.framebuffers.retain(|(_, bound), _| !bound.iter().any(|t| new.contains(t)));
        for t in &new {
            self.images.remove(t);
            self.layouts.remove(t);
        }
    }

    /// The image of `target` if a frame has made it.
    pub fn get(&self, target: Target) -> Option<&Image> {
        self.images.get(&target)
    }

    /// A framebuffer of `outputs` for `pass`, made with any of its render
    /// passes (they are compatible).
    pub(super) fn framebuffer(
        &mut self,
        pass: PassId,
        render_pass: vk::RenderPass,
        outputs: &[Target],
    ) -> Result<vk::Framebuffer> {
        let key = (pass, outputs.to_vec());
        if let Some(fb) = self.framebuffers.get(&key) {
            return Ok(**fb);
        }
        let mut views = Vec::new();
        for &t in outputs {
            views.push(*self.image(t)?.view);
        }
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass)
            .attachments(&views)
            .width(self.extent.width)
            .height(self.extent.height)
            .layers(1);
        // SAFETY: the views and the render pass are alive; the create info lives across the call.
        let fb = unsafe { self.gpu.device.create_framebuffer(&info, None) }.vk("vkCreateFramebuffer")?;
        let handle = fb;
        let name = format!(
            "{} framebuffer: {}",
            pass.desc().name,
            outputs.iter().map(|t| t.name()).collect::<Vec<_>>().join(", ")
        );
        self.framebuffers.insert(key, Owned::new(&self.gpu, fb, &name));
        Ok(handle)
    }

    /// A descriptor set of the interface `name` (set layout `layout`,
    /// bindings `types`) binding `sampled` then `storage` targets.
    pub(super) fn set(
        &mut self,
        name: &'static str,
        layout: vk::DescriptorSetLayout,
        types: &[vk::DescriptorType],
        sampled: &[Target],
        storage: &[Target],
        sampler: vk::Sampler,
    ) -> Result<vk::DescriptorSet> {
        let key = (name, sampled.iter().chain(storage).copied().collect::<Vec<_>>());
        if let Some(set) = self.sets.get(&key) {
            return Ok(set.set);
        }
        let mut descriptors = Vec::new();
        for &t in sampled {
            descriptors.push(Descriptor::Sampled(*self.image(t)?.view, sampler));
        }
        for &t in storage {
            descriptors.push(Descriptor::Storage(*self.image(t)?.view));
        }
        let what: Vec<&str> = sampled.iter().chain(storage).map(|t| t.name()).collect();
        let set = DescriptorSet::new(&self.gpu, &format!("{name}: {}", what.join(", ")), layout, types, &descriptors)?;
        let handle = set.set;
        self.sets.insert(key, set);
        Ok(handle)
    }

    /// An image a frame made, as the last frame left it: RGBA8 bytes or,
    /// for float formats, texels.
    pub fn read_back(&self, target: Target) -> Result<Vec<u8>> {
        let image = self.get(target).ok_or_else(|| {
            crate::error::Error::Usage(format!("no frame has drawn into {} at this size yet", target.name()))
        })?;
        let layout = self.layouts.get(&target).copied().unwrap_or(vk::ImageLayout::UNDEFINED);
        image.read_back(layout)
    }

    /// An RGBA32F or RGBA16F target (a G-buffer or pass 2's output) as floats.
    pub fn read_f32(&self, target: Target) -> Result<Vec<[f32; 4]>> {
        let bytes = self.read_back(target)?;
        Ok(match texel_size(target.format(self.formats)) {
            8 => bytes
                .chunks_exact(8)
                .map(|t| std::array::from_fn(|i| half::f16::from_le_bytes([t[2 * i], t[2 * i + 1]]).to_f32()))
                .collect(),
            _ => bytemuck::pod_collect_to_vec(&bytes),
        })
    }
}
