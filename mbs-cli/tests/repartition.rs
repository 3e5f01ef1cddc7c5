//! Re-partitioning in `mbs simulate` (issue 14): `tests/specs/rocker_four_bar.toml`, a
//! crank–rocker whose spec makes the rocker angle `t3` minimal, swinging under gravity with its
//! crank turning 2.2 times in 2 s. At each of the rocker's extremes the dependent block
//! `∂c/∂(t1, t2)` is singular (crank and coupler in line), so the run must switch its minimal
//! coordinate there. Checked against the multiplier formulation (open-loop coordinates, no
//! partition to degenerate) at rtol 1e-12; and with nothing to re-partition, the files are
//! byte for byte those of `repartition = false` (the code path of the runs before it).

mod common;

use std::ffi::OsStr;
use std::path::Path;

use common::{fresh_dir, mbs, mbs_ok, read_csv, workspace};

/// `mbs simulate SPEC --scenario SCENARIO --out OUT --no-plots [--json]`'s arguments.
fn simulate_args<'a>(
    spec: &'a Path,
    scenario: &'a OsStr,
    out: &'a Path,
    json: bool,
) -> Vec<&'a OsStr> {
    let mut args = vec![
        "simulate".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario,
        "--out".as_ref(),
        out.as_os_str(),
        "--no-plots".as_ref(),
    ];
    if json {
        args.push("--json".as_ref());
    }
    args
}

fn simulate(spec: &Path, scenario: &str, out: &Path, json: bool) -> String {
    mbs_ok(&simulate_args(spec, scenario.as_ref(), out, json))
}

/// The largest difference of column `name` between two CSV tables of the same grid.
fn worst(a: &(Vec<String>, Vec<Vec<f64>>), b: &(Vec<String>, Vec<Vec<f64>>), name: &str) -> f64 {
    let j = a.0.iter().position(|h| h.starts_with(name)).expect(name);
    assert_eq!(a.0[j], b.0[j]);
    assert_eq!(a.1.len(), b.1.len());
    a.1.iter()
        .zip(&b.1)
        .map(|(p, q)| {
            assert_eq!(p[0], q[0], "the same sample times");
            (p[j] - q[j]).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_rocker_four_bar_is_re_partitioned_at_its_dead_centre_and_matches_the_multipliers() {
    let dir = fresh_dir("repartition_four_bar");
    let spec = workspace("tests/specs/rocker_four_bar.toml");
    let text = simulate(&spec, "swing", &dir, false);
    // One switch, rocker → crank, 0.065 s in, just before the first extreme; the crank of a
    // Grashof crank-rocker determines the loop everywhere, so it stays.
    assert!(
        text.contains("re-partitions: 1 ")
            && text.contains("re-partitioned at t = 0.0646")
            && text.contains("minimal `t3` → `t1`"),
        "{text}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("swing_summary.json")).unwrap())
            .unwrap();
    let events = summary["repartitions"].as_array().expect("repartitions");
    assert_eq!(events.len(), 1);
    assert_eq!(events[0]["from"], serde_json::json!(["t3"]));
    assert_eq!(events[0]["to"], serde_json::json!(["t1"]));
    let time = events[0]["time"].as_f64().unwrap();
    assert!((0.05..0.07).contains(&time), "{time}");
    // The figure fell below the threshold 1e-2 and the new block is well conditioned.
    assert!(events[0]["pivot_figure_before"].as_f64().unwrap() < 1e-2);
    assert!(events[0]["pivot_figure_after"].as_f64().unwrap() > 0.5);
    // Two stretches: up to the switch, then from it to the end.
    let spans = summary["integrators"].as_array().unwrap();
    assert_eq!(spans.first().unwrap()["to"].as_f64().unwrap(), time);
    assert_eq!(spans.last().unwrap()["to"].as_f64().unwrap(), 2.0);

    simulate(&spec, "swing_multipliers", &dir, false);
    let ours = read_csv(&dir.join("swing.csv"));
    let reference = read_csv(&dir.join("swing_multipliers.csv"));
    // The columns are the spec's minimal coordinate t3 before and after the switch.
    assert_eq!(ours.0, reference.0);
    assert_eq!(ours.0[1], "t3 [rad]");
    let (t3, t3_dot) = (
        worst(&ours, &reference, "t3 ["),
        worst(&ours, &reference, "t3_dot"),
    );
    let pin = worst(&ours, &reference, "crank_pin_x").max(worst(&ours, &reference, "crank_pin_z"));
    eprintln!("against the multipliers: t3 {t3:e} rad, ṫ3 {t3_dot:e} rad/s, crank pin {pin:e} m");
    // Measured: 6.9e-8 rad, 1.7e-6 rad/s, 4.1e-8 m (the crank angle 2.1e-7 rad, the
    // 2.3e-7 rad of `mbs-runtime/tests/repartition.rs` at the same rtol 1e-10). That is the
    // integration error of the re-partitioned run (it falls 16-fold at rtol 1e-11 there); the
    // multipliers at rtol 1e-12 are 100 times closer to the exact motion. A state lost or
    // mis-mapped at the switch would leave errors of the size of the motion (0.1 rad). The
    // bounds leave a factor 3.
    assert!(t3 < 2e-7, "t3: {t3:e} rad");
    assert!(t3_dot < 5e-6, "ṫ3: {t3_dot:e} rad/s");
    assert!(pin < 1.2e-7, "crank pin: {pin:e} m");

    // Keeping the spec's partition, the rocker angle cannot reverse: the run goes wrong.
    simulate(&spec, "swing_kept", &dir, false);
    let kept = read_csv(&dir.join("swing_kept.csv"));
    let kept_pin = worst(&kept, &reference, "crank_pin_x");
    assert!(
        kept_pin > 0.1,
        "kept partition: crank pin off by {kept_pin:e} m"
    );
    let kept_summary = std::fs::read_to_string(dir.join("swing_kept_summary.json")).unwrap();
    assert!(!kept_summary.contains("repartitions"), "{kept_summary}");
}

/// The slider-crank of `tests/specs/slider_crank.toml` (crank minimal, a regular partition
/// everywhere) under a drive torque: nothing to re-partition.
const SLIDER_CRANK: &str = r#"
[[scenarios]]
name = "drive"
t_end = 1.0
rate = 200
rtol = 1e-9
atol = 1e-11
initial_velocity = { phi = 8.0 }
REPARTITION
[scenarios.inputs]
T_drive = { type = "sine", amplitude = 2.0, frequency = 1.5 }
"#;

#[test]
fn with_nothing_to_re_partition_the_files_are_those_of_the_kept_partition() {
    let dir = fresh_dir("repartition_nothing");
    let spec = workspace("tests/specs/slider_crank.toml");
    let mut outputs = Vec::new();
    for (name, line) in [("default", ""), ("kept", "repartition = false")] {
        let scenario = dir.join(format!("{name}.toml"));
        std::fs::write(&scenario, SLIDER_CRANK.replace("REPARTITION", line)).unwrap();
        let out = dir.join(name);
        let text = simulate(&spec, scenario.to_str().unwrap(), &out, false);
        let csv = std::fs::read(out.join("drive.csv")).unwrap();
        let summary = std::fs::read_to_string(out.join("drive_summary.json")).unwrap();
        // The wall-clock time and the directory differ; everything else must not.
        let strip = |s: &str| {
            s.lines()
                .filter(|l| !l.contains("wall_s") && !l.contains("wrote") && !l.contains(" in "))
                .map(|l| l.replace(out.to_str().unwrap(), "OUT"))
                .collect::<Vec<_>>()
                .join("\n")
        };
        outputs.push((csv, strip(&summary), strip(&text)));
    }
    let (default, kept) = (&outputs[0], &outputs[1]);
    assert!(!default.1.contains("repartitions"), "{}", default.1);
    assert!(!default.2.contains("re-partition"), "{}", default.2);
    assert!(default.0 == kept.0, "the CSV files differ");
    assert_eq!(default.1, kept.1);
    assert_eq!(default.2, kept.2);
    // The run did something: against the slider's return spring the crank swings over
    // 2.2 rad (measured −0.97 … 1.21 rad), through configurations far from the reference.
    let (header, rows) = read_csv(&dir.join("default/drive.csv"));
    assert_eq!(header[1], "phi [rad]");
    let (lo, hi) = rows
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
            (lo.min(r[1]), hi.max(r[1]))
        });
    assert!(hi - lo > 2.0, "phi from {lo} to {hi} rad");
}

#[test]
fn repartition_must_be_a_boolean_located_in_the_scenario() {
    let dir = fresh_dir("repartition_bad_key");
    let scenario = dir.join("bad.toml");
    std::fs::write(
        &scenario,
        SLIDER_CRANK.replace("REPARTITION", "repartition = \"yes\""),
    )
    .unwrap();
    let spec = workspace("tests/specs/slider_crank.toml");
    let out = mbs(&[
        "simulate".as_ref(),
        spec.as_os_str(),
        "--scenario".as_ref(),
        scenario.as_os_str(),
        "--out".as_ref(),
        dir.as_os_str(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("`repartition` must be true or false") && stderr.contains("bad.toml:9:"),
        "{stderr}"
    );
}

/// The slider-crank with the crank a hair longer than the rod (`r = 0.3 (1 + 1e-9)` m), driven
/// by 2 kN m from rest: at phi = 90° the rod would have to stand vertical, where the dependent
/// block `∂c/∂(psi, x_s)` is singular (`tests/tests/degenerate_partition.rs` for the library).
const DEGENERATE_SLIDER_CRANK: &str = r#"
[[scenarios]]
name = "into_dead_centre"
t_end = 0.1
rate = 1000
repartition = false
parameters = { r = 0.3000000003 }
[scenarios.inputs]
T_drive = { type = "constant", value = 2000.0 }
"#;

/// Kept across it, the run-time-sized closure's branch guard stops the run; the message says
/// what the scenario can change (the library's own advice names `integrate_repartitioned`).
#[test]
fn a_kept_partition_that_degenerates_says_what_the_scenario_can_change() {
    let dir = fresh_dir("repartition_hint");
    let spec = workspace("tests/specs/slider_crank.toml");
    let scenario = dir.join("dead_centre.toml");
    std::fs::write(&scenario, DEGENERATE_SLIDER_CRANK).unwrap();
    let out = mbs(&simulate_args(
        &spec,
        scenario.as_os_str(),
        &dir.join("out"),
        false,
    ));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "the run passed the dead centre");
    assert!(
        stderr.contains("scenario `into_dead_centre`")
            && stderr.contains("closed across a singular configuration")
            && stderr.contains("in this scenario: drop `repartition = false`")
            && stderr.contains("formulation = \"multipliers\""),
        "{stderr}"
    );
    // Complete or absent: no CSV of the failed run.
    assert!(!dir.join("out").join("into_dead_centre.csv").exists());
}
