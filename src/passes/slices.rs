//! The slice pass: each slice of a volume (src/slices.rs) as a textured
//! rectangle into the G-buffers and their depth, before a geometry pass
//! draws the fibers over it with the depth test, so that fibers in front
//! hide the slice and fibers behind are hidden. A slice pixel holds white
//! plus its colour in G-buffer 0 (`SLICE_GREY`: no fiber's sweep takes it
//! as darker), its linear depth, no direction and the level `SLICE_LEVEL`;
//! pass 2 sees it as a surface without direction (it casts and takes
//! ambient occlusion, and a fiber in front of it is outlined against it,
//! but it makes no outline of its own) and pass 3 draws its colour times
//! its ambient occlusion.
//!
//! Below opacity 1 the slices are seen through instead (beyond the
//! thesis): the fibers' passes run without them, so that the fibers behind
//! a slice keep their look, and then the slice layer pass draws the
//! nearest slice's colour and window depth into a layer of its own, and
//! the slices-over pass mixes that colour by the opacity over the finished
//! picture wherever no fiber is in front of it.

use super::{Format, PassDesc, Program, FLOAT4_FORMAT};
use crate::shaders::interface::{SLICES, SLICES_OVER};

pub const SLICE_PASS: PassDesc = PassDesc {
    name: "slices",
    interface: &SLICES,
    program: Program::Slices { vertex: "slice.vert", fragment: "slice.frag" },
    attachments: &[Format::GBuffer, Format::GBuffer, Format::Depth],
    pencil_rules: false,
    fused: false,
};

/// See-through slices: the nearest slice's colour and window depth.
pub const SLICE_LAYER: PassDesc = PassDesc {
    name: "slice layer",
    interface: &SLICES,
    program: Program::Slices { vertex: "slice_layer.vert", fragment: "slice_layer.frag" },
    attachments: &[Format::Fixed(FLOAT4_FORMAT), Format::Depth],
    pencil_rules: false,
    fused: false,
};

/// What the slice layer is cleared to: no colour, window depth 1 (none).
pub const CLEAR_SLICE_LAYER: [f32; 4] = [0.0, 0.0, 0.0, 1.0];

/// See-through slices: the layer's colour mixed over the final image.
pub const SLICES_OVER_PASS: PassDesc = PassDesc {
    name: "slices over",
    interface: &SLICES_OVER,
    program: Program::Compute { shader: "slices_over.comp" },
    attachments: &[],
    pencil_rules: false,
    fused: false,
};
