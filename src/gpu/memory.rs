//! Buffers and images with their memory. Each frees itself on drop; the
//! owner must make sure the GPU no longer uses it (see `Renderer::drop`).

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::Gpu;
use crate::error::{Error, Result, VkContext};

fn allocate(
    gpu: &Gpu,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation> {
    gpu.allocator
        .lock()
        .unwrap()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|e| Error::NoDevice(format!("could not allocate GPU memory for {name}: {e}")))
}

pub struct Buffer {
    gpu: Arc<Gpu>,
    pub buffer: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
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
        let buffer = unsafe { gpu.device.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        let requirements = unsafe { gpu.device.get_buffer_memory_requirements(buffer) };
        let allocation = match allocate(gpu, name, requirements, location, true) {
            Ok(a) => a,
            Err(e) => {
                unsafe { gpu.device.destroy_buffer(buffer, None) };
                return Err(e);
            }
        };
        unsafe { gpu.device.bind_buffer_memory(buffer, allocation.memory(), allocation.offset()) }
            .vk("vkBindBufferMemory")?;
        Ok(Buffer { gpu: gpu.clone(), buffer, size, allocation: Some(allocation) })
    }

    /// A device-local buffer filled with `data` through a staging buffer.
    pub fn with_data(gpu: &Arc<Gpu>, name: &str, data: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer> {
        let mut staging = Buffer::new(
            gpu,
            "staging",
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.write(0, data);
        let buffer = Buffer::new(
            gpu,
            name,
            data.len() as u64,
            usage | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        gpu.one_shot(|cmd| unsafe {
            let region = [vk::BufferCopy::default().size(data.len() as u64)];
            gpu.device.cmd_copy_buffer(cmd, staging.buffer, buffer.buffer, &region);
        })?;
        Ok(buffer)
    }

    /// Writes into a host-visible buffer.
    pub fn write(&mut self, offset: usize, data: &[u8]) {
        let slice = self.allocation.as_mut().and_then(|a| a.mapped_slice_mut()).expect("buffer is host visible");
        slice[offset..offset + data.len()].copy_from_slice(data);
    }

    pub fn read(&self) -> &[u8] {
        self.allocation.as_ref().and_then(|a| a.mapped_slice()).expect("buffer is host visible")
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_buffer(self.buffer, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator.lock().unwrap().free(a);
        }
    }
}

pub struct Image {
    gpu: Arc<Gpu>,
    pub image: vk::Image,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    allocation: Option<Allocation>,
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
        let image = unsafe { gpu.device.create_image(&info, None) }.vk("vkCreateImage")?;
        let requirements = unsafe { gpu.device.get_image_memory_requirements(image) };
        let allocation = match allocate(gpu, name, requirements, MemoryLocation::GpuOnly, false) {
            Ok(a) => a,
            Err(e) => {
                unsafe { gpu.device.destroy_image(image, None) };
                return Err(e);
            }
        };
        unsafe { gpu.device.bind_image_memory(image, allocation.memory(), allocation.offset()) }
            .vk("vkBindImageMemory")?;
        let view_info = vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(subresource(format));
        let view = unsafe { gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
        Ok(Image { gpu: gpu.clone(), image, view, format, extent, allocation: Some(allocation) })
    }

    /// A sampled image filled with `data` (tightly packed texels).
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
            image.transition(cmd, vk::ImageLayout::UNDEFINED, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
            let region = [vk::BufferImageCopy::default()
                .image_subresource(layers(format))
                .image_extent(vk::Extent3D { width: extent.width, height: extent.height, depth: 1 })];
            unsafe {
                gpu.device.cmd_copy_buffer_to_image(
                    cmd,
                    staging.buffer,
                    image.image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &region,
                )
            };
            image.transition(cmd, vk::ImageLayout::TRANSFER_DST_OPTIMAL, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        })?;
        Ok(image)
    }

    /// A full barrier between whatever came before and whatever comes after,
    /// changing the layout. Used outside the frame's hot path only.
    pub fn transition(&self, cmd: vk::CommandBuffer, from: vk::ImageLayout, to: vk::ImageLayout) {
        let barrier = [vk::ImageMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::MEMORY_WRITE)
            .dst_access_mask(vk::AccessFlags::MEMORY_READ | vk::AccessFlags::MEMORY_WRITE)
            .old_layout(from)
            .new_layout(to)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(self.image)
            .subresource_range(subresource(self.format))];
        unsafe {
            self.gpu.device.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::ALL_COMMANDS,
                vk::PipelineStageFlags::ALL_COMMANDS,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &barrier,
            )
        };
    }

    /// Copies the image, in layout `layout`, back to the host: tightly
    /// packed rows, top row first. The layout is the same afterwards.
    pub fn read_back(&self, layout: vk::ImageLayout) -> Result<Vec<u8>> {
        let size = texel_size(self.format) * (self.extent.width * self.extent.height) as usize;
        let buffer = Buffer::new(
            &self.gpu,
            "readback",
            size as u64,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        self.gpu.one_shot(|cmd| {
            self.transition(cmd, layout, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
            let region = [vk::BufferImageCopy::default()
                .image_subresource(layers(self.format))
                .image_extent(vk::Extent3D { width: self.extent.width, height: self.extent.height, depth: 1 })];
            unsafe {
                self.gpu.device.cmd_copy_image_to_buffer(
                    cmd,
                    self.image,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.buffer,
                    &region,
                )
            };
            self.transition(cmd, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, layout);
            let to_host = [vk::MemoryBarrier::default()
                .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                .dst_access_mask(vk::AccessFlags::HOST_READ)];
            unsafe {
                self.gpu.device.cmd_pipeline_barrier(
                    cmd,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::PipelineStageFlags::HOST,
                    vk::DependencyFlags::empty(),
                    &to_host,
                    &[],
                    &[],
                )
            };
        })?;
        Ok(buffer.read()[..size].to_vec())
    }
}

pub fn subresource(format: vk::Format) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect(format)).level_count(1).layer_count(1)
}

fn layers(format: vk::Format) -> vk::ImageSubresourceLayers {
    vk::ImageSubresourceLayers::default().aspect_mask(aspect(format)).layer_count(1)
}

impl Drop for Image {
    fn drop(&mut self) {
        unsafe {
            self.gpu.device.destroy_image_view(self.view, None);
            self.gpu.device.destroy_image(self.image, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator.lock().unwrap().free(a);
        }
    }
}
