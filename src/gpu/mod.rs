//! Thin wrappers over Vulkan: one concept a file.

pub mod context;
pub mod memory;
pub mod owned;
pub mod pipeline;
pub mod timestamps;

pub use context::{DeviceInfo, Gpu, GpuOptions};
pub use memory::{Buffer, Image};
pub use owned::Owned;
pub use timestamps::{PassTime, Timestamps};
