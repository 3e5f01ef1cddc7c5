//! The Newton policy of the fixed-size loop closure (`mbs-runtime/src/fixed/partitioning.rs`,
//! module docs): a first-order predictor along `X` about the accepted state (the anchor) and a
//! simplified Newton iteration with the anchor's factors of `C_d`, then one `C` and one LU at
//! the converged configuration.
//!
//! - On the chapter-5 run (what `pts simulate` runs) the loops are closed to `|c| ≤ 1e-10` m
//!   and `|C ẏ^b| ≤ 1e-10` m/s at every sample, and the run agrees with the run-time-sized
//!   closure (full Newton, its own code) in the figures and the samples.
//! - A closure started from the anchor is a function of `(t, y)` and the anchor only: the same
//!   bits whatever was closed before (what Radau's Newton and difference Jacobian need).

use mbs_runtime::Method;
use pts_model::model::FixedClosure;
use pts_model::simulation::{
    Formulation, SimulationOptions, Trajectory, eq4_equilibrium, simulate, simulate_fixed,
};
use pts_model::solver::generated_model;

fn options() -> SimulationOptions {
    SimulationOptions {
        formulation: Formulation::Partitioned,
        integrator: Method::DormandPrince,
        ..SimulationOptions::default()
    }
}

#[test]
fn the_chapter_5_run_closes_the_loops_at_every_sample_and_matches_full_newton() {
    let model = generated_model();
    let fixed: Trajectory = simulate_fixed(&model, &options(), |_| {}).expect("fixed closure");
    let dynamic: Trajectory = simulate(&model, &options(), |_| {}).expect("run-time closure");
    let mut worst_c: f64 = 0.0;
    let mut worst_v: f64 = 0.0;
    let mut worst_dy: f64 = 0.0;
    assert_eq!(fixed.samples.len(), dynamic.samples.len());
    for (p, q) in fixed.samples.iter().zip(&dynamic.samples) {
        assert_eq!(p.t, q.t);
        assert!(
            p.closing_residual <= 1e-10,
            "|c| = {:e} m at t = {} s",
            p.closing_residual,
            p.t
        );
        assert!(
            p.velocity_residual <= 1e-10,
            "|C ẏ^b| = {:e} m/s at t = {} s",
            p.velocity_residual,
            p.t
        );
        worst_c = worst_c.max(p.closing_residual);
        worst_v = worst_v.max(p.velocity_residual);
        for (u, v) in p.coordinates.iter().zip(&q.coordinates) {
            worst_dy = worst_dy.max((u - v).abs());
        }
    }
    println!(
        "fixed {:?}, run-time-sized {:?}; max |c| {worst_c:e} m, max |C ẏ^b| {worst_v:e} m/s, \
         max |Δy^b| {worst_dy:e}",
        fixed.statistics, dynamic.statistics
    );
    // Both closures solve c = 0 to rounding, so the two runs are one ODE integrated with
    // rounding-level differences in f: the step sequences may part, within the integrator's
    // error (rtol 1e-10 on states of ~1e-3 m and 1e-2 rad: ~1e-13). 1e-11 (m, rad) leaves two
    // orders for the accumulation over 10 s and still catches a closure that stops early
    // (a Newton tolerance of 1e-12 m without the final exact correction moved states by 1e-12,
    // the figures by more).
    assert!(worst_dy <= 1e-11, "samples {worst_dy:e} apart");
    let (a, b) = (&fixed.comfort, &dynamic.comfort);
    let close = |x: f64, y: f64, what: &str| {
        let rel = (x - y).abs() / y.abs();
        // The figures' accuracy asked of the integrators (dop853_simulation.rs) is 1e-8
        // relative; the two closures must agree far inside it.
        assert!(
            rel <= 1e-10,
            "{what}: fixed {x} mg, run-time {y} mg ({rel:e})"
        );
    };
    close(a.peak_abs_acc_mg, b.peak_abs_acc_mg, "peak");
    close(
        a.peak_abs_acc_mg_5_10.unwrap(),
        b.peak_abs_acc_mg_5_10.unwrap(),
        "peak 5–10 s",
    );
    close(
        a.rms_abs_acc_mg_5_10.unwrap(),
        b.rms_abs_acc_mg_5_10.unwrap(),
        "RMS 5–10 s",
    );
}

#[test]
fn a_closure_from_the_anchor_does_not_depend_on_what_was_closed_before() {
    let model = generated_model();
    let start = eq4_equilibrium(&model).expect("equilibrium");
    let y0 = start.minimal.clone();
    // Two trial configurations near the accepted one (1e-4 m / rad apart, larger than a step
    // of the chapter-5 run moves), and one far away (1e-2) that the predictor cannot reach in
    // the simplified iteration.
    let shifted = |d: f64| -> Vec<f64> {
        y0.iter()
            .enumerate()
            .map(|(i, v)| v + d * (1.0 + i as f64) / 6.0)
            .collect()
    };
    let (y1, y2, far) = (shifted(1e-4), shifted(-2e-4), shifted(1e-2));
    let anchored = || {
        let mut closure = FixedClosure::new(&model).expect("closure");
        closure.close_positions(&model, 0.0, &y0).expect("close y0");
        closure.anchor();
        closure
    };
    let mut direct = anchored();
    assert!(direct.start_from_anchor());
    direct.close_positions(&model, 1e-3, &y2).expect("close y2");
    let mut after_others = anchored();
    for y in [&y1, &far, &y1] {
        assert!(after_others.start_from_anchor());
        after_others
            .close_positions(&model, 5e-4, y)
            .expect("close a trial");
    }
    assert!(after_others.start_from_anchor());
    after_others
        .close_positions(&model, 1e-3, &y2)
        .expect("close y2 again");
    assert_eq!(
        direct.open_coordinates(),
        after_others.open_coordinates(),
        "the closure at y2 depends on the closures before it"
    );
    assert_eq!(
        direct.dependent_jacobian(),
        after_others.dependent_jacobian()
    );
    // And it is the closure: against the run-time-sized one (full Newton from its own start).
    let mut reference = mbs_runtime::Partitioning::new(&model).expect("partitioning");
    reference
        .close_positions(&model, 1e-3, &y2)
        .expect("reference closure");
    for (a, b) in direct
        .open_coordinates()
        .iter()
        .zip(reference.open_coordinates())
    {
        // Both end with an exact Newton correction from within 1e-12 m: rounding (~1e-16 on
        // coordinates of order 1).
        assert!((a - b).abs() <= 1e-14, "{a} vs {b}");
    }
    let mut c = [0.0; 4];
    <pts_model::model::Pts2dModel as mbs_runtime::Multibody>::closing_conditions(
        &model,
        direct.open_coordinates(),
        &mut c,
    )
    .expect("c");
    assert!(c.iter().all(|v| v.abs() <= 1e-14), "c = {c:?}");
}
