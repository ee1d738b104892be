//! Buffers and images with their memory, each built from `Owned` parts
//! (src/gpu/owned.rs) and freed on drop.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::{Gpu, Owned};
use crate::error::{Error, Result, VkContext};

/// Memory from the allocator, given back on drop.
struct Memory {
    gpu: Arc<Gpu>,
    allocation: Option<Allocation>,
}

impl Memory {
    fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        requirements: vk::MemoryRequirements,
        location: MemoryLocation,
        linear: bool,
    ) -> Result<Memory> {
        let allocation = gpu
            .allocator()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|e| Error::NoDevice(format!("could not allocate GPU memory for {name}: {e}")))?;
        Ok(Memory { gpu: gpu.clone(), allocation: Some(allocation) })
    }

    fn get(&self) -> &Allocation {
        self.allocation.as_ref().expect("memory is held until drop")
    }
}

impl Drop for Memory {
    fn drop(&mut self) {
        if let Some(a) = self.allocation.take() {
            // Freeing only fails for an allocation of another allocator.
            let _ = self.gpu.allocator().free(a);
        }
    }
}

pub struct Buffer {
    pub buffer: Owned<vk::Buffer>,
    memory: Memory,
    size: u64,
}

impl Buffer {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        let info = vk::BufferCreateInfo::default().size(size.max(4)).usage(usage);
        // SAFETY: a plain create on a live device.
        let buffer = Owned::new(gpu, unsafe { gpu.device.create_buffer(&info, None) }.vk("vkCreateBuffer")?, name);
        // SAFETY: the buffer is alive.
        let requirements = unsafe { gpu.device.get_buffer_memory_requirements(*buffer) };
        let memory = Memory::new(gpu, name, requirements, location, true)?;
        // SAFETY: the memory fits the requirements and is bound once, before any use.
        unsafe { gpu.device.bind_buffer_memory(*buffer, memory.get().memory(), memory.get().offset()) }
            .vk("vkBindBufferMemory")?;
        Ok(Buffer { buffer, memory, size: size.max(4) })
    }

    /// A device-local buffer filled with `data`.
    pub fn with_data(gpu: &Arc<Gpu>, name: &str, data: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer> {
        let mut upload = Buffer::upload(gpu, name, data.len() as u64, usage)?;
        upload.push(data)?;
        upload.finish()
    }

    /// A device-local buffer of `size` bytes, filled by the caller through
    /// [`Upload::push`] in one pass, staged in chunks of at most
    /// `STAGING_BYTES` (so that an upload never holds a second copy).
    pub fn upload(gpu: &Arc<Gpu>, name: &str, size: u64, usage: vk::BufferUsageFlags) -> Result<Upload> {
        let buffer = Buffer::new(gpu, name, size, usage | vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuOnly)?;
        Upload::into(gpu, buffer)
    }

    /// Writes `data` at the start of this device-local buffer (made with
    /// TRANSFER_DST, not in use by the GPU), staged in bounded chunks.
    pub fn write_staged(&self, gpu: &Arc<Gpu>, data: &[u8]) -> Result<()> {
        assert!(data.len() as u64 <= self.size(), "{} bytes staged into a buffer of {}", data.len(), self.size());
        let chunk = (data.len() as u64).clamp(4, STAGING_BYTES);
        let mut staging =
            Buffer::new(gpu, "staging", chunk, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        for (k, part) in data.chunks(chunk as usize).enumerate() {
            staging.write(0, part);
            copy(gpu, &staging, self, k as u64 * chunk, part.len() as u64)?;
        }
        Ok(())
    }

    /// Bytes, as created (at least 4).
    pub fn size(&self) -> u64 {
        self.size
    }

    /// Writes into a host-visible buffer.
    pub fn write(&mut self, offset: usize, data: &[u8]) {
        let slice = self.memory.allocation.as_mut().and_then(|a| a.mapped_slice_mut()).expect("buffer is host visible");
        slice[offset..offset + data.len()].copy_from_slice(data);
    }

    pub fn read(&self) -> &[u8] {
        self.memory.get().mapped_slice().expect("buffer is host visible")
    }
}

pub struct Image {
    pub view: Owned<vk::ImageView>,
    pub image: Owned<vk::Image>,
    memory: Memory,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// What it was made for.
    pub usage: vk::ImageUsageFlags,
}

pub fn is_depth(format: vk::Format) -> bool {
    matches!(format, vk::Format::D32_SFLOAT | vk::Format::D24_UNORM_S8_UINT | vk::Format::D16_UNORM)
}

pub fn aspect(format: vk::Format) -> vk::ImageAspectFlags {
    if is_depth(format) {
        vk::ImageAspectFlags::DEPTH
    } else {
        vk::ImageAspectFlags::COLOR
    }
}

/// Bytes per texel of the formats this program reads back or uploads.
pub fn texel_size(format: vk::Format) -> usize {
    match format {
        vk::Format::R32G32B32A32_SFLOAT => 16,
        vk::Format::R16G16B16A16_SFLOAT => 8,
        _ => 4,
    }
}

pub fn subresource(format: vk::Format) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect(format)).level_count(1).layer_count(1)
}

fn layers(format: vk::Format) -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers::default().aspect_mask(aspect(format)).layer_count(1)
}

impl Image {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        usage: vk::ImageUsageFlags,
    ) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: a plain create on a live device.
        let image = Owned::new(gpu, unsafe { gpu.device.create_image(&info, None) }.vk("vkCreateImage")?, name);
        // SAFETY: the image is alive.
        let requirements = unsafe { gpu.device.get_image_memory_requirements(*image) };
        let memory = Memory::new(gpu, name, requirements, MemoryLocation::GpuOnly, false)?;
        // SAFETY: the memory fits the requirements and is bound once, before any use.
        unsafe { gpu.device.bind_image_memory(*image, memory.get().memory(), memory.get().offset()) }
            .vk("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(*image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(subresource(format));
        // SAFETY: the image is alive and bound to memory.
        let view =
            Owned::new(gpu, unsafe { gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?, name);
        Ok(Image { view, image, memory, format, extent, usage })
    }

    /// A sampled image filled with `data` (tightly packed texels), left in
    /// SHADER_READ_ONLY_OPTIMAL.
    pub fn with_data(
        gpu: &Arc<Gpu>,
        name: &str,
        format: vk::Format,
        extent: vk::Extent2D,
        data: &[u8],
    ) -> Result<Image> {
        let image =
            Image::new(gpu, name, format, extent, vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST)?;
        let mut staging = Buffer::new(
            gpu,
            "staging",
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write(0, data);
        gpu.one_shot(|cmd| {
            image.barrier(cmd, vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
            let region = [vk::BufferImageCopy::default()
                .image_subresource(layers(format))
                .image_extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })];
            let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
            // SAFETY: buffer and image are alive until one_shot has waited.
            unsafe { gpu.device.cmd_copy_buffer_to_image(cmd, *staging.buffer, *image.image, dst, &region) };
            image.barrier(cmd, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        })?;
        Ok(image)
    }

    /// A full barrier changing the layout, for the one-shot uploads and
    /// read-backs (a frame's barriers are placed by its recorder).
    fn barrier(&self, cmd: vk::CommandBuffer, from: vk::ImageLayout, to: vk::ImageLayout) {
        let barrier = [vk::ImageMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::MEMORY_WRITE)
            .dst_access_mask(vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE)
            .old_layout(from)
            .new_layout(to)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(*self.image)
            .subresource_range(subresource(self.format))];
        let all = vk::PipelineStageFlags::ALL_COMMANDS;
        let device = &self.memory.gpu.device;
        // SAFETY: `cmd` is recording and the image outlives it.
        unsafe { device.cmd_pipeline_barrier(cmd, all, all, vk::DependencyFlags::empty(), &[], &[], &barrier) };
    }

    /// Copies the image, in layout `layout`, back to the host: tightly
    /// packed rows, top row first. The layout is the same afterwards.
    pub fn read_back(&self, layout: vk::ImageLayout) -> Result<Vec<u8>> {
        let gpu = &self.memory.gpu;
        let size = texel_size(self.format) * (self.extent.width * self.extent.height) as usize;
        let buffer =
            Buffer::new(gpu, "readback", size as u64, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?;
        gpu.one_shot(|cmd| {
            let src = vk::ImageLayout::TRANSFER_SRC_OPTIMAL;
            self.barrier(cmd, layout, src);
            let region = [vk::BufferImageCopy::default()
                .image_subresource(layers(self.format))
                .image_extent(vk::Extent3D { width: self.extent.width, height: self.extent.height, depth: 1 })];
            let to_host = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            let (transfer, host) = (vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::HOST);
            // SAFETY: image and buffer are alive until one_shot has waited.
            unsafe { gpu.device.cmd_copy_image_to_buffer(cmd, *self.image, src, *buffer.buffer, &region) };
            self.barrier(cmd, src, layout);
            // SAFETY: as above.
            unsafe {
                gpu.device.cmd_pipeline_barrier(cmd, transfer, host, vk::DependencyFlags::empty(), &to_host, &[], &[])
            };
        })?;
        Ok(buffer.read()[..size].to_vec())
    }
}

/// Copies `size` bytes from the start of `src` to `dst` at `offset`, and
/// waits. The copy is made visible to every later read of the buffer (a
/// barrier's second scope holds the later submissions on the queue: the
/// host's wait alone orders nothing on the device).
fn copy(gpu: &Gpu, src: &Buffer, dst: &Buffer, offset: u64, size: u64) -> Result<()> {
    let region = [vk::BufferCopy::default().dst_offset(offset).size(size)];
    let written = [vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(
            vk::AccessFlags::SHADER_READ | vk::AccessFlags::INDEX_READ | vk::AccessFlags::INDIRECT_COMMAND_READ,
        )
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(*dst.buffer)
        .offset(offset)
        .size(size)];
    gpu.one_shot(|cmd| {
        let (transfer, all) = (vk::PipelineStageFlags::TRANSFER, vk::PipelineStageFlags::ALL_COMMANDS);
        // SAFETY: both buffers are alive until one_shot has waited for the copy.
        unsafe {
            gpu.device.cmd_copy_buffer(cmd, *src.buffer, *dst.buffer, &region);
            gpu.device.cmd_pipeline_barrier(cmd, transfer, all, vk::DependencyFlags::empty(), &[], &written, &[]);
        }
    })
}

/// The most an upload stages at once.
pub const STAGING_BYTES: u64 = 64 << 20;

/// A buffer being filled through a bounded staging buffer (`Buffer::upload`).
pub struct Upload {
    gpu: Arc<Gpu>,
    buffer: Buffer,
    staging: Buffer,
    /// Bytes in the staging buffer not yet copied.
    used: u64,
    /// Bytes copied into `buffer`.
    written: u64,
}

impl Upload {
    /// Fills `buffer` (made with TRANSFER_DST) from its start.
    fn into(gpu: &Arc<Gpu>, buffer: Buffer) -> Result<Upload> {
        let staging_size = buffer.size().clamp(4, STAGING_BYTES);
        let staging =
            Buffer::new(gpu, "staging", staging_size, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        Ok(Upload { gpu: gpu.clone(), buffer, staging, used: 0, written: 0 })
    }

    /// Appends `bytes`, copying the staging buffer over whenever it fills.
    pub fn push(&mut self, mut bytes: &[u8]) -> Result<()> {
        let capacity = self.staging.size();
        while !bytes.is_empty() {
            let n = (capacity - self.used).min(bytes.len() as u64) as usize;
            self.staging.write(self.used as usize, &bytes[..n]);
            self.used += n as u64;
            bytes = &bytes[n..];
            if self.used == capacity {
                self.flush()?;
            }
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if self.used == 0 {
            return Ok(());
        }
        copy(&self.gpu, &self.staging, &self.buffer, self.written, self.used)?;
        self.written += self.used;
        self.used = 0;
        Ok(())
    }

    /// The filled buffer; everything pushed has been copied.
    pub fn finish(mut self) -> Result<Buffer> {
        self.flush()?;
        Ok(self.buffer)
    }
}
