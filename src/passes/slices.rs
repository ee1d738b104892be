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

use super::{Format, PassDesc, Program, DEPTH_FORMAT};
use crate::shaders::interface::SLICES;

pub const SLICE_PASS: PassDesc = PassDesc {
    name: "slices",
    interface: &SLICES,
    program: Program::Slices { vertex: "slice.vert", fragment: "slice.frag" },
    attachments: &[Format::GBuffer, Format::GBuffer, Format::Fixed(DEPTH_FORMAT)],
    pencil_rules: false,
};
