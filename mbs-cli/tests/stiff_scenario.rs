//! A stiff scenario: the quarter-car with its damper made practically rigid
//! (`d_s = 1e7 N s/m`, the wheel–body mode at `λ ≈ −d_s (1/m_u + 1/m_s) ≈ −2.75e5 1/s` next to
//! the ~21 rad/s bounce). `integrator = "auto"` (the default) starts with Dormand–Prince,
//! switches to Radau IIA 5 when the stiffness test fires, and `mbs simulate` says so; its
//! samples agree with Radau5's and with Dormand–Prince's throughout (the explicit method needs
//! over 100 times the steps, its step bounded by stability). The road input is a sine from
//! t = 0: an adaptive integrator at rest can step over a short pulse between samples.

mod common;

use common::{fresh_dir, mbs_ok, read_csv, workspace};

const SCENARIOS: &str = r#"
[[scenarios]]
name = "auto"
t_end = 0.5
rate = 100.0
start = "equilibrium"
rtol = 1e-8
atol = 1e-10
parameters = { d_s = 1e7 }
[scenarios.inputs]
F_road = { type = "sine", amplitude = 2000.0, frequency = 2.0 }

[[scenarios]]
name = "radau5"
integrator = "radau5"
t_end = 0.5
rate = 100.0
start = "equilibrium"
rtol = 1e-8
atol = 1e-10
parameters = { d_s = 1e7 }
[scenarios.inputs]
F_road = { type = "sine", amplitude = 2000.0, frequency = 2.0 }

[[scenarios]]
name = "dopri5"
integrator = "dopri5"
t_end = 0.5
rate = 100.0
start = "equilibrium"
rtol = 1e-8
atol = 1e-10
parameters = { d_s = 1e7 }
[scenarios.inputs]
F_road = { type = "sine", amplitude = 2000.0, frequency = 2.0 }
"#;

#[test]
fn auto_switches_to_radau5_on_a_stiff_damper_and_the_summary_says_why() {
    let dir = fresh_dir("stiff_scenario");
    let scenarios = dir.join("stiff.toml");
    std::fs::write(&scenarios, SCENARIOS).unwrap();
    let out = dir.join("out");
    let spec = workspace("examples/quarter_car/quarter_car.toml");
    let json = mbs_ok(&[
        "simulate".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenarios.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--no-plots".as_ref(),
        "--json".as_ref(),
    ]);
    let summaries: serde_json::Value = serde_json::from_str(&json).unwrap();
    let methods = |i: usize| -> Vec<String> {
        summaries[i]["integrators"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["method"].as_str().unwrap().to_owned())
            .collect()
    };
    assert_eq!(methods(0), ["dopri5", "radau5"], "{json}");
    let reason = summaries[0]["integration"].as_str().unwrap();
    assert!(reason.contains("stiffness test fired"), "{reason}");
    // The switch comes early: the stiff mode is there from the start.
    let switched = summaries[0]["integrators"][1]["from"].as_f64().unwrap();
    assert!(switched < 0.01, "switched at {switched} s");
    assert_eq!(methods(1), ["radau5"]);
    assert_eq!(methods(2), ["dopri5"]);
    let steps = |i: usize| summaries[i]["accepted_steps"].as_u64().unwrap();
    assert!(
        steps(2) > 100 * steps(0),
        "dopri5 {} steps, auto {}",
        steps(2),
        steps(0)
    );

    let (header, auto) = read_csv(&out.join("auto.csv"));
    for other in ["radau5", "dopri5"] {
        let (other_header, rows) = read_csv(&out.join(format!("{other}.csv")));
        assert_eq!(header, other_header);
        assert_eq!(rows.len(), 51);
        // z_s, z_u (m): each run's local error is ~rtol · |z| + atol ≈ 2.5e-9 m (|z| ≲ 0.25 m:
        // the static sag plus the 1 cm road undulation), its global error a few of that
        // (measured: 7.5e-10 m against radau5, 1.1e-9 m against dopri5); 1e-8 m leaves a
        // margin, while a switch that lost the state or shifted the time would show
        // at the mm level (the 2 Hz, ~1 cm motion moves ~1 mm per 10 ms sample).
        for c in 1..=2 {
            let worst = auto
                .iter()
                .zip(&rows)
                .fold(0.0f64, |m, (a, b)| m.max((a[c] - b[c]).abs()));
            eprintln!("auto vs {other}, {}: {worst:e} m", header[c]);
            assert!(worst < 1e-8, "auto vs {other}, {}: {worst} m", header[c]);
        }
    }
}
