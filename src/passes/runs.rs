//! The fiber runs pass, the pencil style's (with fiber runs), between
//! passes 2 and 3: full screen; whether each pixel has a fiber run and
//! SSAO's factor averaged along it, per level or for every level at once
//! (fused mode). Pass 3 reads them at each pixel and around it. A fragment
//! pass with --post compute too: it reads 15 texels a pixel at most, none
//! that a tile would share much.

use ash::vk;

use super::{Format, PassDesc, Program};
use crate::shaders::interface::RUNS as INTERFACE;

/// Whether the pixel has a fiber run (x: 0 or 1), SSAO's factor along it (y).
pub const RUNS_FORMAT: vk::Format = vk::Format::R32G32_SFLOAT;

pub const RUNS: PassDesc = PassDesc {
    name: "runs",
    interface: &INTERFACE,
    program: Program::FullScreen { fragment: "runs.frag", depth: false },
    attachments: &[Format::Fixed(RUNS_FORMAT)],
    pencil_rules: false,
    fused: false,
};

pub const RUNS_FUSED: PassDesc = PassDesc {
    name: "runs (fused)",
    program: Program::FullScreen { fragment: "runs_fused.frag", depth: false },
    ..RUNS
};
