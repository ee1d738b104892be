//! Pass 3: full screen; the sweep along the mean direction into the final
//! image, with depth written from the shader so levels composite: per
//! level as the thesis or for every level at once (fused mode), as a
//! fragment shader or a compute shader (--post compute).

use ash::vk;

use super::{Format, PassDesc, Program, FINAL_FORMAT};
use crate::settings::{ColorBy, Settings};
use crate::shaders::interface as i;
pub use crate::shaders::interface::{FusedSweepParams, SweepCommon, SweepParams};

pub const SWEEP: PassDesc = PassDesc {
    name: "sweep",
    interface: &i::SWEEP,
    program: Program::FullScreen { fragment: "sweep.frag", depth: true },
    attachments: &[Format::Fixed(FINAL_FORMAT), Format::Depth],
    pencil_rules: true,
    fused: false,
};

pub const SWEEP_FUSED: PassDesc = PassDesc {
    name: "sweep (fused)",
    interface: &i::SWEEP_FUSED,
    program: Program::FullScreen { fragment: "sweep_fused.frag", depth: true },
    ..SWEEP
};

pub const SWEEP_COMPUTE: PassDesc = PassDesc {
    name: "sweep (compute)",
    interface: &i::SWEEP_COMPUTE,
    program: Program::Compute { shader: "sweep.comp" },
    attachments: &[],
    ..SWEEP
};

pub const SWEEP_FUSED_COMPUTE: PassDesc = PassDesc {
    name: "sweep (fused, compute)",
    interface: &i::SWEEP_FUSED_COMPUTE,
    program: Program::Compute { shader: "sweep_fused.comp" },
    ..SWEEP_COMPUTE
};

/// What both sweeps push first, and the fiber runs pass all it pushes.
pub fn common(s: &Settings, extent: vk::Extent2D, zoom: f32) -> SweepCommon {
    let kernel_size = s.sweep_size.unwrap_or(s.kernel_size);
    SweepCommon {
        screen_width: extent.width as f32,
        screen_height: extent.height as f32,
        kernel_size,
        depth_threshold: s.depth_threshold,
        ssao_enabled: s.ssao as i32,
        sweep_step: s.sweep_step(zoom),
        wash: s.wash,
        taper_step: s.taper / (kernel_size + 1) as f32,
        rules: s.rules.0,
        ssao_strength: s.ssao_strength,
        direction_colors: (s.color_by == ColorBy::Direction) as i32,
        _pad: [0; 1],
    }
}

/// The push constants for one level drawn in `color`, on a target of
/// `extent`, the camera at `zoom`.
pub fn params(s: &Settings, extent: vk::Extent2D, zoom: f32, [r, g, b]: [f32; 3]) -> SweepParams {
    SweepParams { common: common(s, extent, zoom), uncertain_color: [r, g, b, 1.0] }
}

/// The push constants in fused mode: every level's colour, by level index.
pub fn fused_params(s: &Settings, extent: vk::Extent2D, zoom: f32, colors: &[[f32; 3]]) -> FusedSweepParams {
    let mut level_colors = [[0.0; 4]; 4];
    for (slot, &[r, g, b]) in level_colors.iter_mut().zip(colors) {
        *slot = [r, g, b, 1.0];
    }
    FusedSweepParams { common: common(s, extent, zoom), level_colors }
}
