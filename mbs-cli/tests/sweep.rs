//! `mbs sweep` on the quarter-car: the shards of any split, merged, are byte for byte the
//! unsharded table; a point's metric is what `mbs simulate` reports for the same parameters;
//! bad metrics and broken shard sets are clear errors.

mod common;

use common::{fresh_dir, mbs, mbs_ok, workspace};

const SCENARIO: &str = r#"
[[scenarios]]
name = "short_bump"
t_end = 1.0
rate = 100.0
start = "equilibrium"
window = [0.5, 1.0]

[scenarios.inputs]
F_road = { type = "bump", start = 0.1, duration = 0.1, height = 10000.0 }
"#;

fn sweep_args(scenario: &std::path::Path) -> Vec<String> {
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    [
        "sweep",
        spec.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--set",
        "k_s=15000:25000:3",
        "--set",
        "d_s=1000:2000:2",
        "--sample",
        "m_s=normal:400:20",
        "--samples",
        "2",
        "--seed",
        "42",
        "--metric",
        "peak:body_acceleration_z",
        "--metric",
        "window_rms:|body_acceleration|",
    ]
    .map(str::to_owned)
    .to_vec()
}

#[test]
fn merged_shards_equal_the_unsharded_run() {
    let dir = fresh_dir("sweep_shards");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let whole = mbs_ok(&sweep_args(&scenario));
    let lines: Vec<&str> = whole.lines().collect();
    assert_eq!(
        lines[0],
        "index,k_s,d_s,m_s,peak:body_acceleration_z,window_rms:|body_acceleration|,error"
    );
    // 3 × 2 grid points × 2 draws.
    assert_eq!(lines.len(), 1 + 12);
    assert!(
        lines[1..].iter().all(|l| l.ends_with(',')),
        "no point failed: {whole}"
    );
    for split in [2, 3, 5] {
        let mut files = Vec::new();
        for k in 1..=split {
            let file = dir.join(format!("shard_{k}_of_{split}.csv"));
            let mut args = sweep_args(&scenario);
            args.extend([
                "--shard".to_owned(),
                format!("{k}/{split}"),
                "--out".to_owned(),
                file.display().to_string(),
            ]);
            mbs_ok(&args);
            files.push(file);
        }
        // Merge in reverse order: the order of the files does not matter.
        let mut merge: Vec<String> = vec!["sweep".into(), "merge".into()];
        merge.extend(files.iter().rev().map(|f| f.display().to_string()));
        assert_eq!(mbs_ok(&merge), whole, "split into {split}");
        // A missing shard is an error, not a shorter table.
        let mut partial: Vec<String> = vec!["sweep".into(), "merge".into()];
        partial.extend(files[1..].iter().map(|f| f.display().to_string()));
        let out = mbs(&partial);
        assert_eq!(out.status.code(), Some(1));
        assert!(String::from_utf8_lossy(&out.stderr).contains("point 0 is missing"));
    }
}

#[test]
fn a_point_reports_what_simulate_reports() {
    let dir = fresh_dir("sweep_point");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let table = mbs_ok(&[
        "sweep",
        spec.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--set",
        "k_s=18000",
        "--metric",
        "peak:body_acceleration_z",
    ]);
    let peak: f64 = table
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .nth(2)
        .unwrap()
        .parse()
        .unwrap();
    let summary: serde_json::Value = serde_json::from_str(&mbs_ok(&[
        "simulate",
        spec.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--set",
        "k_s=18000",
        "--no-plots",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]))
    .unwrap();
    let az = summary[0]["outputs"]
        .as_array()
        .unwrap()
        .iter()
        .find(|o| o["name"] == "body_acceleration_z")
        .unwrap();
    // serde_json's default float parser may be one ulp off; 1e-15 relative is that ulp.
    let expected = az["run"]["peak"].as_f64().unwrap();
    assert!(
        (peak - expected).abs() <= 1e-15 * expected,
        "{peak} vs {expected}"
    );
}

#[test]
fn bad_metrics_and_parameters_are_usage_errors() {
    let dir = fresh_dir("sweep_errors");
    let scenario = dir.join("short.toml");
    std::fs::write(&scenario, SCENARIO).unwrap();
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    for (extra, message) in [
        (["--metric", "peak:body_acc"], "unknown series `body_acc`"),
        (
            ["--metric", "max:body_acceleration_z"],
            "unknown kind `max`",
        ),
        (["--set", "k_q=1:2:2"], "unknown parameter `k_q`"),
    ] {
        let mut args = vec![
            "sweep",
            spec.to_str().unwrap(),
            "--scenario",
            scenario.to_str().unwrap(),
        ];
        args.extend(extra);
        if !extra[0].starts_with("--metric") {
            args.extend(["--metric", "peak:body_acceleration_z"]);
        }
        let out = mbs(&args);
        let text = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {text}");
        assert!(text.contains(message), "{extra:?}: {text}");
    }
}
