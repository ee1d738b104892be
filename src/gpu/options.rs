//! What a `Gpu` is made with: the validation layer, the device, a window,
//! names for capture tools, and the choices a test or a benchmark forces
//! (workgroups, the kernel size as a constant, depth format).

/// The window a viewer draws into: the instance gets the display's surface
/// extensions, the device must present to it.
#[derive(Clone, Copy, Debug)]
pub struct WindowHandles {
    pub display: raw_window_handle::RawDisplayHandle,
    pub window: raw_window_handle::RawWindowHandle,
}

#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// Turn on VK_LAYER_KHRONOS_validation and record its messages.
    pub validation: bool,
    /// Pick the first device whose name contains this (case-insensitive).
    pub device: Option<String>,
    /// Create a surface for this window and a device that presents to it.
    pub window: Option<WindowHandles>,
    /// Name objects and label passes for capture tools where the loader has
    /// VK_EXT_debug_utils (always with validation).
    pub debug_names: bool,
    /// The compute passes' workgroup side, 8 or 16, where the device takes
    /// it [default: 16 where the device takes it, else 8].
    pub workgroup_side: Option<u32>,
    /// Pass 2's kernel size as a specialisation constant, so that the
    /// driver's compiler can unroll its loops [default: on; lavapipe
    /// neither gains nor loses by it, docs/PROFILING.md].
    pub specialise_kernel: Option<bool>,
    /// D16_UNORM depth targets, as on a device whose D32_SFLOAT is no
    /// sampled depth attachment (to test that fallback).
    pub depth16: bool,
}

impl GpuOptions {
    /// Options from the environment: FIBERPENCIL_VALIDATION=1 turns on the
    /// validation layer, FIBERPENCIL_DEVICE picks a device by name,
    /// FIBERPENCIL_DEBUG_NAMES=0 leaves objects unnamed (to measure what
    /// names and labels cost), FIBERPENCIL_SPECIALISE_KERNEL=1 or 0 makes
    /// pass 2's kernel size a specialisation constant or not.
    pub fn from_env() -> Self {
        GpuOptions {
            validation: std::env::var("FIBERPENCIL_VALIDATION").is_ok_and(|v| v == "1"),
            device: std::env::var("FIBERPENCIL_DEVICE").ok(),
            window: None,
            debug_names: std::env::var("FIBERPENCIL_DEBUG_NAMES").map_or(true, |v| v != "0"),
            workgroup_side: None,
            specialise_kernel: std::env::var("FIBERPENCIL_SPECIALISE_KERNEL").ok().map(|v| v == "1"),
            depth16: false,
        }
    }
}
