// Each test crate uses a subset of the helpers.
#![allow(dead_code)]

//! Helpers the end-to-end tests share: the sibling binaries of `grains-analyze`, a recorded
//! `grains run`, and one numeric column of an Arrow IPC table written by `grains-analyze --out`.

use arrow::array::{Float64Array, UInt64Array, UInt8Array};
use arrow::ipc::reader::FileReader;
use std::path::{Path, PathBuf};

/// A binary built beside `grains-analyze` (`grains`, `grains-record`).
pub fn sibling(name: &str) -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_grains-analyze")).with_file_name(name)
}

/// Column `name` (float, unsigned or flag) of every batch of the Arrow file, as f64.
pub fn column(file: &Path, name: &str) -> Vec<f64> {
    let r = FileReader::try_new(std::fs::File::open(file).unwrap(), None).unwrap();
    let mut out = Vec::new();
    for b in r {
        let b = b.unwrap();
        let c = b.column_by_name(name).unwrap_or_else(|| panic!("{name}"));
        if let Some(f) = c.as_any().downcast_ref::<Float64Array>() {
            out.extend(f.values().iter().copied());
        } else if let Some(u) = c.as_any().downcast_ref::<UInt64Array>() {
            out.extend(u.values().iter().map(|&v| v as f64));
        } else {
            let u = c.as_any().downcast_ref::<UInt8Array>().unwrap();
            out.extend(u.values().iter().map(|&v| f64::from(v)));
        }
    }
    out
}

/// `grains run SCENE --run-id RUN ARGS... --record DIR` with `CI=true`; panics unless it succeeds.
/// The recording is `DIR/RUN/run.mcap`.
pub fn run_recorded(scene: &Path, run: &str, args: &[&str], dir: &Path) {
    let st = std::process::Command::new(sibling("grains"))
        .arg("run")
        .arg(scene)
        .args(["--run-id", run])
        .args(args)
        .arg("--record")
        .arg(dir)
        .env("CI", "true")
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(st.success(), "grains run: {st}");
}
