//! `pts … --model 3d` end to end: the equilibrium inputs and the holding thrust in JSON, the
//! modes with their main directions, a short ride's files, and the usage errors.

mod common;

use common::{json, pts};

#[test]
fn equilibrium_3d_prints_eq4_over_the_pairs_and_the_total_weight() {
    let output = pts(&["equilibrium", "--model", "3d", "--json"]);
    assert!(output.status.success(), "{output:?}");
    let report = json(&output);
    let weight = (250.0 + 200.0 + 1000.0 + 20.0) * 9.81;
    assert!((report["total_weight_n"].as_f64().unwrap() - weight).abs() < 1e-9);
    let inputs = report["holding"]["inputs"].as_array().unwrap();
    let value = |name: &str| {
        inputs
            .iter()
            .find(|pair| pair[0] == name)
            .and_then(|pair| pair[1].as_f64())
            .unwrap()
    };
    // Closed forms of MODEL3D.md: (m_c/2 + m_A) g per pair, (m_c + m_b + 2 m_A) g, the weight.
    assert!((value("F_A1a") - 510.0 * 9.81 / 2.0).abs() < 1e-6);
    assert!((value("F_bz") - 1220.0 * 9.81).abs() < 1e-6);
    assert!((value("F_m") - weight).abs() < 1e-6);
}

#[test]
fn modes_3d_names_the_main_direction_of_each_of_18_modes() {
    let output = pts(&["modes", "--model", "3d", "--json"]);
    assert!(output.status.success(), "{output:?}");
    let modes = json(&output);
    let modes = modes.as_array().unwrap();
    assert_eq!(modes.len(), 18);
    for m in modes {
        let direction = m["direction"].as_str().unwrap();
        let (axis, body) = direction.split_once(" of ").unwrap();
        assert!(
            ["x", "y", "z", "roll", "pitch", "yaw"].contains(&axis),
            "{direction}"
        );
        assert!(["sledge", "frame", "cabin"].contains(&body), "{direction}");
    }
    let text = pts(&["modes", "--model", "3d"]);
    assert!(String::from_utf8_lossy(&text.stdout).contains("pitch of cabin"));
}

#[test]
fn ride_needs_the_spatial_model_and_sane_bounds() {
    let planar = pts(&["ride", "--model", "2d"]);
    assert_eq!(planar.status.code(), Some(2), "{planar:?}");
    assert!(String::from_utf8_lossy(&planar.stderr).contains("--model 3d"));
    let bad = pts(&["ride", "--model", "3d", "--jerk", "0"]);
    assert_eq!(bad.status.code(), Some(2), "{bad:?}");
    assert!(String::from_utf8_lossy(&bad.stderr).contains("jerk"));
}

#[test]
fn a_short_ride_writes_its_csv_figures_and_summary() {
    let dir = common::temp_dir("model3d_cli", "ride");
    let out = dir.to_str().unwrap();
    let output = pts(&[
        "ride", "--model", "3d", "--height", "2", "--speed", "1", "--accel", "1", "--jerk", "2",
        "--rate", "100", "--out", out, "--json",
    ]);
    assert!(output.status.success(), "{output:?}");
    let summary = json(&output);
    assert!((summary["height_m"].as_f64().unwrap() - 2.0).abs() < 1e-9);
    assert_eq!(summary["axes"].as_array().unwrap().len(), 3);
    for name in [
        "ride.csv",
        "ride_summary.json",
        "ride_cabin_ax.png",
        "ride_cabin_ay.svg",
        "ride_cabin_az.png",
        "ride_travel.png",
        "manifest.json",
    ] {
        assert!(dir.join(name).is_file(), "{name} missing");
    }
    let csv = std::fs::read_to_string(dir.join("ride.csv")).unwrap();
    assert!(csv.starts_with("t_s,z_m,v_m_s,"));
    assert!(csv.lines().count() > 300, "2 m ride + 1 s at 100 Hz");
}
