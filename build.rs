//! Compiles every shader in shaders-glsl/ to SPIR-V in OUT_DIR with shaderc,
//! with the interface headers generated from src/shaders/interface.rs; a
//! compile error fails the build with the file and line. Also stamps the
//! commit the binary is built from.
//!
//! The stamp has to watch src/ (a Rust edit makes the tree dirty), which
//! reruns this script on every edit; the shaders are compiled again only
//! when their sources, the interfaces or this compiler changed.

use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::Path;
use std::process::Command;

// Links shaderc (shaderc-link/).
use fiberpencil_shaderc_link as _;

#[path = "src/shaders/compile.rs"]
mod compile;
// The script uses the GLSL side only.
#[allow(dead_code)]
#[path = "src/shaders/interface.rs"]
mod interface;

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
    for watched in [".git/HEAD", ".git/index", ".git/refs/heads", "src", "shaders-glsl"] {
        println!("cargo:rerun-if-changed={watched}");
    }
    let headers = interface::headers().unwrap_or_else(|e| panic!("an interface block is laid out wrongly: {e}"));
    let mut sources: Vec<_> = std::fs::read_dir("shaders-glsl").unwrap().map(|e| e.unwrap().path()).collect();
    sources.sort();
    let mut key = DefaultHasher::new();
    for path in &sources {
        println!("cargo:rerun-if-changed={}", path.display());
        (path, std::fs::read(path).unwrap()).hash(&mut key);
    }
    (&headers, include_str!("src/shaders/compile.rs"), include_str!("build.rs")).hash(&mut key);
    let key = format!("{:016x}\n", key.finish());

    let out = Path::new(&std::env::var("OUT_DIR").unwrap()).to_path_buf();
    let stamp = out.join("shaders.key");
    if std::fs::read_to_string(&stamp).is_ok_and(|k| k == key) {
        return;
    }
    match compile::compile_dir(Path::new("shaders-glsl"), &headers) {
        Ok(shaders) => {
            for (name, spirv) in shaders {
                std::fs::write(out.join(format!("{name}.spv")), spirv).unwrap();
            }
            std::fs::write(stamp, key).unwrap();
        }
        Err(errors) => {
            for e in errors.lines() {
                println!("cargo:warning={e}");
            }
            panic!("shader compilation failed:\n{errors}");
        }
    }
}
