//! The `mbs` binary: `emit` is byte-for-byte reproducible across processes, `stats` reports
//! every function, and a bad spec fails with file:line:col.

use std::process::Command;

fn spec(relative: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(relative)
}

fn mbs(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mbs"))
        .args(args)
        .output()
        .expect("run mbs")
}

#[test]
fn emit_twice_gives_identical_bytes() {
    let path = spec("pts-model/specs/pts2d.toml");
    let first = mbs(&["emit".as_ref(), path.as_os_str()]);
    let second = mbs(&["emit".as_ref(), path.as_os_str()]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(first.stdout.starts_with(b"// @generated"));
    assert_eq!(first.stdout, second.stdout);
    let text = String::from_utf8_lossy(&first.stdout);
    assert!(text.contains("pub struct Pts2dParameters"));
    assert!(text.contains("impl ::mbs_runtime::Multibody for Pts2dModel"));
}

#[test]
fn stats_lists_every_function() {
    let path = spec("tests/specs/slider_crank.toml");
    let out = mbs(&["stats".as_ref(), path.as_os_str()]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for name in [
        "mass_matrix",
        "k ",
        "q ",
        "closing_conditions",
        "closing_jacobian",
        "gamma",
        "evaluate",
        "outputs",
        "potential_energy",
        "residual_jacobians",
    ] {
        assert!(
            text.lines().any(|l| l.starts_with(name)),
            "{name} missing in\n{text}"
        );
    }
}

#[test]
fn emit_reports_spec_errors_with_location() {
    let dir = std::env::temp_dir().join(format!("mbs-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[model]\nname = \"x\"\ndimension = \"planar\"\ngravity = [0, \"-gg\"]\n",
    )
    .expect("write");
    let out = mbs(&["emit".as_ref(), bad.as_os_str()]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(text.contains("bad.toml:4:"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}
