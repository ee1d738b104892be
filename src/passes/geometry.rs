//! Pass 1: a level's tubes into the two G-buffers plus depth (also the
//! occluder pre-pass of `--ssao global`, into other targets).

use ash::vk;

use super::{Format, PassDesc, Program, DEPTH_FORMAT};
use crate::gpu::{Buffer, Gpu};
use crate::shaders::interface::TUBES;

/// The tube vertex's position (location 0) and segment direction (location 1).
const POSITION_AND_DIRECTION: &[(u32, u32)] = &[(0, 0), (1, 12)];

pub const GEOMETRY: PassDesc = PassDesc {
    name: "geometry",
    interface: &TUBES,
    program: Program::Tubes { vertex: "geometry.vert", fragment: "geometry.frag", attributes: POSITION_AND_DIRECTION },
    attachments: &[Format::GBuffer, Format::GBuffer, Format::Fixed(DEPTH_FORMAT)],
};

/// What pass 1 clears G-buffer 0 and 1 to: white with linear depth 1
/// (far); no direction, window depth 1, level -1 (none), so that
/// background next to a fiber becomes outline.
pub const CLEAR_GBUFFER0: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
pub const CLEAR_GBUFFER1: [f32; 4] = [0.0, 0.0, 1.0, -1.0];

/// A level's tubes on the GPU.
pub struct Mesh {
    pub vertices: Buffer,
    pub indices: Buffer,
    pub index_count: u32,
}

impl Mesh {
    /// Draws the mesh; the pipeline, its level's set and push constants
    /// are bound.
    pub fn draw(&self, gpu: &Gpu, cmd: vk::CommandBuffer) {
        // SAFETY: `cmd` is recording inside a render pass of a tube pipeline;
        // the buffers live until the frame's fence (the renderer waits before dropping them).
        unsafe {
            gpu.device.cmd_bind_vertex_buffers(cmd, 0, &[*self.vertices.buffer], &[0]);
            gpu.device.cmd_bind_index_buffer(cmd, *self.indices.buffer, 0, vk::IndexType::UINT32);
            gpu.device.cmd_draw_indexed(cmd, self.index_count, 1, 0, 0, 0);
        }
    }
}
