//! Along the chapter-5 scenario both loop-closure formulations keep the loops closed
//! (`|c| ≤ 1e-10`, `|C ẏ^b| ≤ 1e-9` at every output sample) and give the same motion to 1e-8.
//!
//! The full 10 s: the workspace's dev profile optimises mbs-runtime and pts-model (root
//! `Cargo.toml`), so this is affordable in `cargo test`.

use pts_model::simulation::{Formulation, SimulationOptions, Trajectory, simulate};
use pts_model::solver::generated_model;

/// The paper's horizon (s).
const HORIZON_S: f64 = 10.0;

fn run(formulation: Formulation) -> Trajectory {
    let model = generated_model();
    let options = SimulationOptions {
        t_end: HORIZON_S,
        formulation,
        ..SimulationOptions::default()
    };
    simulate(&model, &options, |_| {}).unwrap()
}

fn assert_closed(trajectory: &Trajectory, label: &str) {
    for s in &trajectory.samples {
        assert!(
            s.closing_residual <= 1e-10,
            "{label}: |c| = {:e} at t = {}",
            s.closing_residual,
            s.t
        );
        assert!(
            s.velocity_residual <= 1e-9,
            "{label}: |C ẏ| = {:e} at t = {}",
            s.velocity_residual,
            s.t
        );
    }
}

#[test]
fn both_formulations_keep_the_loops_closed_and_agree() {
    let partitioned = run(Formulation::Partitioned);
    let multipliers = run(Formulation::Multipliers);
    assert_closed(&partitioned, "partitioned");
    assert_closed(&multipliers, "multipliers");
    let expected = (HORIZON_S * 1000.0).round() as usize + 1;
    assert_eq!(partitioned.samples.len(), expected);
    assert_eq!(multipliers.samples.len(), expected);
    let (mut dy, mut dv, mut da): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for (p, m) in partitioned.samples.iter().zip(&multipliers.samples) {
        assert_eq!(p.t, m.t);
        for (a, b) in p.coordinates.iter().zip(&m.coordinates) {
            dy = dy.max((a - b).abs());
        }
        for (a, b) in p.velocities.iter().zip(&m.velocities) {
            dv = dv.max((a - b).abs());
        }
        for (a, b) in p.cabin_acceleration.iter().zip(&m.cabin_acceleration) {
            da = da.max((a - b).abs());
        }
    }
    eprintln!("max differences: y {dy:e}, ẏ {dv:e}, a {da:e}");
    // The trajectories, coordinates (m, rad) and velocities (m/s, rad/s), agree to 1e-8.
    assert!(dy <= 1e-8, "coordinates differ by {dy:e}");
    assert!(dv <= 1e-8, "velocities differ by {dv:e}");
    // The cabin acceleration is the second derivative: the integration error of the 110 Hz
    // mode reaches it amplified by ω² ≈ 5e5, so it agrees to 1e-7 m/s² (1e-5 mg, 1.5e-7 of its
    // 0.7 m/s² peak).
    assert!(da <= 1e-7, "accelerations differ by {da:e}");
}

#[test]
fn the_fixed_size_closure_gives_the_same_trajectory() {
    let model = generated_model();
    // At rtol 1e-10, atol 1e-12, where the bounds below were measured: at the default
    // 1e-8 / 1e-10 the two closures' rounding differences flip a step-size decision of the
    // controller within the horizon, and from there the runs differ by the integration error
    // (measured 2.1e-12 m, 3.5e-9 m/s²), which says nothing about the closures.
    let options = SimulationOptions {
        t_end: HORIZON_S,
        relative_tolerance: 1e-10,
        absolute_tolerance: 1e-12,
        ..SimulationOptions::default()
    };
    let fixed = pts_model::simulation::simulate_fixed(&model, &options, |_| {}).unwrap();
    let dynamic = simulate(&model, &options, |_| {}).unwrap();
    assert_closed(&fixed, "fixed-size closure");
    assert_eq!(fixed.samples.len(), dynamic.samples.len());
    let (mut dy, mut da): (f64, f64) = (0.0, 0.0);
    for (f, d) in fixed.samples.iter().zip(&dynamic.samples) {
        assert_eq!(f.t, d.t);
        for (a, b) in f.coordinates.iter().zip(&d.coordinates) {
            dy = dy.max((a - b).abs());
        }
        for (a, b) in f.cabin_acceleration.iter().zip(&d.cabin_acceleration) {
            da = da.max((a - b).abs());
        }
    }
    eprintln!("fixed vs run-time-sized closure: y {dy:e}, a {da:e}");
    // Same formulas, different summation order: the step-size controller sees the same errors
    // to rounding, so the two runs stay within rounding of each other: measured 4.9e-15 (m,
    // rad) and 1.5e-11 m/s²; held to about 20× and 70× that.
    assert!(dy <= 1e-13, "coordinates differ by {dy:e}");
    assert!(da <= 1e-9, "accelerations differ by {da:e}");
}
