//! Passes 2 and 3 as compute shaders (--post compute): one dispatch over
//! the image in 16x16 workgroups.

use crate::shaders::Shaders;
use std::sync::Arc;

use ash::vk;

use crate::error::{Result, VkContext};
use crate::gpu::pipeline;
use crate::gpu::Gpu;

pub const NEIGHBOURHOOD: &str = "neighbourhood.comp";
pub const SWEEP: &str = "sweep.comp";
pub const NEIGHBOURHOOD_FUSED: &str = "neighbourhood_fused.comp";
pub const SWEEP_FUSED: &str = "sweep_fused.comp";

/// Pass 2's bindings: G-buffer 0, G-buffer 1, SSAO's occluders (not read
/// in fused mode), the output.
pub const NEIGHBOURHOOD_BINDINGS: [vk::DescriptorType; 4] = [
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::STORAGE_IMAGE,
];
/// Pass 3's bindings: G-buffer 0, pass 2's output, G-buffer 1 (levels, in
/// fused mode),
/// the final colour and the pass's depth.
pub const SWEEP_BINDINGS: [vk::DescriptorType; 5] = [
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
    vk::DescriptorType::STORAGE_IMAGE,
    vk::DescriptorType::STORAGE_IMAGE,
];

pub struct ComputePass {
    gpu: Arc<Gpu>,
    pub set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    pipeline: vk::Pipeline,
}

impl ComputePass {
    pub fn new(
        gpu: &Arc<Gpu>,
        shaders: &Shaders,
        shader: &str,
        bindings: &[vk::DescriptorType],
        push_bytes: usize,
    ) -> Result<Self> {
        let set_layout = pipeline::set_layout(gpu, bindings)?;
        let layout = pipeline::pipeline_layout_for(gpu, set_layout, push_bytes as u32, vk::ShaderStageFlags::COMPUTE)?;
        let module = pipeline::shader_module(gpu, shaders.get(shader))?;
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module)
            .name(c"main");
        let info = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout)];
        let created = unsafe { gpu.device.create_compute_pipelines(vk::PipelineCache::null(), &info, None) };
        unsafe { gpu.device.destroy_shader_module(module, None) };
        let pipeline = created.map_err(|(_, r)| r).vk("vkCreateComputePipelines")?[0];
        Ok(ComputePass { gpu: gpu.clone(), set_layout, layout, pipeline })
    }

    pub fn dispatch(&self, cmd: vk::CommandBuffer, set: vk::DescriptorSet, push: &[u8], extent: vk::Extent2D) {
        let d = &self.gpu.device;
        unsafe {
            d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline);
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.layout, 0, &[set], &[]);
            d.cmd_push_constants(cmd, self.layout, vk::ShaderStageFlags::COMPUTE, 0, push);
            d.cmd_dispatch(cmd, extent.width.div_ceil(16), extent.height.div_ceil(16), 1);
        }
    }
}

impl Drop for ComputePass {
    fn drop(&mut self) {
        unsafe {
            self.gpu.device.destroy_pipeline(self.pipeline, None);
            self.gpu.device.destroy_pipeline_layout(self.layout, None);
            self.gpu.device.destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}
