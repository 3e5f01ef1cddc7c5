//! The `pts` binary end to end: the chapter-5 run with its files and summary, the JSON of the
//! three commands, and the usage errors (exit code 2 with a message).

use std::path::{Path, PathBuf};

mod common;

use common::{json, pts};

/// [`common::temp_dir`] for this file's tests.
fn temp_dir(name: &str) -> PathBuf {
    common::temp_dir("cli", name)
}

/// PNG signature, then the IHDR chunk first with the figure's 1200×700 size.
fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert_eq!(&bytes[8..16], b"\x00\x00\x00\x0dIHDR", "{}", path.display());
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (1200, 700));
}

/// Well-formed XML whose root element is `<svg>`, with the axis labels in it.
fn assert_svg(path: &Path, y_label: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    let document = roxmltree::Document::parse(&text)
        .unwrap_or_else(|e| panic!("{} is not XML: {e}", path.display()));
    assert_eq!(document.root_element().tag_name().name(), "svg");
    let labels: Vec<&str> = document
        .descendants()
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    assert!(labels.contains(&"t [s]"), "{}", path.display());
    assert!(
        labels.contains(&y_label),
        "{}: no {y_label}",
        path.display()
    );
}

#[test]
fn simulate_defaults_to_auto_at_rtol_1e_8_on_the_planar_model() {
    // 50 ms: enough for the summary to say what ran.
    let dir = temp_dir("simulate_defaults");
    let out = pts(&[
        "simulate",
        "--t-end",
        "0.05",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("rtol 1e-8, atol 1e-10"), "{text}");
    assert!(text.contains("auto: dop853 throughout"), "{text}");
}

#[test]
fn simulate_writes_the_csv_the_figures_and_the_summary() {
    let dir = temp_dir("simulate");
    // The paper's 10 s at 1 kHz. The test loosens the error control (--rtol 1e-6) to stay fast
    // in a debug build; the peak of |a| agrees with the default 1e-8 to 1e-3 mg (see the
    // README), far inside the margin of the 10 mg check.
    let out = pts(&[
        "simulate",
        "--out",
        dir.to_str().unwrap(),
        "--rtol",
        "1e-6",
        "--atol",
        "1e-10",
        "--json",
    ]);
    let summary = json(&out);
    for field in [
        "peak_abs_acc_mg",
        "peak_abs_acc_mg_5_10",
        "rms_abs_acc_mg_5_10",
        "wall_s",
    ] {
        assert!(summary[field].is_f64(), "{field}: {summary}");
    }
    // Fig. 6: |a| exceeds the 10 mg limit, also after the start-up transient.
    assert_eq!(summary["exceeds_10mg"], true);
    assert!(summary["peak_abs_acc_mg_5_10"].as_f64().unwrap() > 10.0);

    let csv = std::fs::read_to_string(dir.join("pts2d_scenario.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t,x_b,z_b,beta_b,x_c,z_c,beta_c,l_1,beta_1,l_2,beta_2,T_d,F_dx,a_x,a_z,abs_acc_mg")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 10001);
    let mut peak: f64 = 0.0;
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 16);
        // t = i ms to rounding.
        assert!((row[0] - i as f64 * 1e-3).abs() < 1e-12, "t = {}", row[0]);
        // F_dx = 3871 sin 2πt, unfiltered.
        let force = 3871.0 * (2.0 * std::f64::consts::PI * row[0]).sin();
        assert!((row[12] - force).abs() < 1e-9, "F_dx at {}", row[0]);
        // |a| in mg from its components.
        assert!((row[15] - row[13].hypot(row[14]) / 9.81e-3).abs() < 1e-9);
        peak = peak.max(row[15]);
    }
    // The summary's peak is taken over every integrator step (refined between steps), so it is
    // at least the largest 1 kHz sample and above it by no more than the curvature of |a|
    // over half a sample interval allows: |a''| ≲ 70 mg·(2π·10 Hz)² ≈ 3e5 mg/s² gives
    // ½·3e5·(5e-4 s)² ≈ 0.04 mg.
    let step_peak = summary["peak_abs_acc_mg"].as_f64().unwrap();
    assert!(
        step_peak >= peak - 1e-9 && step_peak - peak < 0.05,
        "{step_peak} vs the samples' {peak}"
    );
    // Starts from rest in the Eq. 4 equilibrium: no disturbance, no acceleration, and the
    // loops closed with both actuators at about their 0.3 m length.
    assert_eq!((rows[0][11], rows[0][12]), (0.0, 0.0));
    assert!(rows[0][15] < 1e-6, "|a(0)| = {} mg", rows[0][15]);
    assert!((rows[0][7] - 0.3).abs() < 1e-4 && (rows[0][9] - 0.3).abs() < 1e-4);

    assert_png(&dir.join("fig5_disturbance.png"));
    assert_png(&dir.join("fig6_cabin_acceleration.png"));
    assert_svg(&dir.join("fig5_disturbance.svg"), "T_d [N m]");
    assert_svg(&dir.join("fig6_cabin_acceleration.svg"), "|a| [mg]");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn equilibrium_json_has_the_holding_inputs_and_the_offset() {
    let report = json(&pts(&["equilibrium", "--json"]));
    // MODEL.md: (m_c/2 + m_A) g, (m_c + m_b + 2 m_A) g, −g (m_b 0.165 + (m_c + 2 m_A) 0.915).
    let g = 9.81;
    for (field, expected) in [
        ("F_A1", (500.0 + 10.0) * g),
        ("F_A2", (500.0 + 10.0) * g),
        ("F_bx", 0.0),
        ("F_bz", 1220.0 * g),
        ("T_b", -g * (200.0 * 0.165 + 1020.0 * 0.915)),
    ] {
        let value = report[field].as_f64().unwrap();
        assert!((value - expected).abs() < 1e-6, "{field} = {value}");
    }
    let offset: Vec<f64> = report["offset"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(offset.len(), 6);
    // The paper's F_bz = 1.2e4 N exceeds the weight by 31.8 N, which lifts the frame on the
    // 1e6 N/m vertical suspension by 31.8 µm (MODEL.md: "about 30 µm above").
    assert!(
        (offset[1] - 31.8e-6).abs() < 1e-9,
        "z_b offset {}",
        offset[1]
    );
}

#[test]
fn modes_json_lists_frequencies_and_the_rigid_rotation() {
    let report = json(&pts(&["modes", "--json"]));
    let f: Vec<f64> = report["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let zeta = report["damping_ratios"].as_array().unwrap();
    assert_eq!(f.len(), 6, "six underdamped modes: {report}");
    assert_eq!(zeta.len(), 6);
    assert!(f.windows(2).all(|w| w[0] <= w[1]), "lowest first: {f:?}");
    // MODEL.md: √(7.74e6 / 1961.2) / 2π = 9.998 Hz.
    let rigid = report["rigid_rotation_hz"].as_f64().unwrap();
    assert!((rigid - 9.998).abs() < 5e-4, "{rigid}");
}

#[test]
fn malformed_options_exit_2_with_a_message() {
    for (args, message) in [
        (&["simulate", "--rate", "fast"][..], "invalid value 'fast'"),
        (&["simulate", "--t-end", "-"][..], "invalid value '-'"),
        (&["simulate", "--set", "m_c"][..], "expected NAME=VALUE"),
        (&["simulate", "--set", "m_c=heavy"][..], "is not a number"),
        (
            &["simulate", "--solver", "magic"][..],
            "invalid value 'magic'",
        ),
        (&["simulate", "--formulation", "x"][..], "invalid value 'x'"),
        (
            &["simulate", "--t-end", "0"][..],
            "--t-end must be a positive",
        ),
        (
            &["simulate", "--rate", "-5"][..],
            "--rate must be a positive",
        ),
        (
            &["simulate", "--rtol", "0"][..],
            "--rtol and --atol must be positive",
        ),
        (
            &["simulate", "--bogus"][..],
            "unexpected argument '--bogus'",
        ),
        (
            &["simulate", "--set", "m_x=3"][..],
            "unknown parameter `m_x`",
        ),
        (
            &["modes", "--set", "nope=1"][..],
            "unknown parameter `nope`",
        ),
        (&["frobnicate"][..], "unrecognized subcommand"),
        (&[][..], "Usage"),
    ] {
        let out = pts(args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(message), "{args:?}: {stderr}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn set_changes_the_model() {
    // A heavier cabin needs more actuator force: (m_c/2 + m_A) g with m_c = 1200.
    let report = json(&pts(&["equilibrium", "--json", "--set", "m_c=1200"]));
    let f_a = report["F_A1"].as_f64().unwrap();
    assert!((f_a - 610.0 * 9.81).abs() < 1e-6, "{f_a}");
}
