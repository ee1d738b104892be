//! The benchmark's floor: every enabled level's tubes in one pass with a
//! trivial shader into a single colour target, the cost of just drawing
//! the geometry.

use std::sync::Arc;

use ash::vk;

use super::geometry::{GeometryPass, Mesh};
use super::sweep::SweepPass;
use super::Framebuffer;
use crate::error::Result;
use crate::fibers::tubes::Vertex;
use crate::gpu::pipeline::{self, PipelineDesc};
use crate::gpu::Gpu;
use crate::shaders::Shaders;

pub struct FloorPass {
    gpu: Arc<Gpu>,
    pipeline: vk::Pipeline,
}

impl FloorPass {
    /// Uses the geometry pass's layout (its level descriptor sets) and the
    /// sweep's clearing render pass (the final image and its depth).
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders, geometry: &GeometryPass, sweep: &SweepPass) -> Result<Self> {
        let pipeline = pipeline::graphics_pipeline(
            gpu,
            &PipelineDesc {
                vertex: shaders.get("floor.vert"),
                fragment: shaders.get("floor.frag"),
                layout: geometry.objects.layout,
                render_pass: sweep.clearing,
                color_targets: 1,
                vertex_attributes: &[(0, 0)],
                vertex_stride: std::mem::size_of::<Vertex>() as u32,
                depth: true,
            },
        )?;
        Ok(FloorPass { gpu: gpu.clone(), pipeline })
    }

    pub fn record(
        &self,
        cmd: vk::CommandBuffer,
        render_pass: vk::RenderPass,
        layout: vk::PipelineLayout,
        target: Framebuffer,
        camera_offset: u32,
        levels: &[(vk::DescriptorSet, &Mesh, usize)],
    ) {
        let gpu = &self.gpu;
        let clear = [
            vk::ClearValue { color: vk::ClearColorValue { float32: [1.0; 4] } },
            vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } },
        ];
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(render_pass)
            .framebuffer(target.handle)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: target.extent })
            .clear_values(&clear);
        unsafe {
            gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            gpu.device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline);
            pipeline::set_viewport(gpu, cmd, target.extent);
            for &(set, mesh, _) in levels {
                mesh.draw(gpu, cmd, layout, set, camera_offset, None);
            }
            gpu.device.cmd_end_render_pass(cmd);
        }
    }
}

impl Drop for FloorPass {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_pipeline(self.pipeline, None) };
    }
}
