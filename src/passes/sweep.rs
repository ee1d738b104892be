//! Pass 3: full screen; the sweep along the mean direction into the final
//! image, with depth written from the shader so levels composite.

use crate::shaders::Shaders;
use std::sync::Arc;

use ash::vk;
use bytemuck::{Pod, Zeroable};

use super::{Framebuffer, DEPTH_FORMAT, FINAL_FORMAT};
use crate::error::Result;
use crate::gpu::pipeline::{self, Attachment, PassObjects, PipelineDesc};
use crate::gpu::Gpu;

/// What both sweep shaders' push constants start with, named as in the
/// thesis.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SweepCommon {
    pub screen_width: f32,
    pub screen_height: f32,
    pub kernel_size: i32,
    pub depth_threshold: f32,
    pub ssao_enabled: i32,
    pub sweep_step: f32,
    pub _pad: [f32; 2],
}

/// The push constants of sweep.frag: one level's colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct SweepParams {
    pub common: SweepCommon,
    pub uncertain_color: [f32; 4],
}

/// The push constants of sweep_fused.frag: every level's colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub struct FusedSweepParams {
    pub common: SweepCommon,
    pub level_colors: [[f32; 4]; 4],
}

pub struct SweepPass {
    /// Its render pass loads the final image; `clearing` clears it first
    /// (for the first level of a frame). Both are compatible with the pipeline.
    pub objects: PassObjects,
    gpu: Arc<Gpu>,
    pub clearing: vk::RenderPass,
}

impl SweepPass {
    /// `fragment` and the size of its push constants: sweep.frag with
    /// `SweepParams` (the thesis, per level) or sweep_fused.frag with
    /// `FusedSweepParams`.
    pub fn new(gpu: &Arc<Gpu>, shaders: &Shaders, fragment: &str, push_bytes: usize) -> Result<Self> {
        let attachments = |clear| [Attachment::kept(FINAL_FORMAT, clear), Attachment::kept(DEPTH_FORMAT, clear)];
        let [color, depth] = attachments(false);
        let render_pass = pipeline::render_pass(gpu, &[color], Some(depth))?;
        let [color, depth] = attachments(true);
        let clearing = pipeline::render_pass(gpu, &[color], Some(depth))?;
        // G-buffer 0, pass 2's output, G-buffer 1.
        let set_layout = pipeline::set_layout(gpu, &[vk::DescriptorType::COMBINED_IMAGE_SAMPLER; 3])?;
        let layout = pipeline::pipeline_layout(gpu, set_layout, push_bytes as u32)?;
        let pipeline = pipeline::graphics_pipeline(
            gpu,
            &PipelineDesc::fullscreen(shaders.get("fullscreen.vert"), shaders.get(fragment), layout, render_pass, true),
        )?;
        Ok(SweepPass {
            objects: PassObjects::new(gpu, render_pass, set_layout, layout, pipeline),
            gpu: gpu.clone(),
            clearing,
        })
    }

    /// Records the sweep; with `clear_to` the final image is first cleared
    /// to that colour (and far depth), and with no `params` nothing is drawn.
    pub fn record(
        &self,
        gpu: &Gpu,
        cmd: vk::CommandBuffer,
        target: Framebuffer,
        set: vk::DescriptorSet,
        params: Option<&[u8]>,
        clear_to: Option<[f32; 3]>,
    ) {
        let o = &self.objects;
        let clear = clear_to.map(|[r, g, b]| {
            [
                vk::ClearValue { color: vk::ClearColorValue { float32: [r, g, b, 1.0] } },
                vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } },
            ]
        });
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(if clear.is_some() { self.clearing } else { o.render_pass })
            .framebuffer(target.handle)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: target.extent })
            .clear_values(clear.as_ref().map_or(&[], |c| &c[..]));
        unsafe {
            gpu.device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            if let Some(params) = params {
                gpu.device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, o.pipeline);
                pipeline::set_viewport(gpu, cmd, target.extent);
                gpu.device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, o.layout, 0, &[set], &[]);
                gpu.device.cmd_push_constants(cmd, o.layout, vk::ShaderStageFlags::FRAGMENT, 0, params);
                gpu.device.cmd_draw(cmd, 3, 1, 0, 0);
            }
            gpu.device.cmd_end_render_pass(cmd);
        }
    }
}

impl Drop for SweepPass {
    fn drop(&mut self) {
        unsafe { self.gpu.device.destroy_render_pass(self.clearing, None) };
    }
}
