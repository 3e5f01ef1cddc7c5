//! The `mbs` binary and closed or full standard output, with real pipes: a reader that stops
//! early (`mbs emit spec | head -1`, `mbs check spec | true`) ends the command quietly with
//! success; a full disk (`> /dev/full`) is one line on stderr and exit 1.

mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

use common::workspace;

#[test]
fn emit_into_a_reader_that_takes_one_line_ends_quietly() {
    let spec = workspace("pts-model/specs/pts2d.toml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbs"))
        .arg("emit")
        .arg(&spec)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let mut first = String::new();
    BufReader::new(child.stdout.take().expect("stdout"))
        .read_line(&mut first)
        .expect("read");
    // The reader is dropped here: the rest of the ~100 kB source hits a closed pipe.
    let out = child.wait_with_output().expect("wait");
    assert!(first.starts_with("// @generated"), "{first}");
    assert!(out.status.success(), "{:?}", out.status);
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
}

#[test]
fn check_into_a_closed_pipe_ends_quietly() {
    let spec = workspace("tests/specs/double_pendulum.toml");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mbs"))
        .arg("check")
        .arg(&spec)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // Like `| true`: close the reading end before mbs writes anything.
    drop(child.stdout.take());
    let out = child.wait_with_output().expect("wait");
    assert!(out.status.success(), "{:?}", out.status);
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
}

#[test]
fn a_full_disk_is_one_line_and_exit_1() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full exists on Linux");
    let spec = workspace("tests/specs/double_pendulum.toml");
    for command in ["check", "emit", "stats"] {
        let out = Command::new(env!("CARGO_BIN_EXE_mbs"))
            .arg(command)
            .arg(&spec)
            .stdout(Stdio::from(full.try_clone().expect("clone")))
            .output()
            .expect("run");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{command}: {stderr}");
        assert_eq!(stderr.lines().count(), 1, "{command}: {stderr}");
        assert!(
            stderr.starts_with("error: cannot write to standard output: No space left on device"),
            "{command}: {stderr}"
        );
    }
}
