//! `pts simulate` reports the ISO 18738-1 figures beside the paper's unweighted ones, and the
//! unweighted fields keep their names and values.

use std::process::Command;

#[test]
fn simulate_json_has_the_iso_18738_figures_beside_the_unweighted_ones() {
    let dir = std::env::temp_dir().join(format!("pts-ride-quality-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args(["simulate", "--json", "--out"])
        .arg(&dir)
        .output()
        .expect("run pts");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The paper-reproducing figures (README, issue 18): unchanged by the new fields.
    let peak = report["peak_abs_acc_mg_5_10"].as_f64().unwrap();
    let rms = report["rms_abs_acc_mg_5_10"].as_f64().unwrap();
    assert!((peak - 27.587).abs() < 1e-3, "{peak}");
    assert!((rms - 14.115).abs() < 1e-3, "{rms}");
    let iso = &report["iso_18738_1"];
    assert_eq!(iso["window_start_s"], 5.0);
    assert_eq!(iso["window_end_s"], 10.0);
    for (axis, weighting) in [("x", "W_d"), ("z", "W_k")] {
        let a = &iso[axis];
        assert_eq!(a["weighting"], weighting);
        let max = a["max_peak_to_peak_mg"].as_f64().unwrap();
        let a95 = a["a95_peak_to_peak_mg"].as_f64().unwrap();
        // Five periods of the 1 Hz excitation: at least 8 complete peak pairs.
        assert!(a["peak_to_peak_count"].as_u64().unwrap() >= 8, "{a}");
        assert!(a95 > 0.0 && a95 <= max, "{a}");
        // A peak-to-peak of the weighted signal is at most twice the largest weighted value;
        // both weightings stay below 1.06 and the unweighted |a| peaks at 27.6 mg in the
        // window, so anything above ~2 · 1.06 · 70 mg (the whole-run peak, which the filters'
        // memory can carry) would be a filter defect.
        assert!(max < 2.0 * 1.06 * 70.3, "{a}");
    }
    let text = Command::new(env!("CARGO_BIN_EXE_pts"))
        .args(["simulate", "--out"])
        .arg(&dir)
        .output()
        .expect("run pts");
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("ISO 18738-1") && text.contains("W_k") && text.contains("A95"));
    let _ = std::fs::remove_dir_all(&dir);
}
