//! What the CLI's end-to-end tests share: the real binary, scratch files and its JSON output.
// Each test file uses its own subset.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `cybercar` binary with `args`.
pub fn cybercar(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cybercar"))
        .args(args)
        .output()
        .expect("the cybercar binary runs")
}

/// A scratch file `name` holding `contents`, in a directory of this test run's own (`tag` names
/// the test file).
pub fn scratch_in(tag: &str, name: &str, contents: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("cybercar-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// The JSON document on stdout of a run that succeeded.
pub fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is one JSON document")
}
