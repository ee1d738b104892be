//! Which static libraries link shaderc on this machine.

use std::path::{Path, PathBuf};

/// The static libraries glslang and SPIRV-Tools have installed under, across
/// releases: glslang 11 and 12 split it into OGLCompiler, OSDependent,
/// MachineIndependent and GenericCodeGen, later releases fold the first two
/// in, and a few add glslang-default-resource-limits.
const FAMILY: [&str; 8] =
    ["glslang", "SPIRV", "MachineIndependent", "GenericCodeGen", "OSDependent", "OGLCompiler", "HLSL", "SPVRemapper"];

/// Whether `lib{name}.a` belongs to the glslang or SPIRV-Tools family.
fn in_family(name: &str) -> bool {
    FAMILY.contains(&name) || name.starts_with("glslang-") || name.starts_with("SPIRV-Tools")
}

/// The archives to link: `libshaderc_combined.a`, then every archive of
/// glslang's and SPIRV-Tools' family (each name from the first of `dirs`
/// that holds it). They are linked as one group, so their order does not
/// matter, and a member already in shaderc_combined (a self-contained one)
/// is not pulled in again. `dirs` are searched in order; each is given with
/// the file names it holds.
pub fn archives(dirs: &[(PathBuf, Vec<String>)]) -> Result<Vec<PathBuf>, String> {
    let name = |file: &str| file.strip_prefix("lib").and_then(|f| f.strip_suffix(".a")).map(str::to_string);
    let combined = dirs
        .iter()
        .find(|(_, files)| files.iter().any(|f| f == "libshaderc_combined.a"))
        .map(|(dir, _)| dir.join("libshaderc_combined.a"))
        .ok_or_else(|| {
            let searched: Vec<String> = dirs.iter().map(|(d, _)| d.display().to_string()).collect();
            format!(
                "no libshaderc_combined.a in {} (install shaderc's static library, e.g. Debian's libshaderc-dev and glslang-dev, or set SHADERC_LIB_DIR)",
                searched.join(", ")
            )
        })?;
    let mut found: Vec<(String, PathBuf)> = Vec::new();
    for (dir, files) in dirs {
        let mut names: Vec<String> = files.iter().filter_map(|f| name(f)).filter(|n| in_family(n)).collect();
        names.sort();
        for n in names {
            if !found.iter().any(|(m, _)| *m == n) {
                found.push((n.clone(), dir.join(format!("lib{n}.a"))));
            }
        }
    }
    Ok(std::iter::once(combined).chain(found.into_iter().map(|(_, path)| path)).collect())
}

/// A GNU linker script that links `archives` as one group: the text of a
/// `lib*.so` the linker reads in place of a library. Each path is quoted
/// (a space or a parenthesis in it stays part of it); one the script cannot
/// spell (not UTF-8, or with a double quote) is refused.
pub fn group_script(archives: &[PathBuf]) -> Result<String, String> {
    let mut paths = Vec::new();
    for p in archives {
        match p.to_str() {
            Some(s) if !s.contains('"') => paths.push(format!("\"{s}\"")),
            _ => return Err(format!("{} cannot be named in a linker script: move it (or set SHADERC_LIB_DIR) to a path in UTF-8 without a double quote", p.display())),
        }
    }
    Ok(format!("/* Written by fiberpencil-shaderc-link's build script. */\nGROUP ( {} )\n", paths.join(" ")))
}

/// The directories to search, in order: SHADERC_LIB_DIR where set, then the
/// usual library directories of Linux distributions.
pub fn candidate_dirs(shaderc_lib_dir: Option<&Path>, multiarch: &str) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = shaderc_lib_dir.map(Path::to_path_buf).into_iter().collect();
    for dir in [&format!("/usr/lib/{multiarch}"), "/usr/lib64", "/usr/lib", "/usr/local/lib", "/usr/local/lib64"] {
        dirs.push(PathBuf::from(dir));
    }
    dirs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn layout(dir: &str, files: &[&str]) -> (PathBuf, Vec<String>) {
        (PathBuf::from(dir), files.iter().map(|f| f.to_string()).collect())
    }

    fn names(archives: &[PathBuf]) -> Vec<String> {
        archives.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect()
    }

    /// Debian 12: glslang 11 with OGLCompiler and OSDependent, shared
    /// libraries and other files beside them.
    #[test]
    fn a_glslang_with_oglcompiler_and_osdependent() {
        let dir = layout(
            "/usr/lib/x86_64-linux-gnu",
            &[
                "libshaderc_combined.a",
                "libshaderc.so",
                "libshaderc_static.a",
                "libglslang.a",
                "libSPIRV.a",
                "libMachineIndependent.a",
                "libGenericCodeGen.a",
                "libOSDependent.a",
                "libOGLCompiler.a",
                "libHLSL.a",
                "libSPVRemapper.a",
                "libglslang-default-resource-limits.a",
                "libSPIRV-Tools.a",
                "libSPIRV-Tools-opt.a",
                "libpng.a",
                "libc.so",
            ],
        );
        let got = archives(&[dir]).unwrap();
        assert_eq!(got[0], PathBuf::from("/usr/lib/x86_64-linux-gnu/libshaderc_combined.a"));
        let mut rest = names(&got[1..]);
        rest.sort();
        let mut want = vec![
            "libGenericCodeGen.a",
            "libHLSL.a",
            "libMachineIndependent.a",
            "libOGLCompiler.a",
            "libOSDependent.a",
            "libSPIRV-Tools-opt.a",
            "libSPIRV-Tools.a",
            "libSPIRV.a",
            "libSPVRemapper.a",
            "libglslang-default-resource-limits.a",
            "libglslang.a",
        ];
        want.sort();
        assert_eq!(rest, want);
    }

    /// A newer glslang without OGLCompiler and OSDependent, SPIRV-Tools in
    /// another directory: each found where it is, neither asked for.
    #[test]
    fn a_glslang_without_them_and_spirv_tools_elsewhere() {
        let dirs = [
            layout(
                "/usr/local/lib",
                &[
                    "libshaderc_combined.a",
                    "libglslang.a",
                    "libSPIRV.a",
                    "libMachineIndependent.a",
                    "libGenericCodeGen.a",
                ],
            ),
            layout("/usr/lib64", &["libSPIRV-Tools.a", "libSPIRV-Tools-opt.a", "libglslang.a"]),
        ];
        let got = archives(&dirs).unwrap();
        let names = names(&got);
        assert!(!names.iter().any(|n| n.contains("OGLCompiler") || n.contains("OSDependent")), "{names:?}");
        assert!(got.contains(&PathBuf::from("/usr/lib64/libSPIRV-Tools-opt.a")));
        assert!(got.contains(&PathBuf::from("/usr/local/lib/libglslang.a")));
        assert!(!got.contains(&PathBuf::from("/usr/lib64/libglslang.a")), "the first directory's copy only");
        assert_eq!(got.len(), 7);
    }

    /// A self-contained shaderc_combined (the shaderc project's own build)
    /// links alone; none at all is one sentence naming what to install.
    #[test]
    fn a_self_contained_combined_and_none() {
        let got = archives(&[layout("/opt/sdk/lib", &["libshaderc_combined.a", "libvulkan.so"])]).unwrap();
        assert_eq!(got, [PathBuf::from("/opt/sdk/lib/libshaderc_combined.a")]);
        let err = archives(&[layout("/usr/lib", &["libglslang.a"]), layout("/usr/lib64", &[])]).unwrap_err();
        assert!(err.starts_with("no libshaderc_combined.a in /usr/lib, /usr/lib64 (install"), "{err}");
    }

    #[test]
    fn the_script_groups_every_archive_and_the_directories_start_with_the_override() {
        let script = group_script(&[PathBuf::from("/a b/libshaderc_combined.a"), PathBuf::from("/c(1)/libglslang.a")]);
        let script = script.unwrap();
        assert!(script.ends_with("GROUP ( \"/a b/libshaderc_combined.a\" \"/c(1)/libglslang.a\" )\n"), "{script}");
        assert!(group_script(&[PathBuf::from("/a\"b/libglslang.a")]).is_err());
        let dirs = candidate_dirs(Some(Path::new("/sdk/lib")), "x86_64-linux-gnu");
        assert_eq!(dirs[..2], [PathBuf::from("/sdk/lib"), PathBuf::from("/usr/lib/x86_64-linux-gnu")]);
    }
}
