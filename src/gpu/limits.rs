//! What the renderer asks of a device beyond what Vulkan 1.0 guarantees,
//! checked before the device is made: each shortfall one sentence, all of
//! them at once, where otherwise a driver would fail later or, worse, draw
//! something else.
//!
//! - The tube passes draw every fiber with one indirect draw, its table
//!   entry at its firstInstance (multiDrawIndirect, drawIndirectFirstInstance).
//! - Their index pattern names the end cap's vertices from `TUBE_END_CAP`
//!   (0x7fff_fff0): maxDrawIndexedIndexValue must reach it, or the device
//!   must have fullDrawIndexUint32, which is then turned on (Vulkan
//!   guarantees 2^24 - 1 only).
//! - The compute passes run 16x16 workgroups (256 invocations; Vulkan
//!   guarantees 128) where the device takes them, else 8x8 (a
//!   specialisation constant of their shaders).
//! - The largest push-constant block must fit maxPushConstantsSize.
//! - Its Vulkan version must take the shaders' SPIR-V version (1.5, from
//!   Vulkan 1.2: build.rs compiles for it).
//! - Each target's format must take the uses the passes make of it in
//!   optimal tiling (storage for the compute passes' images, ...); the
//!   depth targets are D32_SFLOAT where it is a sampled depth attachment,
//!   else D16_UNORM, which Vulkan guarantees is.

use ash::vk;

use crate::passes::{DEPTH_FORMAT, FINAL_FORMAT, FLOAT4_FORMAT};
use crate::shaders::interface::{INTERFACES, TUBE_END_CAP};

/// The compute passes' workgroup side (the specialisation constants
/// `interface::WORKGROUP_X` and `WORKGROUP_Y`, the compute shaders' local_size) where the
/// device takes it, else `FALLBACK_WORKGROUP_SIDE` (64 invocations, within
/// what Vulkan guarantees).
pub const WORKGROUP_SIDE: u32 = 16;
pub const FALLBACK_WORKGROUP_SIDE: u32 = 8;
/// The depth targets' format where `DEPTH_FORMAT` cannot be one.
pub const FALLBACK_DEPTH_FORMAT: vk::Format = vk::Format::D16_UNORM;

/// What the device must be made with, beyond what it always is, and how
/// the passes run on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Enable {
    /// Index values up to 2^32 - 1 (maxDrawIndexedIndexValue is below `TUBE_END_CAP`).
    pub full_draw_index_uint32: bool,
    /// The compute passes' workgroups are this square.
    pub workgroup_side: u32,
    /// The depth targets' format: D32_SFLOAT, or D16_UNORM (which every
    /// device takes as a sampled depth attachment) where D32_SFLOAT is not.
    pub depth_format: vk::Format,
}

impl Default for Enable {
    fn default() -> Self {
        Enable { full_draw_index_uint32: false, workgroup_side: WORKGROUP_SIDE, depth_format: DEPTH_FORMAT }
    }
}

/// Whether the device runs `side` x `side` workgroups.
pub fn takes_workgroups(limits: &vk::PhysicalDeviceLimits, side: u32) -> bool {
    let size = limits.max_compute_work_group_size;
    limits.max_compute_work_group_invocations >= side * side && size[0] >= side && size[1] >= side
}

/// The formats the targets and textures use, and what each must take.
fn formats() -> Vec<(vk::Format, vk::FormatFeatureFlags, &'static str)> {
    use vk::FormatFeatureFlags as F;
    vec![
        (FLOAT4_FORMAT, F::COLOR_ATTACHMENT | F::SAMPLED_IMAGE | F::STORAGE_IMAGE, "the RGBA32F G-buffers and pass 2"),
        (vk::Format::R16G16B16A16_SFLOAT, F::COLOR_ATTACHMENT | F::SAMPLED_IMAGE, "the RGBA16F G-buffers"),
        (crate::passes::runs::RUNS_FORMAT, F::COLOR_ATTACHMENT | F::SAMPLED_IMAGE, "the fiber runs pass"),
        (FINAL_FORMAT, F::COLOR_ATTACHMENT | F::STORAGE_IMAGE | F::SAMPLED_IMAGE, "the final image and the slices"),
        (vk::Format::R32_SFLOAT, F::STORAGE_IMAGE | F::SAMPLED_IMAGE, "the compute sweep's depth"),
    ]
}

/// What `limits`, `features` and the optimal-tiling features of each
/// format (`format`) lack; or what to enable.
pub fn check(
    (api_version, limits): (u32, &vk::PhysicalDeviceLimits),
    features: &vk::PhysicalDeviceFeatures,
    format: &dyn Fn(vk::Format) -> vk::FormatFeatureFlags,
) -> Result<Enable, Vec<String>> {
    let mut lacks = Vec::new();
    let spirv = crate::shaders::builtin_spirv_version();
    let version = |v: u32| format!("{}.{}", (v >> 16) & 0xff, (v >> 8) & 0xff);
    // SPIR-V 1.0 from Vulkan 1.0, 1.3 from 1.1, 1.5 from 1.2, 1.6 from 1.3,
    // of the version the device runs for this instance.
    let api_version = api_version.min(super::context::API_VERSION);
    let (major, minor) = (vk::api_version_major(api_version), vk::api_version_minor(api_version));
    let takes = match (major, minor) {
        (1, 0) => 0x1_0000,
        (1, 1) => 0x1_0300,
        (1, 2) => 0x1_0500,
        _ => 0x1_0600,
    };
    if spirv > takes {
        lacks.push(format!(
            "it runs Vulkan {major}.{minor}, which takes SPIR-V up to {}, and the shaders are SPIR-V {}",
            version(takes),
            version(spirv)
        ));
    }
    for (has, feature) in [
        (features.multi_draw_indirect, "multiDrawIndirect"),
        (features.draw_indirect_first_instance, "drawIndirectFirstInstance"),
    ] {
        if has != vk::TRUE {
            lacks.push(format!("it lacks {feature}, which the tube passes' indirect draws need"));
        }
    }
    let highest_index = TUBE_END_CAP + 3;
    let full_index = limits.max_draw_indexed_index_value < highest_index;
    if full_index && features.full_draw_index_uint32 != vk::TRUE {
        lacks.push(format!(
            "its index values reach {:#x} (maxDrawIndexedIndexValue), the tube passes' index pattern {highest_index:#x}, and it lacks fullDrawIndexUint32",
            limits.max_draw_indexed_index_value
        ));
    }
    let workgroup_side =
        if takes_workgroups(limits, WORKGROUP_SIDE) { WORKGROUP_SIDE } else { FALLBACK_WORKGROUP_SIDE };
    let push = INTERFACES.iter().filter_map(|i| i.push).map(|b| (b.size, b.rust_name)).max();
    if let Some((bytes, block)) = push.filter(|&(bytes, _)| bytes as u32 > limits.max_push_constants_size) {
        lacks.push(format!(
            "its push constants hold {} bytes (maxPushConstantsSize), {block} takes {bytes}",
            limits.max_push_constants_size
        ));
    }
    let depth = vk::FormatFeatureFlags::DEPTH_STENCIL_ATTACHMENT | vk::FormatFeatureFlags::SAMPLED_IMAGE;
    let depth_format = match format(DEPTH_FORMAT).contains(depth) {
        true => DEPTH_FORMAT,
        false => FALLBACK_DEPTH_FORMAT,
    };
    if !format(depth_format).contains(depth) {
        lacks.push(format!(
            "{depth_format:?} lacks {:?} in optimal tiling, which the depth targets need",
            depth & !format(depth_format)
        ));
    }
    for (f, needed, what) in formats() {
        let missing = needed & !format(f);
        if !missing.is_empty() {
            lacks.push(format!("{f:?} lacks {missing:?} in optimal tiling, which {what} need"));
        }
    }
    match lacks.is_empty() {
        true => Ok(Enable { full_draw_index_uint32: full_index, workgroup_side, depth_format }),
        false => Err(lacks),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vulkan 1.0's guarantees where fiberpencil needs no more, and what
    /// it needs beyond them.
    fn a_device() -> (vk::PhysicalDeviceLimits, vk::PhysicalDeviceFeatures) {
        let limits = vk::PhysicalDeviceLimits {
            max_draw_indexed_index_value: u32::MAX,
            max_compute_work_group_invocations: 1024,
            max_compute_work_group_size: [1024, 1024, 64],
            max_push_constants_size: 128,
            ..Default::default()
        };
        let features = vk::PhysicalDeviceFeatures {
            multi_draw_indirect: vk::TRUE,
            draw_indirect_first_instance: vk::TRUE,
            ..Default::default()
        };
        (limits, features)
    }

    const API: u32 = vk::API_VERSION_1_2;

    #[test]
    fn a_vulkan_1_1_device_cannot_take_the_shaders() {
        let (limits, features) = a_device();
        let lacks = check((vk::API_VERSION_1_1, &limits), &features, &everything).unwrap_err();
        assert_eq!(lacks, ["it runs Vulkan 1.1, which takes SPIR-V up to 1.3, and the shaders are SPIR-V 1.5"]);
        assert!(check((vk::API_VERSION_1_3, &limits), &features, &everything).is_ok());
    }

    fn everything(_: vk::Format) -> vk::FormatFeatureFlags {
        vk::FormatFeatureFlags::from_raw(!0)
    }

    #[test]
    fn a_device_with_what_is_needed_passes() {
        let (limits, features) = a_device();
        assert_eq!(check((API, &limits), &features, &everything), Ok(Enable::default()));
    }

    #[test]
    fn a_24_bit_index_range_needs_full_draw_index_uint32() {
        let (mut limits, mut features) = a_device();
        limits.max_draw_indexed_index_value = (1 << 24) - 1;
        let lacks = check((API, &limits), &features, &everything).unwrap_err();
        assert_eq!(lacks.len(), 1);
        assert!(lacks[0].contains("0xffffff (maxDrawIndexedIndexValue)") && lacks[0].contains("fullDrawIndexUint32"));
        features.full_draw_index_uint32 = vk::TRUE;
        assert_eq!(
            check((API, &limits), &features, &everything),
            Ok(Enable { full_draw_index_uint32: true, ..Default::default() })
        );
    }

    #[test]
    fn every_shortfall_is_named_at_once() {
        let (mut limits, mut features) = a_device();
        limits.max_compute_work_group_invocations = 128;
        limits.max_push_constants_size = 64;
        features.multi_draw_indirect = vk::FALSE;
        let no_depth = |f: vk::Format| match f {
            DEPTH_FORMAT | FALLBACK_DEPTH_FORMAT => vk::FormatFeatureFlags::SAMPLED_IMAGE,
            _ => everything(f),
        };
        let lacks = check((API, &limits), &features, &no_depth).unwrap_err();
        assert_eq!(lacks.len(), 3, "{lacks:#?}");
        assert!(lacks[0].contains("multiDrawIndirect"));
        let takes =
            format!("FusedSweepParams takes {}", std::mem::size_of::<crate::shaders::interface::FusedSweepParams>());
        assert!(lacks[1].contains("hold 64 bytes") && lacks[1].contains(&takes), "{}", lacks[1]);
        assert!(lacks[2].contains("D16_UNORM lacks DEPTH_STENCIL_ATTACHMENT"), "{}", lacks[2]);
    }

    /// Where D32_SFLOAT is no sampled depth attachment, the depth targets are D16_UNORM.
    #[test]
    fn the_depth_targets_fall_back_to_d16() {
        let (limits, features) = a_device();
        assert_eq!(check((API, &limits), &features, &everything).unwrap().depth_format, DEPTH_FORMAT);
        let no_d32 = |f: vk::Format| match f {
            DEPTH_FORMAT => vk::FormatFeatureFlags::SAMPLED_IMAGE,
            _ => everything(f),
        };
        assert_eq!(check((API, &limits), &features, &no_d32).unwrap().depth_format, vk::Format::D16_UNORM);
    }

    /// Below 256 invocations the compute passes run 8x8 workgroups, which
    /// every device takes.
    #[test]
    fn small_workgroups_fall_back_to_8x8() {
        let (mut limits, features) = a_device();
        limits.max_compute_work_group_invocations = 128;
        let enable = check((API, &limits), &features, &everything).unwrap();
        assert_eq!(enable.workgroup_side, FALLBACK_WORKGROUP_SIDE);
        limits.max_compute_work_group_invocations = 256;
        limits.max_compute_work_group_size = [128, 8, 64];
        assert_eq!(check((API, &limits), &features, &everything).unwrap().workgroup_side, 8);
        assert!(takes_workgroups(
            &vk::PhysicalDeviceLimits {
                max_compute_work_group_invocations: 128,
                max_compute_work_group_size: [128, 128, 64],
                ..Default::default()
            },
            8
        ));
    }
}
