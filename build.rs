//! Compiles every shader in shaders-glsl/ to SPIR-V in OUT_DIR with shaderc.
//! A compile error fails the build with the file and line.

use std::path::Path;

fn main() {
    let compiler = shaderc::Compiler::new().expect("shaderc is available");
    let out = std::env::var("OUT_DIR").unwrap();
    println!("cargo:rerun-if-changed=shaders-glsl");
    let mut failed = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir("shaders-glsl")
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        let kind = match path.extension().and_then(|e| e.to_str()) {
            Some("vert") => shaderc::ShaderKind::Vertex,
            Some("frag") => shaderc::ShaderKind::Fragment,
            Some("comp") => shaderc::ShaderKind::Compute,
            _ => continue,
        };
        println!("cargo:rerun-if-changed={}", path.display());
        let source = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_str().unwrap();
        let mut options = shaderc::CompileOptions::new().unwrap();
        options.set_target_env(
            shaderc::TargetEnv::Vulkan,
            shaderc::EnvVersion::Vulkan1_2 as u32,
        );
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        // The file name as shaderc prints it is the path, so errors read `shaders-glsl/x.frag:12: ...`.
        match compiler.compile_into_spirv(
            &source,
            kind,
            &path.to_string_lossy(),
            "main",
            Some(&options),
        ) {
            Ok(spirv) => std::fs::write(
                Path::new(&out).join(format!("{name}.spv")),
                spirv.as_binary_u8(),
            )
            .unwrap(),
            Err(e) => failed.push(e.to_string()),
        }
    }
    if !failed.is_empty() {
        for f in &failed {
            println!("cargo:warning={}", f.replace('\n', " | "));
        }
        panic!("shader compilation failed:\n{}", failed.join("\n"));
    }
}
