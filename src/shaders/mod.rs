//! The SPIR-V of every pass: built into the binary by build.rs, or
//! compiled again from shaders-glsl/ at run time.

pub mod compile;
pub mod interface;
pub mod reflect;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

macro_rules! builtin {
    ($($name:literal),* $(,)?) => {
        &[$(($name, include_bytes!(concat!(env!("OUT_DIR"), "/", $name, ".spv")))),*]
    };
}

/// The shaders the passes use, by file name.
const BUILTIN: &[(&str, &[u8])] = builtin!(
    "floor.frag",
    "floor.vert",
    "fullscreen.vert",
    "geometry.frag",
    "geometry.vert",
    "neighbourhood.comp",
    "neighbourhood.frag",
    "occlusion_cull.comp",
    "occlusion_tiles.comp",
    "round_tube.frag",
    "round_tube.vert",
    "runs.frag",
    "runs_fused.frag",
    "slice.frag",
    "slice.vert",
    "slice_layer.frag",
    "slice_layer.vert",
    "slices_over.comp",
    "sweep.comp",
    "sweep.frag",
    "sweep_fused.comp",
    "sweep_fused.frag",
    "tube_probe.comp",
);

/// A module's SPIR-V version: its second word, 0x00MMmm00.
fn spirv_version(spirv: &[u8]) -> u32 {
    spirv.get(4..8).map_or(0, |w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
}

/// The highest SPIR-V version of the built-in shaders (read in place).
pub fn builtin_spirv_version() -> u32 {
    BUILTIN.iter().map(|(_, s)| spirv_version(s)).max().unwrap_or(0)
}

/// SPIR-V by shader file name.
#[derive(Clone, Debug)]
pub struct Shaders {
    spirv: BTreeMap<String, Vec<u8>>,
}

impl Shaders {
    /// The shaders compiled into the binary.
    pub fn builtin() -> Self {
        Shaders { spirv: BUILTIN.iter().map(|(name, spirv)| (name.to_string(), spirv.to_vec())).collect() }
    }

    /// Compiles every shader in `dir` again; fails with the compiler's
    /// messages, or when a shader the passes need is missing.
    pub fn compile(dir: &Path) -> Result<Self, String> {
        let spirv: BTreeMap<String, Vec<u8>> = compile::compile_dir(dir, &interface::headers()?)?.into_iter().collect();
        let missing: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).filter(|n| !spirv.contains_key(*n)).collect();
        if !missing.is_empty() {
            return Err(format!("{} lacks {}", dir.display(), missing.join(", ")));
        }
        Ok(Shaders { spirv })
    }

    /// The SPIR-V of `name` (a file name in shaders-glsl/).
    pub fn get(&self, name: &str) -> &[u8] {
        self.spirv.get(name).unwrap_or_else(|| panic!("{name} is one of the built-in shaders"))
    }
}

/// Where the shader sources of this build are: shaders-glsl/ in the
/// source tree it was built from.
pub fn source_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders-glsl")
}
