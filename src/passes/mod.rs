//! The three passes of thesis 5.8, one file each.

pub mod compute;
pub mod floor;
pub mod geometry;
pub mod neighbourhood;
pub mod sweep;

use ash::vk;

/// Both G-buffers (Table 5.1) by default; `Renderer::with_gbuffer` takes
/// RGBA16F instead (docs/BENCHMARKS.md compares them).
pub const GBUFFER_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
/// The neighbourhood pass's output (Table 5.2) and the random textures.
pub const FLOAT4_FORMAT: vk::Format = vk::Format::R32G32B32A32_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const FINAL_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;

/// A framebuffer and its size, what every pass records into.
#[derive(Clone, Copy)]
pub struct Framebuffer {
    pub handle: vk::Framebuffer,
    pub extent: vk::Extent2D,
}
