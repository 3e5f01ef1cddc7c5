//! The generated model and the generic solver are independent implementations of the same
//! spec: the chapter-5 time series, the statics and the modes agree.
//!
//! Horizon: the paper's full 10 s (see `formulations.rs`).

use pts_model::modes::modes_report;
use pts_model::simulation::{SimulationOptions, simulate};
use pts_model::solver::{generated_model, generic_model};
use pts_model::statics::equilibrium_report;

/// The paper's horizon (s).
const HORIZON_S: f64 = 10.0;

#[test]
fn scenario_time_series_agree_to_1e_8() {
    let options = SimulationOptions {
        t_end: HORIZON_S,
        ..SimulationOptions::default()
    };
    let generated = simulate(&generated_model(), &options, |_| {}).unwrap();
    let generic = simulate(&generic_model().unwrap(), &options, |_| {}).unwrap();
    assert_eq!(generated.samples.len(), generic.samples.len());
    let (mut dy, mut da, mut dt): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (a, b) in generated.samples.iter().zip(&generic.samples) {
        assert_eq!(a.t, b.t);
        for (p, q) in a.coordinates.iter().zip(&b.coordinates) {
            dy = dy.max((p - q).abs());
        }
        for (p, q) in a.cabin_acceleration.iter().zip(&b.cabin_acceleration) {
            da = da.max((p - q).abs());
        }
        dt = dt.max((a.disturbance_torque - b.disturbance_torque).abs());
    }
    eprintln!("max differences: y {dy:e}, a {da:e}, T_d {dt:e}");
    // Every column of the CSV: coordinates (m, rad), acceleration (m/s²), torque (N m,
    // 1e-8 of 1.7e4).
    assert!(dy <= 1e-8, "coordinates differ by {dy:e}");
    assert!(da <= 1e-8, "accelerations differ by {da:e}");
    assert!(dt <= 1e-8 * 17084.0, "T_d differs by {dt:e}");
}

#[test]
fn statics_and_modes_agree() {
    let generated = equilibrium_report(&generated_model()).unwrap();
    let generic = equilibrium_report(&generic_model().unwrap()).unwrap();
    for (a, b) in generated.holding().iter().zip(generic.holding()) {
        assert!((a - b).abs() < 1e-9, "{a} vs {b}");
    }
    for (a, b) in generated.offset.iter().zip(&generic.offset) {
        assert!((a - b).abs() < 1e-13, "{a} vs {b}");
    }
    let generated = modes_report(&generated_model()).unwrap();
    let generic = modes_report(&generic_model().unwrap()).unwrap();
    for (a, b) in generated.frequencies_hz.iter().zip(&generic.frequencies_hz) {
        assert!((a - b).abs() < 1e-9 * b, "{a} vs {b} Hz");
    }
    for (a, b) in generated.damping_ratios.iter().zip(&generic.damping_ratios) {
        assert!((a - b).abs() < 1e-9, "ζ {a} vs {b}");
    }
    assert_eq!(generated.rigid_rotation_hz, generic.rigid_rotation_hz);
}
