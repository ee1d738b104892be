//! Compiles every shader in shaders-glsl/ to SPIR-V in OUT_DIR with shaderc.
//! A compile error fails the build with the file and line.

use std::path::Path;
use std::process::Command;

#[path = "src/shaders/compile.rs"]
mod compile;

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
    let out = std::env::var("OUT_DIR").unwrap();
    println!("cargo:rerun-if-changed=shaders-glsl");
    for entry in std::fs::read_dir("shaders-glsl").unwrap() {
        println!("cargo:rerun-if-changed={}", entry.unwrap().path().display());
    }
    match compile::compile_dir(Path::new("shaders-glsl")) {
        Ok(shaders) => {
            for (name, spirv) in shaders {
                std::fs::write(Path::new(&out).join(format!("{name}.spv")), spirv).unwrap();
            }
        }
        Err(errors) => {
            for e in errors.lines() {
                println!("cargo:warning={e}");
            }
            panic!("shader compilation failed:\n{errors}");
        }
    }
}
