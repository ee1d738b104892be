//! Finds shaderc's and glslang's static libraries (src/discover.rs) and
//! links them, as one group written to a linker script in OUT_DIR, into
//! everything that depends on this crate.

use std::path::{Path, PathBuf};

#[path = "src/discover.rs"]
mod discover;

fn main() {
    println!("cargo:rerun-if-env-changed=SHADERC_LIB_DIR");
    println!("cargo:rerun-if-changed=src/discover.rs");
    let override_dir = std::env::var_os("SHADERC_LIB_DIR").map(PathBuf::from);
    let multiarch = format!("{}-linux-gnu", std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_else(|_| "x86_64".into()));
    let dirs: Vec<(PathBuf, Vec<String>)> = discover::candidate_dirs(override_dir.as_deref(), &multiarch)
        .into_iter()
        .filter_map(|dir| {
            let files = std::fs::read_dir(&dir).ok()?;
            let names = files.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect();
            Some((dir, names))
        })
        .collect();
    let archives = discover::archives(&dirs).unwrap_or_else(|e| panic!("{e}"));
    // Again when an archive changes or goes (a glslang upgrade may drop some).
    for archive in &archives {
        println!("cargo:rerun-if-changed={}", archive.display());
    }
    let script = discover::group_script(&archives).unwrap_or_else(|e| panic!("{e}"));
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    std::fs::write(Path::new(&out).join("libfiberpencil_shaderc.so"), script).unwrap();
    println!("cargo:rustc-link-search=native={}", out.display());
    println!("cargo:rustc-link-lib=dylib=fiberpencil_shaderc");
    println!("cargo:rustc-link-lib=dylib=stdc++");
}
