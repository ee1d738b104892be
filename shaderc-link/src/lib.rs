//! Links shaderc into whatever depends on this crate (fiberpencil, its
//! build script and its Python package): build.rs finds
//! `libshaderc_combined.a` and the static libraries the installed glslang
//! and SPIRV-Tools provide, and links them as one group. The shaderc crate
//! links nothing of its own (.cargo/config.toml overrides its build
//! script), because its build script cannot link a distribution's
//! shaderc, whose combined library leaves glslang out.
//!
//! The discovery is `discover`, a function of the directories' listings,
//! tested here against the layouts of several glslang releases.

pub mod discover;
