//! `pts` under the conditions issue 13 lists: comfort numbers that must not depend on the
//! output rate or go silently to zero, result files that are complete and accounted for in a
//! manifest, and standard output that is closed early or cannot be written.

use std::path::PathBuf;
use std::process::{Command, Stdio};

mod common;

use common::{json, pts};

/// [`common::temp_dir`] for this file's tests.
fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("hardening", name)
}

/// Loosened error control (as in `cli.rs`) to stay fast in a debug build.
const FAST: [&str; 4] = ["--rtol", "1e-6", "--atol", "1e-10"];

#[test]
fn the_peak_does_not_depend_on_the_output_rate_and_the_manifest_lists_the_files() {
    let sparse_dir = temp_dir("rate-sparse");
    let dense_dir = temp_dir("rate-dense");
    // An earlier run's leftovers: a file this run does not write and an old manifest.
    std::fs::create_dir_all(&dense_dir).unwrap();
    std::fs::write(dense_dir.join("old_figure.png"), b"stale").unwrap();
    std::fs::write(dense_dir.join("manifest.json"), b"{\"files\": []}").unwrap();
    let run = |dir: &PathBuf, rate: &str| {
        let mut args = vec!["simulate", "--json", "--rate", rate, "--set", "m_c=1000"];
        args.extend(["--out", dir.to_str().unwrap()]);
        args.extend(FAST);
        json(&pts(&args))
    };
    // 0.1 Hz samples t = 0 and t = 10 s only: the old summary, taken from the samples, reported
    // 6.6 mg here and "does not exceed 10 mg".
    let sparse = run(&sparse_dir, "0.1");
    let dense = run(&dense_dir, "1000");
    let peak = |s: &serde_json::Value, field: &str| s[field].as_f64().unwrap();
    for field in [
        "peak_abs_acc_mg",
        "peak_abs_acc_mg_5_10",
        "rms_abs_acc_mg_5_10",
    ] {
        // The integrator's steps do not depend on the sample rate (samples come from the dense
        // output), so the numbers agree to rounding; 1e-9 relative leaves room for none else.
        let (a, b) = (peak(&sparse, field), peak(&dense, field));
        assert!(
            (a - b).abs() <= 1e-9 * b,
            "{field}: {a} at 0.1 Hz, {b} at 1 kHz"
        );
    }
    assert_eq!(sparse["exceeds_10mg"], true);
    // Independent of the summary code: the largest |a| among the 10 001 CSV samples of the
    // 1 kHz run lies below the step-based peak by at most ½ |a''| (0.5 ms)² ≈ 0.04 mg.
    let csv = std::fs::read_to_string(dense_dir.join("pts2d_scenario.csv")).unwrap();
    let sampled = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    let step_peak = peak(&sparse, "peak_abs_acc_mg");
    assert!(sampled > 10.0, "{sampled}");
    assert!(
        step_peak >= sampled - 1e-9 && step_peak - sampled < 0.05,
        "{step_peak} vs sampled {sampled}"
    );

    // The manifest: written last, lists exactly this run's files with their sizes.
    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dense_dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["program"], "pts");
    assert_eq!(manifest["version"], env!("CARGO_PKG_VERSION"));
    assert!(
        manifest["command"]
            .as_array()
            .unwrap()
            .iter()
            .any(|a| a == "m_c=1000"),
        "{manifest}"
    );
    let files = manifest["files"].as_array().unwrap();
    let names: Vec<&str> = files.iter().map(|f| f["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "pts2d_scenario.csv",
            "fig5_disturbance.png",
            "fig5_disturbance.svg",
            "fig6_cabin_acceleration.png",
            "fig6_cabin_acceleration.svg"
        ]
    );
    for file in files {
        let path = dense_dir.join(file["name"].as_str().unwrap());
        let size = std::fs::metadata(&path).unwrap().len();
        assert_eq!(file["bytes"].as_u64(), Some(size), "{}", path.display());
    }
    let m_c = manifest["run"]["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "m_c")
        .unwrap();
    assert_eq!(m_c["value"], 1000.0);
    assert_eq!(manifest["run"]["rate_hz"], 1000.0);
    assert_eq!(
        manifest["run"]["summary"]["peak_abs_acc_mg"],
        dense["peak_abs_acc_mg"]
    );
    // The stale file is still there, but not in the manifest; no temporary file is left.
    assert!(dense_dir.join("old_figure.png").exists());
    for entry in std::fs::read_dir(&dense_dir).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(".pts-tmp-"), "{name} left behind");
    }
    std::fs::remove_dir_all(&sparse_dir).unwrap();
    std::fs::remove_dir_all(&dense_dir).unwrap();
}

#[test]
fn a_run_that_ends_before_the_window_reports_null_and_warns() {
    let dir = temp_dir("t-end-3");
    let mut args = vec!["simulate", "--json", "--t-end", "3", "--rate", "10"];
    args.extend(["--out", dir.to_str().unwrap()]);
    args.extend(FAST);
    let out = pts(&args);
    let summary = json(&out);
    assert!(summary["peak_abs_acc_mg_5_10"].is_null(), "{summary}");
    assert!(summary["rms_abs_acc_mg_5_10"].is_null(), "{summary}");
    // The start-up transient peaks at about 0.3 s, inside 0–3 s.
    assert!(summary["peak_abs_acc_mg"].as_f64().unwrap() > 10.0);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("warning: the run ends at 3 s, before the 5–10 s window"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_out_path_that_is_a_file_is_rejected_before_simulating() {
    let file = temp_dir("out-file");
    std::fs::write(&file, b"not a directory").unwrap();
    // 1000 s of simulated time would take minutes in a debug build: the check comes first.
    let out = pts(&[
        "simulate",
        "--t-end",
        "1000",
        "--rate",
        "1",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("exists and is not a directory"), "{stderr}");
    assert_eq!(std::fs::read(&file).unwrap(), b"not a directory");
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn a_closed_pipe_ends_quietly() {
    for args in [&["modes"][..], &["equilibrium", "--json"]] {
        // The reading end is closed before pts starts (`pts modes | true`), so its first
        // write fails whatever the timing: dropping it after the spawn raced with a fast
        // command, whose output could fit into the pipe's buffer first (exit 0, seen in CI).
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let child = Command::new(env!("CARGO_BIN_EXE_pts"))
            .args(args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.is_empty(), "{args:?}: {stderr}");
        // 128 + SIGPIPE, the shell's code for a program ended by a broken pipe.
        assert_eq!(out.status.code(), Some(141), "{args:?}");
    }
}

#[test]
fn a_full_disk_is_a_one_line_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .expect("/dev/full (Linux) is needed for this test");
    let out = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args(["equilibrium"])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("error: cannot write to standard output: No space left on device"),
        "{stderr}"
    );
}

#[test]
fn invalid_parameters_are_rejected_by_name_on_both_solvers() {
    for solver in ["generated", "generic"] {
        for (setting, message) in [
            (
                "m_c=-1",
                "parameter `m_c` = -1 rejected: the mass of body `cabin_body` must be positive, found -1 kg",
            ),
            (
                "m_c=0",
                "parameter `m_c` = 0 rejected: the mass of body `cabin_body` must be positive, found 0 kg",
            ),
            // The derived damping d_A = sqrt(k_A) is where the NaN appears.
            (
                "k_A=-1e6",
                "parameter `k_A` = -1000000 rejected: d_A, derived from k_A, became NaN",
            ),
            // Set directly, the damper itself must not be negative.
            (
                "d_A=-5",
                "the damping of `stroke_spring_1` must not be negative, found -5 N s/m",
            ),
            // I_A = m_A L_A² / 12 follows m_A.
            ("m_A=-10", "the mass of body `rod_body_1` must be positive"),
            ("k_betaB=1e400", "`k_betaB=1e400`: the value must be finite"),
        ] {
            let out = pts(&["equilibrium", "--solver", solver, "--set", setting]);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{solver} {setting}: {stderr}");
            assert!(stderr.contains(message), "{solver} {setting}: {stderr}");
            assert!(out.stdout.is_empty(), "{solver} {setting}");
        }
    }
}

#[test]
fn a_parameter_outside_its_spec_range_is_rejected_by_name_before_simulating() {
    // pts2d.toml annotates `L_A = { value = 0.3, min_exclusive = 0, unit = "m" }`; a negative
    // rod length breaks no mass or inertia (I_A = m_A L_A² / 12 stays positive), so only the
    // range catches it. The list of settable names is no help for a wrong value.
    for solver in ["generated", "generic"] {
        let out = pts(&["simulate", "--solver", solver, "--set", "L_A=-0.3"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{solver}: {stderr}");
        assert!(
            stderr.contains(
                "parameter `L_A` = -0.3 rejected: parameter `L_A` must be positive, found -0.3 m"
            ),
            "{solver}: {stderr}"
        );
        assert!(
            !stderr.contains("settable parameters"),
            "{solver}: {stderr}"
        );
        assert!(out.stdout.is_empty(), "{solver}");
    }
}

#[test]
fn an_unstable_equilibrium_is_not_listed_as_modes() {
    // Without the pivot springs k_betaA the actuators stand upright like inverted pendulums.
    let out = pts(&["modes", "--set", "k_betaA=0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(stderr.contains("the equilibrium is unstable"), "{stderr}");
    assert!(stderr.contains("1/s (real: grows e-fold every"), "{stderr}");
    assert!(stderr.contains("moving `"), "{stderr}");
}
