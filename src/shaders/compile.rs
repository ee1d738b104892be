//! Compiles the GLSL in shaders-glsl/ to SPIR-V with shaderc: at build time
//! (build.rs includes this file) and at run time, when the viewer reloads
//! its shaders. `#include "x.glsl"` finds a generated interface header
//! (src/shaders/interface.rs) first, then a file beside the shader.

use std::path::Path;

/// Every .vert, .frag and .comp file in `dir`, compiled, as (file name,
/// SPIR-V) sorted by name; or every error, each naming its file and line
/// (`shaders-glsl/sweep.frag:35: error: ...`), one per line. `generated`
/// holds the interface headers as (include name, text).
pub fn compile_dir(dir: &Path, generated: &[(String, String)]) -> Result<Vec<(String, Vec<u8>)>, String> {
    let compiler = shaderc::Compiler::new().map_err(|e| format!("shaderc could not start: {e}"))?;
    let listing = std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut paths: Vec<_> = listing.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    let mut compiled = Vec::new();
    let mut failed = Vec::new();
    for path in paths {
        let kind = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => shaderc::ShaderKind::Vertex,
            Some("frag") => shaderc::ShaderKind::Fragment,
            Some("comp") => shaderc::ShaderKind::Compute,
            _ => continue,
        };
        let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let source = match std::fs::read_to_string(&path) {
            Ok(source) => source,
            Err(e) => {
                failed.push(format!("{}: {e}", path.display()));
                continue;
            }
        };
        let variants = VARIANTS.iter().filter(|(_, of, _)| *of == name).map(|(n, _, d)| (n.to_string(), Some(*d)));
        for (name, define) in std::iter::once((name.clone(), None)).chain(variants) {
            match compile_one(&compiler, (&path, &source, kind), define, dir, generated) {
                Ok(spirv) => compiled.push((name, spirv)),
                Err(e) => failed.push(e),
            }
        }
    }
    compiled.sort();
    if failed.is_empty() {
        Ok(compiled)
    } else {
        Err(failed.join("\n"))
    }
}

/// Shaders compiled from another's source with a define: a pass's fused
/// mode, whose interface (bindings and push constants) differs, from the
/// pass's one source.
pub const VARIANTS: &[(&str, &str, &str)] =
    &[("sweep_fused.frag", "sweep.frag", "FUSED"), ("sweep_fused.comp", "sweep.comp", "FUSED")];

/// `source` (of `path`, a `kind` shader) compiled, with `define` defined.
fn compile_one(
    compiler: &shaderc::Compiler,
    (path, source, kind): (&Path, &str, shaderc::ShaderKind),
    define: Option<&str>,
    dir: &Path,
    generated: &[(String, String)],
) -> Result<Vec<u8>, String> {
    let mut options = shaderc::CompileOptions::new().map_err(|e| format!("shaderc could not start: {e}"))?;
    if let Some(d) = define {
        options.add_macro_definition(d, None);
    }
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    // Names stay in the SPIR-V, so src/shaders/reflect.rs can check them.
    options.set_generate_debug_info();
    options.set_include_callback(|name, _, _, _| {
        if let Some((_, text)) = generated.iter().find(|(n, _)| n == name) {
            let resolved_name = format!("{name} (generated from src/shaders/interface.rs)");
            return Ok(shaderc::ResolvedInclude { resolved_name, content: text.clone() });
        }
        let path = dir.join(name);
        let content = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        Ok(shaderc::ResolvedInclude { resolved_name: path.display().to_string(), content })
    });
    // shaderc prints the name it is given, so errors read `shaders-glsl/x.frag:12: ...`.
    match compiler.compile_into_spirv(source, kind, &path.to_string_lossy(), "main", Some(&options)) {
        Ok(spirv) => Ok(spirv.as_binary_u8().to_vec()),
        Err(e) => Err(e.to_string().trim_end().to_string()),
    }
}
