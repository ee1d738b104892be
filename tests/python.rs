//! The Python package (python/): built with pip into the virtual
//! environment scripts/setup-debian.sh makes (target/python), then its
//! pytest suite (python/tests) compares it with this build's command line.

use std::path::Path;
use std::process::Command;

#[test]
fn the_python_package_renders_as_the_command_line_does() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let venv = root.join("target/python/bin");
    assert!(
        venv.join("python").exists(),
        "no Python environment at target/python: run scripts/setup-debian.sh (the README's test command does)"
    );
    // maturin, which pip's build runs, is in the environment's bin.
    let path = format!("{}:{}", venv.display(), std::env::var("PATH").unwrap_or_default());
    let install = Command::new(venv.join("pip"))
        .env("PATH", &path)
        .args(["install", "-q", "--disable-pip-version-check", "--no-build-isolation", "--no-deps"])
        .arg(root.join("python"))
        .output()
        .expect("pip runs");
    assert!(install.status.success(), "pip install python/ failed:\n{}", String::from_utf8_lossy(&install.stderr));
    let pytest = Command::new(venv.join("python"))
        .args(["-m", "pytest", "-q", "-p", "no:cacheprovider"])
        .arg(root.join("python/tests"))
        .env("FIBERPENCIL_BIN", env!("CARGO_BIN_EXE_fiberpencil"))
        // The validation layer on, in the package and in the command line it is compared with.
        .env("FIBERPENCIL_VALIDATION", "1")
        .output()
        .expect("pytest runs");
    assert!(
        pytest.status.success(),
        "pytest failed:\n{}{}",
        String::from_utf8_lossy(&pytest.stdout),
        String::from_utf8_lossy(&pytest.stderr)
    );
}
