//! The window's swapchain: its images, the render pass the panel draws
//! with, and recreation when the window changes size.

use std::sync::Arc;

use ash::{khr, vk};

use crate::error::{Error, Result, VkContext};
use crate::gpu::{Gpu, Owned};

pub struct Swapchain {
    // Field order is drop order: the images' objects before the swapchain
    // (destroyed in Drop), the render pass last.
    pub framebuffers: Vec<Owned<vk::Framebuffer>>,
    views: Vec<Owned<vk::ImageView>>,
    /// Signalled when image i's frame is drawn; presentation waits for it.
    pub drawn: Vec<Owned<vk::Semaphore>>,
    /// Draws over the blitted view (panel): TRANSFER_DST_OPTIMAL in, PRESENT_SRC out.
    pub render_pass: Owned<vk::RenderPass>,
    gpu: Arc<Gpu>,
    loader: khr::swapchain::Device,
    handle: vk::SwapchainKHR,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub images: Vec<vk::Image>,
    pub present_mode: vk::PresentModeKHR,
    /// Whether images can be copied out (window screenshots).
    pub readable: bool,
    /// How many times it was (re)created.
    pub generation: usize,
}

/// What acquiring an image gave.
pub enum Acquired {
    Image(u32),
    /// The swapchain no longer matches the window: recreate it.
    OutOfDate,
}

fn surface(gpu: &Gpu) -> (&khr::surface::Instance, vk::SurfaceKHR) {
    gpu.surface().expect("the GPU was made for a window")
}

impl Swapchain {
    pub fn new(gpu: &Arc<Gpu>, width: u32, height: u32, vsync: bool) -> Result<Self> {
        let (loader, surface) = surface(gpu);
        // SAFETY: queries on the GPU's own surface.
        let formats =
            unsafe { loader.get_physical_device_surface_formats(gpu.physical, surface) }.vk("surface formats")?;
        // The final image holds display values already, so no sRGB encoding on top.
        let format = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
            .into_iter()
            .find(|f| formats.iter().any(|s| s.format == *f && s.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR))
            .ok_or_else(|| Error::NoDevice("the window's surface offers no 8-bit RGBA/BGRA UNORM format".into()))?;
        // SAFETY: as above.
        let modes = unsafe { loader.get_physical_device_surface_present_modes(gpu.physical, surface) }
            .vk("surface present modes")?;
        let present_mode = if vsync {
            vk::PresentModeKHR::FIFO
        } else {
            [vk::PresentModeKHR::IMMEDIATE, vk::PresentModeKHR::MAILBOX]
                .into_iter()
                .find(|m| modes.contains(m))
                .unwrap_or(vk::PresentModeKHR::FIFO)
        };
        let render_pass = panel_render_pass(gpu, format)?;
        let mut swapchain = Swapchain {
            framebuffers: Vec::new(),
            views: Vec::new(),
            drawn: Vec::new(),
            render_pass,
            gpu: gpu.clone(),
            loader: khr::swapchain::Device::new(gpu.instance(), &gpu.device),
            handle: vk::SwapchainKHR::null(),
            format,
            extent: vk::Extent2D { width, height },
            images: Vec::new(),
            present_mode,
            readable: false,
            generation: 0,
        };
        swapchain.recreate(width, height)?;
        Ok(swapchain)
    }

    /// Makes the swapchain match a window of `width` x `height` (the
    /// surface's own extent wins where it has one). Returns false, and
    /// keeps the old one, while the surface has no area (minimised).
    pub fn recreate(&mut self, width: u32, height: u32) -> Result<bool> {
        let gpu = self.gpu.clone();
        let (loader, surface) = surface(&gpu);
        // SAFETY: a query on the GPU's own surface.
        let caps = unsafe { loader.get_physical_device_surface_capabilities(gpu.physical, surface) }
            .vk("surface capabilities")?;
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        if extent.width == 0 || extent.height == 0 {
            return Ok(false);
        }
        // Before anything is torn down, so that a refusal leaves the old swapchain whole.
        use vk::ImageUsageFlags as U;
        if !caps.supported_usage_flags.contains(U::TRANSFER_DST | U::COLOR_ATTACHMENT) {
            return Err(Error::NoDevice(format!(
                "this window's images take {:?}, and the viewer copies its view into them and draws its panel there (TRANSFER_DST, COLOR_ATTACHMENT)",
                caps.supported_usage_flags
            )));
        }
        gpu.wait_idle();
        self.framebuffers.clear();
        self.views.clear();
        self.drawn.clear();
        self.images.clear();
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        // Opaque where the surface takes it, else whatever it composites with.
        let alpha = [vk::CompositeAlphaFlagsKHR::OPAQUE, vk::CompositeAlphaFlagsKHR::INHERIT]
            .into_iter()
            .chain([vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED, vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED])
            .find(|&a| caps.supported_composite_alpha.contains(a))
            .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        self.readable = caps.supported_usage_flags.contains(U::TRANSFER_SRC);
        let usage = U::COLOR_ATTACHMENT | U::TRANSFER_DST | if self.readable { U::TRANSFER_SRC } else { U::empty() };
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(self.format)
            .image_color_space(vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(alpha)
            .present_mode(self.present_mode)
            .clipped(true)
            .old_swapchain(self.handle);
        // SAFETY: the old swapchain is retired by this call and nothing uses its images (waited above).
        let handle = unsafe { self.loader.create_swapchain(&info, None) }.vk("vkCreateSwapchainKHR")?;
        // SAFETY: retired above; a null handle is ignored.
        unsafe { self.loader.destroy_swapchain(self.handle, None) };
        self.handle = handle;
        self.extent = extent;
        // SAFETY: the swapchain is alive.
        self.images = unsafe { self.loader.get_swapchain_images(handle) }.vk("vkGetSwapchainImagesKHR")?;
        self.make_image_objects()?;
        self.generation += 1;
        Ok(true)
    }

    /// A view, a framebuffer and a "drawn" semaphore per image.
    fn make_image_objects(&mut self) -> Result<()> {
        for &image in &self.images {
            let view_info = vk::ImageViewCreateInfo::default()
                .image(image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(self.format)
                .subresource_range(color_range());
            // SAFETY: the image belongs to the live swapchain.
            let view = unsafe { self.gpu.device.create_image_view(&view_info, None) }.vk("vkCreateImageView")?;
            let view = Owned::new(&self.gpu, view, &format!("swapchain image {}", self.views.len()));
            self.gpu.name(image, &format!("swapchain image {}", self.views.len()));
            let views = [*view];
            self.views.push(view);
            let fb_info = vk::FramebufferCreateInfo::default()
                .render_pass(*self.render_pass)
                .attachments(&views)
                .width(self.extent.width)
                .height(self.extent.height)
                .layers(1);
            // SAFETY: the view and render pass are alive; the create info lives across the call.
            let fb = unsafe { self.gpu.device.create_framebuffer(&fb_info, None) }.vk("vkCreateFramebuffer")?;
            self.framebuffers.push(Owned::new(
                &self.gpu,
                fb,
                &format!("panel framebuffer {}", self.framebuffers.len()),
            ));
            // SAFETY: a plain create on a live device.
            let semaphore = unsafe { self.gpu.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .vk("vkCreateSemaphore")?;
            self.drawn.push(Owned::new(&self.gpu, semaphore, &format!("swapchain image {} drawn", self.drawn.len())));
        }
        Ok(())
    }

    pub fn acquire(&self, signal: vk::Semaphore) -> Result<Acquired> {
        // SAFETY: the swapchain and semaphore are alive; the semaphore has no signal pending
        // (its last frame's submission waited on it).
        match unsafe { self.loader.acquire_next_image(self.handle, u64::MAX, signal, vk::Fence::null()) } {
            // Suboptimal still signals the semaphore: draw it, recreate after presenting.
            Ok((index, _)) => Ok(Acquired::Image(index)),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(result) => Err(Error::Vulkan { call: "vkAcquireNextImageKHR", result }),
        }
    }

    /// Presents image `index` once its frame is drawn; false when the
    /// swapchain should be recreated: out of date, or suboptimal at
    /// another size than the surface's (some platforms call every present
    /// suboptimal, and recreating would wait for the device each frame).
    pub fn present(&self, index: u32) -> Result<bool> {
        let wait = [*self.drawn[index as usize]];
        let swapchains = [self.handle];
        let indices = [index];
        let info = vk::PresentInfoKHR::default().wait_semaphores(&wait).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the queue is locked; the image was acquired and its frame submitted to signal `wait`.
        match self.gpu.with_queue(|queue| unsafe { self.loader.queue_present(queue, &info) }) {
            Ok(false) => Ok(true),
            Ok(true) => {
                let (loader, surface) = surface(&self.gpu);
                // SAFETY: a query on the GPU's own surface.
                let caps = unsafe { loader.get_physical_device_surface_capabilities(self.gpu.physical, surface) }
                    .vk("surface capabilities")?;
                Ok(caps.current_extent.width == u32::MAX || caps.current_extent == self.extent)
            }
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
            Err(result) => Err(Error::Vulkan { call: "vkQueuePresentKHR", result }),
        }
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        self.gpu.wait_idle();
        self.framebuffers.clear();
        self.views.clear();
        // SAFETY: idle, and the views of its images are gone.
        unsafe { self.loader.destroy_swapchain(self.handle, None) };
    }
}

/// The render pass the panel draws with over the blitted view: its
/// image arrives in TRANSFER_DST_OPTIMAL and leaves in PRESENT_SRC.
fn panel_render_pass(gpu: &Arc<Gpu>, format: vk::Format) -> Result<Owned<vk::RenderPass>> {
    let attachment = vk::AttachmentDescription::default()
        .format(format)
        .samples(vk::SampleCountFlags::TYPE_1)
        .load_op(vk::AttachmentLoadOp::LOAD)
        .store_op(vk::AttachmentStoreOp::STORE)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        .final_layout(vk::ImageLayout::PRESENT_SRC_KHR);
    let color_ref =
        [vk::AttachmentReference::default().attachment(0).layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
    let subpass = vk::SubpassDescription::default()
        .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
        .color_attachments(&color_ref);
    let dependencies = [
        vk::SubpassDependency::default()
            .src_subpass(vk::SUBPASS_EXTERNAL)
            .dst_subpass(0)
            .src_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .dst_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE),
        vk::SubpassDependency::default()
            .src_subpass(0)
            .dst_subpass(vk::SUBPASS_EXTERNAL)
            .src_stage_mask(vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT)
            .src_access_mask(vk::AccessFlags::COLOR_ATTACHMENT_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags::TRANSFER)
            .dst_access_mask(vk::AccessFlags::TRANSFER_READ),
    ];
    let attachments = [attachment];
    let subpasses = [subpass];
    let info =
        vk::RenderPassCreateInfo::default().attachments(&attachments).subpasses(&subpasses).dependencies(&dependencies);
    // SAFETY: the create info and what it points to live across the call.
    let render_pass = unsafe { gpu.device.create_render_pass(&info, None) }.vk("vkCreateRenderPass")?;
    Ok(Owned::new(gpu, render_pass, "panel render pass"))
}

pub fn color_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// A full image barrier between two layouts.
pub fn barrier(
    gpu: &Gpu,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    (from, src_stage, src_access): (vk::ImageLayout, vk::PipelineStageFlags, vk::AccessFlags),
    (to, dst_stage, dst_access): (vk::ImageLayout, vk::PipelineStageFlags, vk::AccessFlags),
) {
    let barrier = [vk::ImageMemoryBarrier::default()
        .src_access_mask(src_access)
        .dst_access_mask(dst_access)
        .old_layout(from)
        .new_layout(to)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(color_range())];
    // SAFETY: `cmd` is recording outside a render pass; the image outlives the frame.
    unsafe {
        gpu.device.cmd_pipeline_barrier(cmd, src_stage, dst_stage, vk::DependencyFlags::empty(), &[], &[], &barrier)
    };
}
