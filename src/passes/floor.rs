//! The benchmark's floor: every shown level's tubes in one pass with a
//! trivial shader into the final image, the cost of just drawing the
//! geometry.

use super::{Format, PassDesc, Program, FINAL_FORMAT};
use crate::settings::Tubes;
use crate::shaders::interface::TUBES;

pub const FLOOR: PassDesc = PassDesc {
    name: "floor",
    interface: &TUBES,
    program: Program::Tubes { vertex: "floor.vert", fragment: "floor.frag", kind: Tubes::Sided },
    attachments: &[Format::Fixed(FINAL_FORMAT), Format::Depth],
    pencil_rules: false,
    fused: false,
};
