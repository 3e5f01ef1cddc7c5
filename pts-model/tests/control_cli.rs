//! `pts control design`: the JSON report and the emitted Rust constants carry the same law.

use std::process::Command;

#[test]
fn design_json_and_emitted_rust_agree() {
    let dir = std::env::temp_dir().join(format!("pts-control-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let rust = dir.join("skyhook_law.rs");
    let out = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args([
            "control",
            "design",
            "--controller",
            "skyhook",
            "--json",
            "--emit-rust",
        ])
        .arg(&rust)
        .output()
        .expect("run pts");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(report["controller"], "skyhook");
    assert_eq!(report["sample_rate_hz"], 1000.0);
    let poles = report["closed_loop_poles"].as_array().unwrap();
    assert!(poles.iter().all(|p| p["magnitude"].as_f64().unwrap() < 1.0));
    assert_eq!(report["margins"].as_array().unwrap().len(), 2);
    let text = std::fs::read_to_string(&rust).unwrap();
    assert!(text.starts_with("// @generated"));
    // Every entry of D in the JSON appears in the constants, to the digits `{:e}` prints.
    let d = report["law"]["d"].as_array().unwrap();
    let d_block = text.split("pub const D").nth(1).unwrap();
    for row in d {
        for v in row.as_array().unwrap() {
            let printed = format!("{:e}", v.as_f64().unwrap());
            assert!(d_block.contains(&printed), "{printed} not in\n{d_block}");
        }
    }
    assert!(!dir.join(".skyhook_law.rs.tmp").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_bandwidth_is_a_usage_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args(["control", "design", "--bandwidth", "-3"])
        .output()
        .expect("run pts");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("bandwidth"));
}

#[test]
fn simulate_on_the_spatial_model_writes_its_csv_figure_and_summaries() {
    let dir = std::env::temp_dir().join(format!("pts-control-3d-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args([
            "control",
            "simulate",
            "--controller",
            "skyhook",
            "--model",
            "3d",
            "--t-end",
            "0.2",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .output()
        .expect("run pts");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let runs: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = runs.as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["controller"], "passive");
    assert_eq!(runs[1]["controller"], "skyhook");
    for r in runs {
        // The pair sums start at MODEL3D.md's static share (m_c/2 + m_A) g per pair.
        let [lo, hi] = [0, 1].map(|i| r["force_range_n"][i].as_f64().unwrap());
        assert!(
            lo <= 510.0 * 9.81 + 1e-6 && hi >= 510.0 * 9.81 - 1e-6,
            "{r}"
        );
        assert!(
            r["max_closing_residual_m"].as_f64().unwrap() <= 1e-10,
            "{r}"
        );
        assert!(r["peak_lateral_mg"].as_f64().unwrap() < 1e-6, "{r}");
    }
    let csv = std::fs::read_to_string(dir.join("pts3d_control.csv")).unwrap();
    // Header and one row per 1 ms sample over 0…0.2 s.
    assert_eq!(csv.lines().count(), 1 + 201);
    for ext in ["png", "svg"] {
        assert!(
            dir.join(format!("control3d_passive_vs_active.{ext}"))
                .exists()
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
