//! Helpers shared by the `pts` end-to-end tests (`cli.rs`, `hardening.rs`): running the binary,
//! a fresh temporary directory, and reading its JSON output.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// Run the `pts` binary of this build with `args`.
pub fn pts(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pts"))
        .args(args)
        .output()
        .expect("run pts")
}

/// An empty temporary directory for one test, `pts-<group>-<name>-<pid>` (removed first if a
/// previous run left it); `group` keeps the test files apart.
pub fn temp_dir(group: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pts-{group}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// The JSON object a successful run printed to stdout.
pub fn json(output: &Output) -> serde_json::Value {
    assert!(
        output.status.success(),
        "pts failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).expect("stdout is one JSON object")
}
