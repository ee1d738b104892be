//! Pass 2: full screen; mean direction, silhouette and SSAO over the
//! neighbourhood of each pixel (Table 5.2).

use crate::shaders::Shaders;
use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};

use super::{Framebuffer, FLOAT4_FORMAT};
use crate::error::Result;
use crate::gpu::pipeline::{self, Attachment, PassObjects, PipelineDesc};
use crate::gpu::Gpu;

/// The push constants of neighbourhood.frag, named as in the thesis.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct NeighbourhoodParams {
    pub screen_width: f32,
    pub screen_height: f32,
    pub kernel_size: i32,
    pub depth_threshold: f32,
    pub outline_size: i32,
    pub outline_depth_threshold: f32,
    pub ssao_depth_threshold: f32,
    pub ssao_min_depth_distance: f32,
    pub ssao_max_depth_distance: f32,
    pub align_directions: i32,
    pub global_occluders: i32,
}

pub struct NeighbourhoodPass {
    pub objects: PassObjects,
}

impl NeighbourhoodPass {
    /// `fragment`: neighbourhood.frag (the thesis, per level) or
    /// neighbourhood_fused.frag (every level at once).
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders, fragment: &str) -> Result<Self> {
        let mut target = Attachment::cleared_for_sampling(FLOAT4_FORMAT);
        target.load = vk::AttachmentLoadOp::DONT_CARE; // every pixel is written
        let render_pass = pipeline::render_pass(gpu, &[target], None)?;
        // G-buffer 0, G-buffer 1, SSAO's occluders.
        let set_layout = pipeline::set_layout(gpu, &[vk::DescriptorType::COMBINED_IMAGE_SAMPLER; 3])?;
        let layout = pipeline::pipeline_layout(gpu, set_layout, std::mem::size_of::<NeighbourhoodParams>() as u32)?;
        let pipeline = pipeline::graphics_pipeline(
            gpu,
            &PipelineDesc::fullscreen(
                shaders.get("fullscreen.vert"),
                shaders.get(fragment),
                layout,
                render_pass,
                false,
            ),
        )?;
        Ok(NeighbourhoodPass { objects: PassObjects::new(gpu, render_pass, set_layout, layout, pipeline) })
    }

    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        target: Framebuffer,
        set: vk::DescriptorSet,
        params: &NeighbourhoodParams,
    ) {
        let o = &self.objects;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(o.render_pass)
            .framebuffer(target.handle)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: target.extent });
        unsafe {
            gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            gpu.device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, o.pipeline);
            pipeline::set_viewport(gpu, cmd, target.extent);
            gpu.device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, o.layout, 0, &[set], &[]);
            gpu.device.cmd_push_constants(cmd, o.layout, vk::ShaderStageFlags::FRAGMENT, 0, bytemuck::bytes_of(params));
            gpu.device.cmd_draw(cmd, 3, 1, 0, 0);
            gpu.device.cmd_end_render_pass(cmd);
        }
    }
}
