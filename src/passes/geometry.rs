//! Pass 1: the level's tubes into the two G-buffers plus depth.

use std::sync::Arc;

use ash::vk;

use super::{Framebuffer, DEPTH_FORMAT};
use crate::error::Result;
use crate::fibers::tubes::Vertex;
use crate::gpu::pipeline::{self, Attachment, PassObjects, PipelineDesc};
use crate::gpu::{Buffer, Gpu};
use crate::shaders::Shaders;

/// What pass 1 clears to: white with linear depth 1 (far), no direction,
/// window depth 1, level -1 (none), so that background next to a fiber
/// becomes outline.
pub const CLEAR: [vk::ClearValue; 3] = [
    vk::ClearValue { color: vk::ClearColorValue { float32: [1.0, 1.0, 1.0, 1.0] } },
    vk::ClearValue { color: vk::ClearColorValue { float32: [0.0, 0.0, 1.0, -1.0] } },
    vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } },
];

/// A level's tubes on the GPU.
pub struct Mesh {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
}

impl Mesh {
    /// Binds this mesh with its level's descriptor set and draws it; with
    /// `level`, pushes the level index first (the geometry pass's shader).
    pub fn draw(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        layout: vk::PipelineLayout,
        set: vk::DescriptorSet,
        camera_offset: u32,
        level: Option<usize>,
    ) {
        if self.index_count == 0 {
            return;
        }
        let d = &gpu.device;
        unsafe {
            d.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &[set], &[camera_offset]);
            if let Some(level) = level {
                let level = level as i32;
                d.cmd_push_constants(cmd, layout, vk::ShaderStageFlags::FRAGMENT, 0, bytemuck::bytes_of(&level));
            }
            d.cmd_bind_vertex_buffers(cmd, 0, &[self.vertices.buffer], &[0]);
            d.cmd_bind_index_buffer(cmd, self.indices.buffer, 0, vk::IndexType::UINT32);
            d.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
        }
    }
}

pub struct GeometryPass {
    pub objects: PassObjects,
}

impl GeometryPass {
    /// `gbuffer`: the format of both G-buffers.
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders, gbuffer: vk::Format) -> Result<Self> {
        let target = Attachment::cleared_for_sampling(gbuffer);
        let depth = Attachment {
            format: DEPTH_FORMAT,
            load: vk::AttachmentLoadOp::CLEAR,
            initial: vk::ImageLayout::UNDEFINED,
            final_layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let render_pass = pipeline::render_pass(gpu, &[target, target], Some(depth))?;
        let set_layout = pipeline::set_layout(
            gpu,
            &[vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC, vk::DescriptorType::COMBINED_IMAGE_SAMPLER],
        )?;
        let layout = pipeline::pipeline_layout(gpu, set_layout, 4)?;
        let pipeline = pipeline::graphics_pipeline(
            gpu,
            &PipelineDesc {
                vertex: shaders.get("geometry.vert"),
                fragment: shaders.get("geometry.frag"),
                layout,
                render_pass,
                color_targets: 2,
                vertex_attributes: &[(0, 0), (1, 12)],
                vertex_stride: std::mem::size_of::<Vertex>() as u32,
                depth: true,
            },
        )?;
        Ok(GeometryPass { objects: PassObjects::new(gpu, render_pass, set_layout, layout, pipeline) })
    }

    /// Draws the given levels' meshes, each with its descriptor set and its
    /// level index, into the G-buffers (cleared first).
    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        target: Framebuffer,
        camera_offset: u32,
        levels: &[(vk::DescriptorSet, &Mesh, usize)],
    ) {
        let o = &self.objects;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(o.render_pass)
            .framebuffer(target.handle)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: target.extent })
            .clear_values(&CLEAR);
        unsafe {
            gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            gpu.device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, o.pipeline);
            pipeline::set_viewport(gpu, cmd, target.extent);
            for &(set, mesh, level) in levels {
                mesh.draw(gpu, cmd, o.layout, set, camera_offset, Some(level));
            }
            gpu.device.cmd_end_render_pass(cmd);
        }
    }
}
