//! Thin wrappers over Vulkan: one concept a file.

pub mod context;
pub mod limits;
pub mod memory;
pub mod options;
pub mod owned;
pub mod pipeline;
pub mod statistics;
pub mod timestamps;

pub use context::{DeviceInfo, Gpu, GpuOptions};
pub use memory::{Buffer, Image};
pub use owned::Owned;
pub use statistics::{Counters, Statistics};
pub use timestamps::{PassTime, Timestamps};
