//! Every command's bad-input path: a located error (file:line:col) for a broken scenario, a
//! clear message and exit 2 for bad options, never a panic.

mod common;

use common::{fresh_dir, mbs, workspace};

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_malformed_scenario_is_located() {
    let dir = fresh_dir("errors_scenario");
    let scenario = dir.join("bad.toml");
    std::fs::write(
        &scenario,
        "[[scenarios]]\nname = \"x\"\nt_end = 1\n[scenarios.inputs]\nF_rod = 1\nF_road = { type = \"bump\", start = 0 }\n",
    )
    .unwrap();
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    for command in ["simulate", "equilibrium", "modes", "linearize"] {
        let mut args = vec![
            command.as_ref(),
            spec.as_os_str(),
            "--scenario".as_ref(),
            scenario.as_os_str(),
        ];
        if matches!(command, "simulate" | "linearize") {
            args.extend(["--out".as_ref(), dir.as_os_str()]);
        }
        let out = mbs(&args);
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{command}: {text}");
        assert!(text.contains("bad.toml:5:1"), "{command}: {text}");
        assert!(text.contains("unknown input `F_rod`"), "{command}: {text}");
        assert!(text.contains("did you mean `F_road`?"), "{command}: {text}");
        assert!(text.contains("bad.toml:6:10"), "{command}: {text}");
        assert!(
            text.contains("a `bump` signal needs `duration`"),
            "{command}: {text}"
        );
        assert!(!text.contains("panicked"), "{command}: {text}");
    }
    // Nothing half-written.
    assert!(!dir.join("x.csv").exists());
}

#[test]
fn bad_options_exit_with_2_and_say_why() {
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let scenario = workspace("examples/quarter_car/bump.toml");
    let cases: [(&[&std::ffi::OsStr], &str); 4] = [
        (
            &[
                "simulate".as_ref(),
                spec.as_os_str(),
                "--scenario".as_ref(),
                "nope".as_ref(),
            ],
            "--scenario `nope` is neither a file nor a scenario",
        ),
        (
            &["simulate".as_ref(), spec.as_os_str()],
            "has no `[[scenarios]]`; give one with --scenario FILE",
        ),
        (
            &[
                "modes".as_ref(),
                spec.as_os_str(),
                "--set".as_ref(),
                "k_ss=1".as_ref(),
            ],
            "unknown parameter `k_ss`",
        ),
        (
            &[
                "simulate".as_ref(),
                spec.as_os_str(),
                "--scenario".as_ref(),
                scenario.as_os_str(),
                "--set".as_ref(),
                "k_s".as_ref(),
            ],
            "expected NAME=VALUE",
        ),
    ];
    for (args, message) in cases {
        let out = mbs(args);
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {text}");
        assert!(text.contains(message), "{args:?}: {text}");
    }
}

#[test]
fn a_broken_spec_is_located_for_every_command() {
    let dir = fresh_dir("errors_spec");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[model]\nname = \"x\"\ndimension = \"planar\"\ngravity = [0, \"-gg\"]\n",
    )
    .unwrap();
    for command in ["simulate", "equilibrium", "modes", "linearize"] {
        let out = mbs(&[command.as_ref(), bad.as_os_str()]);
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(1), "{command}: {text}");
        assert!(text.contains("bad.toml:4:"), "{command}: {text}");
    }
}
