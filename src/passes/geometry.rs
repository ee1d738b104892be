//! Pass 1: a level's tubes into the two G-buffers plus depth (also the
//! occluder pre-pass of `--ssao global`, into other targets).

use super::{Format, PassDesc, Program};
use crate::settings::Tubes;
use crate::shaders::interface::TUBES;

pub const GEOMETRY: PassDesc = PassDesc {
    name: "geometry",
    interface: &TUBES,
    program: Program::Tubes { vertex: "geometry.vert", fragment: "geometry.frag", kind: Tubes::Sided },
    attachments: &[Format::GBuffer, Format::GBuffer, Format::Depth],
    pencil_rules: false,
    fused: false,
};

/// Pass 1 with round tubes (`--tubes round`): a quad a segment, each
/// fragment on the segment's capsule, writing what pass 1 writes there.
pub const GEOMETRY_ROUND: PassDesc = PassDesc {
    name: "geometry",
    program: Program::Tubes { vertex: "round_tube.vert", fragment: "round_tube.frag", kind: Tubes::Round },
    ..GEOMETRY
};

/// What pass 1 clears G-buffer 0 and 1 to: white with linear depth 1
/// (far); no direction, window depth 1, level -1 (none), so that
/// background next to a fiber becomes outline.
pub const CLEAR_GBUFFER0: [f32; 4] = [1.0, 1.0, 1.0, 1.0];
pub const CLEAR_GBUFFER1: [f32; 4] = [0.0, 0.0, 1.0, -1.0];
