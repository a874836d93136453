//! Helpers for the end-to-end tests: locating the workspace binaries (`CARGO_BIN_EXE_*` exists
//! only in the owning package) and running them.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Path of a workspace binary in the target directory of the running test.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> -> target/<profile>/<name>
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile dir");
    let p = dir.join(name);
    assert!(p.exists(), "binary {} not built; run `cargo build --release --workspace` or `cargo test --release --workspace`", p.display());
    p
}

/// Runs a workspace binary with arguments and returns its output.
pub fn run(name: &str, args: &[&str]) -> Output {
    Command::new(bin(name))
        .args(args)
        .output()
        .expect("binary runs")
}

/// Workspace root (for scene files).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}
