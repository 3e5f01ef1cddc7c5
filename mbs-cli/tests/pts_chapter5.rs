//! The paper's chapter-5 run written as a scenario (`pts-model/specs/pts2d_chapter5.toml`)
//! and run by the code of `mbs simulate` reproduces `pts simulate --solver generic`: the
//! cabin acceleration and disturbance time series and the comfort numbers of the README.
//!
//! One 10 s generic run (the scenario's, for the paper's figures over 0–10 s and 5–10 s) and
//! one `pts simulate --solver generic` run over its first `REFERENCE_S` seconds (the start-up
//! transient with the peak, and the rail disturbance's first periods through the filter): the
//! adaptive step sequence does not depend on the end time except for the last step, so the
//! short reference covers the same samples; the 5–10 s figures over the steps (rather than the
//! samples) are `pts`'s own, held by `pts-model/tests/hardening.rs`.

mod common;

use common::workspace;
use pts_model::simulation::{SimulationOptions, simulate};
use pts_model::summary::MILLI_G;

/// Length of the `pts simulate` reference run (s).
const REFERENCE_S: f64 = 2.0;

#[test]
fn the_chapter5_scenario_reproduces_pts_simulate() {
    // The library run behind `mbs simulate` (tests/quarter_car.rs holds the binary's CSV to
    // these library numbers bit for bit).
    let spec_path = workspace("pts-model/specs/pts2d.toml");
    let spec = mbs_spec::load(&spec_path).unwrap();
    let scenario = mbs_spec::scenario::load_scenarios(
        &workspace("pts-model/specs/pts2d_chapter5.toml"),
        &spec,
    )
    .unwrap()
    .remove(0);
    assert_eq!(scenario.window, Some([5.0, 10.0]));
    let model = mbs_runtime::GenericModel::new(&spec).unwrap();
    let run = mbs_runtime::simulate_scenario(&model, &scenario, |_| {}).unwrap();
    let ax = mbs_runtime::output_index(&model, "cabin_acceleration_x").unwrap();
    let az = mbs_runtime::output_index(&model, "cabin_acceleration_z").unwrap();
    let td = mbs_runtime::input_index(&model, "T_d").unwrap();

    let options = SimulationOptions {
        t_end: REFERENCE_S,
        ..SimulationOptions::default()
    };
    let reference = simulate(&model, &options, |_| {}).unwrap();
    assert_eq!(run.len(), 10_001);
    assert_eq!(reference.samples.len(), 2_001);
    let mut worst: f64 = 0.0;
    let mut worst_torque: f64 = 0.0;
    for (i, sample) in reference.samples.iter().enumerate() {
        assert_eq!(run.times[i], sample.t);
        worst = worst
            .max((run.output(i, ax) - sample.cabin_acceleration[0]).abs())
            .max((run.output(i, az) - sample.cabin_acceleration[1]).abs());
        worst_torque = worst_torque
            .max((run.inputs[i * run.input_count + td] - sample.disturbance_torque).abs());
    }
    // Both runs integrate the same equations with the same integrator, tolerances and input
    // formulas (the scenario's sine and filter are evaluated as RailDisturbance does); the
    // README holds pts's own solver variants to 1e-8, and that is the bound here (m/s², on
    // accelerations of ~0.1 m/s²; N m on a filtered torque of ~1e3 N m).
    assert!(worst < 1e-8, "largest deviation {worst} m/s²");
    assert!(
        worst_torque < 1e-8,
        "largest torque deviation {worst_torque} N m"
    );

    let mg: Vec<(f64, f64)> = (0..run.len())
        .map(|i| {
            (
                run.times[i],
                run.output(i, ax).hypot(run.output(i, az)) / MILLI_G,
            )
        })
        .collect();
    // The sampled figures, as `mbs simulate` reports them (peak of the samples, RMS as the
    // mean square of the window's samples).
    let peak = mg.iter().map(|s| s.1).fold(0.0, f64::max);
    let window: Vec<f64> = mg
        .iter()
        .filter(|s| (5.0..=10.0).contains(&s.0))
        .map(|s| s.1)
        .collect();
    let peak_window = window.iter().copied().fold(0.0, f64::max);
    let rms_window = (window.iter().map(|a| a * a).sum::<f64>() / window.len() as f64).sqrt();
    // The 1 kHz samples' figures, to the digits the README printed for them.
    assert_eq!(format!("{peak:.3}"), "70.223");
    assert_eq!(format!("{peak_window:.3}"), "27.587");
    assert_eq!(format!("{rms_window:.3}"), "14.115");
    // `pts simulate` takes its figures over every integrator step (tests/hardening.rs in
    // pts-model): its peak, in the start-up transient that the reference run covers, can only
    // lie above the samples' (between two of them), by less than the change of |a| over one
    // 1 ms sample interval (~0.05 mg there).
    let peak_time = mg.iter().find(|s| s.1 == peak).unwrap().0;
    assert!(peak_time < REFERENCE_S, "peak at {peak_time} s");
    let steps = &reference.comfort;
    assert!(steps.peak_abs_acc_mg >= peak - 1e-9 && steps.peak_abs_acc_mg - peak < 0.05);
}
