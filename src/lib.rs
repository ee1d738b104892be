//! fiberpencil: DTI fiber tracts drawn in the illustrative pencil style of
//! Hermosilla's thesis ("Visualización Ilustrativa de Fibras Cerebrales",
//! 2011), showing each fiber's uncertainty level, on raw Vulkan.

// Every unsafe block says why it is sound (src/gpu/owned.rs gives the
// ownership rule most of them rely on).
#![warn(clippy::undocumented_unsafe_blocks)]

// Links shaderc, which src/shaders/compile.rs uses (shaderc-link/).
use fiberpencil_shaderc_link as _;

pub mod animation;
pub mod bench;
pub mod camera;
pub mod cli;
pub mod error;
pub mod fibers;
pub mod frame;
pub mod gpu;
pub mod image;
pub mod marker;
pub mod output;
pub mod passes;
pub mod pictures;
pub mod progress;
pub mod qc;
pub mod scene;
pub mod session;
pub mod settings;
pub mod shaders;
pub mod sheet;
pub mod slices;
pub mod stats;
pub mod style;
pub mod text;
pub mod texture;
pub mod values;
pub mod viewer;
pub mod volume;

pub use error::{Error, Result};
