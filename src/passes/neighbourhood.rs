//! Pass 2: full screen; mean direction, silhouette and SSAO over the
//! neighbourhood of each pixel (Table 5.2): per level as the thesis, or
//! over every level at once (fused mode); as a fragment shader or a
//! compute shader (--post compute).

use ash::vk;

use super::{Format, PassDesc, Program, FLOAT4_FORMAT};
use crate::settings::Settings;
pub use crate::shaders::interface::NeighbourhoodParams;
use crate::shaders::interface::{NEIGHBOURHOOD as INTERFACE, NEIGHBOURHOOD_COMPUTE as COMPUTE_INTERFACE};

pub const NEIGHBOURHOOD: PassDesc = PassDesc {
    name: "neighbourhood",
    interface: &INTERFACE,
    program: Program::FullScreen { fragment: "neighbourhood.frag", depth: false },
    attachments: &[Format::Fixed(FLOAT4_FORMAT)],
    pencil_rules: false,
    fused: false,
};

pub const NEIGHBOURHOOD_FUSED: PassDesc = PassDesc { name: "neighbourhood (fused)", fused: true, ..NEIGHBOURHOOD };

pub const NEIGHBOURHOOD_COMPUTE: PassDesc = PassDesc {
    name: "neighbourhood (compute)",
    interface: &COMPUTE_INTERFACE,
    program: Program::Compute { shader: "neighbourhood.comp" },
    attachments: &[],
    pencil_rules: false,
    fused: false,
};

pub const NEIGHBOURHOOD_FUSED_COMPUTE: PassDesc =
    PassDesc { name: "neighbourhood (fused, compute)", fused: true, ..NEIGHBOURHOOD_COMPUTE };

/// The push constants for a target of `extent`.
pub fn params(s: &Settings, extent: vk::Extent2D) -> NeighbourhoodParams {
    NeighbourhoodParams {
        screen_width: extent.width as f32,
        screen_height: extent.height as f32,
        kernel_size: s.kernel_size,
        depth_threshold: s.depth_threshold,
        outline_size: s.outline_size,
        outline_depth_threshold: s.outline_depth_threshold,
        ssao_depth_threshold: s.ssao_depth_threshold,
        ssao_min_depth_distance: s.ssao_min_depth_distance,
        ssao_max_depth_distance: s.ssao_max_depth_distance,
        align_directions: s.aligned_directions as i32,
        global_occluders: s.global_occluders() as i32,
        level_outlines: s.level_outlines as i32,
    }
}
