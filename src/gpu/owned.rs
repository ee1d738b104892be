//! The one ownership rule for Vulkan objects: every object is held by an
//! `Owned` (or by a struct of them, `Buffer` and `Image`) the moment it is
//! made, and destroyed when that drops; a struct's fields drop in
//! declaration order, so it declares what must go first first. A
//! constructor that fails half way drops what it made already, so nothing
//! leaks. Whoever owns objects the GPU may still use waits for the GPU
//! before they drop: the renderer waits for its frames' fences (in `Drop`,
//! `resize` and `set_scene`), the viewer for the device before it replaces
//! its swapchain or renderer. The device and instance themselves belong to
//! `Gpu`, which every `Owned` keeps alive.

use std::ops::Deref;
use std::sync::Arc;

use ash::vk;

use super::Gpu;

/// A Vulkan handle that a device can destroy.
pub trait Destroy: Copy + vk::Handle {
    /// # Safety
    /// The handle was made on `device`, no work the GPU still runs uses it,
    /// and it is destroyed only this once.
    unsafe fn destroy(self, device: &ash::Device);
}

macro_rules! destroy_with {
    ($($ty:ty => $destroy:ident),* $(,)?) => {
        $(impl Destroy for $ty {
            unsafe fn destroy(self, device: &ash::Device) {
                // SAFETY: the caller upholds `Destroy::destroy`'s contract.
                unsafe { device.$destroy(self, None) }
            }
        })*
    };
}

destroy_with!(
    vk::Buffer => destroy_buffer,
    vk::CommandPool => destroy_command_pool,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::Fence => destroy_fence,
    vk::Framebuffer => destroy_framebuffer,
    vk::Image => destroy_image,
    vk::ImageView => destroy_image_view,
    vk::Pipeline => destroy_pipeline,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::QueryPool => destroy_query_pool,
    vk::RenderPass => destroy_render_pass,
    vk::Sampler => destroy_sampler,
    vk::Semaphore => destroy_semaphore,
    vk::ShaderModule => destroy_shader_module,
);

/// A handle destroyed on drop; dereferences to the handle.
pub struct Owned<T: Destroy> {
    gpu: Arc<Gpu>,
    raw: T,
}

impl<T: Destroy> Owned<T> {
    /// Takes `raw`, just made on `gpu`'s device and held nowhere else, and
    /// gives it `name` for capture tools and validation messages.
    pub fn new(gpu: &Arc<Gpu>, raw: T, name: &str) -> Self {
        gpu.name(raw, name);
        Owned { gpu: gpu.clone(), raw }
    }
}

impl<T: Destroy> Deref for Owned<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.raw
    }
}

impl<T: Destroy> Drop for Owned<T> {
    fn drop(&mut self) {
        // SAFETY: `new` took the only copy of a handle made on this device;
        // the module's rule makes owners wait for the GPU before dropping.
        unsafe { self.raw.destroy(&self.gpu.device) }
    }
}
