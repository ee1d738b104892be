//! Compiles every shader in shaders-glsl/ to SPIR-V in OUT_DIR with shaderc.
//! A compile error fails the build with the file and line.

use std::path::Path;
use std::process::Command;

/// The commit the binary is built from, for the benchmark's reports;
/// "-dirty" when tracked files differ from it.
fn git_commit() -> String {
    let git = |args: &[&str]| {
        Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(commit) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
            format!("{commit}{}", if dirty { "-dirty" } else { "" })
        }
        None => "unknown".into(),
    }
}

fn main() {
    println!("cargo:rustc-env=FIBERPENCIL_COMMIT={}", git_commit());
    for watched in [".git/HEAD", ".git/index", ".git/refs/heads", "src"] {
        println!("cargo:rerun-if-changed={watched}");
    }
    let compiler = shaderc::Compiler::new().expect("shaderc is available");
    let out = std::env::var("OUT_DIR").unwrap();
    println!("cargo:rerun-if-changed=shaders-glsl");
    let mut failed = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir("shaders-glsl").unwrap().map(|e| e.unwrap().path()).collect();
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
        options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_include_callback(|name, _, _, _| {
            let path = Path::new("shaders-glsl").join(name);
            let content = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            Ok(shaderc::ResolvedInclude { resolved_name: path.display().to_string(), content })
        });
        // The file name as shaderc prints it is the path, so errors read `shaders-glsl/x.frag:12: ...`.
        match compiler.compile_into_spirv(&source, kind, &path.to_string_lossy(), "main", Some(&options)) {
            Ok(spirv) => std::fs::write(Path::new(&out).join(format!("{name}.spv")), spirv.as_binary_u8()).unwrap(),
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
