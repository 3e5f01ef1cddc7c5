//! Dormand–Prince on the partitioned formulation at loose tolerances (`rtol = atol` from 1e-4 to
//! 1e-7, the left half of the work–precision diagram) finishes the chapter-5 scenario and
//! stays on the solution.
//!
//! Before the fix these runs failed with "reduced mass matrix is singular" or ended tens of
//! metres away: a rejected trial of a too-large step left the loop closure's warm start at a far
//! trial state, and the retry closed the actuator loops on the mirrored assembly (an actuator
//! length of −0.3 m, its angle turned by an odd multiple of π). Now rejected trials return to
//! the accepted state's warm start, the closure predicts its start to first order, and a closure
//! whose loop blocks' `det C_d` signs differ from the last accepted state's is rejected like a
//! failed trial.

use mbs_runtime::{Method, Multibody, Partitioning, RuntimeError};
use pts_model::simulation::{Formulation, SimulationOptions, Trajectory, simulate};
use pts_model::solver::generated_model;

fn run(rtol: f64, atol: f64) -> Trajectory {
    let model = generated_model();
    let options = SimulationOptions {
        formulation: Formulation::Partitioned,
        relative_tolerance: rtol,
        absolute_tolerance: atol,
        integrator: Method::DormandPrince,
        ..SimulationOptions::default()
    };
    simulate(&model, &options, |_| {})
        .unwrap_or_else(|e| panic!("dopri5 at rtol = atol = {rtol:e} failed: {e}"))
}

#[test]
fn dopri5_partitioned_finishes_at_loose_tolerances_and_stays_on_the_solution() {
    let reference = run(1e-10, 1e-12);
    let a_max = reference
        .samples
        .iter()
        .flat_map(|s| s.cabin_acceleration.iter())
        .fold(0.0_f64, |m, a| m.max(a.abs()));
    for tol in [1e-4, 1e-5, 1e-6, 1e-7] {
        let loose = run(tol, tol);
        assert_eq!(loose.samples.len(), reference.samples.len());
        let (mut dy, mut da): (f64, f64) = (0.0, 0.0);
        for (l, r) in loose.samples.iter().zip(&reference.samples) {
            assert!(
                l.closing_residual <= 1e-10,
                "rtol {tol:e}: |c| = {:e} at t = {}",
                l.closing_residual,
                l.t
            );
            for (a, b) in l.coordinates.iter().zip(&r.coordinates) {
                dy = dy.max((a - b).abs());
            }
            for (a, b) in l.cabin_acceleration.iter().zip(&r.cabin_acceleration) {
                da = da.max((a - b).abs());
            }
        }
        println!(
            "rtol = atol = {tol:e}: max |Δy^b| = {dy:e} (m, rad), max |Δa| / max |a| = {:e}",
            da / a_max
        );
        // The states are ~1e-3 m / 1e-3 rad of motion about the equilibrium (the dependent
        // lengths ~0.3 m): with `atol = tol` the local error per step is ≤ ~tol, and on this
        // stable, damped run the global error stays a small multiple of it. (The cabin
        // acceleration, a second derivative through the stiff bushing, is printed, not bounded.)
        // Measured: max |Δy^b| ≤ 1.3 tol at every tolerance; 10 · tol is far below the failure
        // this test guards against (an O(1) jump of a dependent coordinate to the mirrored
        // branch, or tens of metres of drift).
        assert!(
            dy <= 10.0 * tol,
            "rtol {tol:e}: coordinates {dy:e} away from the reference"
        );
    }
}

/// The dependent coordinates of the actuator loops mirrored: each actuator's length negated and
/// its angle turned by π closes the same loop (`l (cos β, sin β) = −l (cos(β+π), sin(β+π))`),
/// on the other assembly branch (`det C_d` of opposite sign).
fn mirrored_start(model: &impl Multibody, yb: &mut [f64], dependent: &[usize]) {
    for &d in dependent {
        let name = model.coordinate_name(d);
        if name.starts_with("l_") {
            yb[d] = -yb[d];
        } else if name.starts_with("beta_") {
            yb[d] += std::f64::consts::PI;
        } else {
            panic!("unexpected dependent coordinate `{name}`");
        }
    }
}

#[test]
fn a_closure_on_the_mirrored_assembly_is_rejected_by_both_closures() {
    let model = generated_model();
    let dims = model.dimensions();
    let mut reference = vec![0.0; dims.open_coordinates];
    model.reference_coordinates(&mut reference).unwrap();

    let mut closure = Partitioning::new(&model).unwrap();
    let y: Vec<f64> = closure
        .minimal_indices()
        .iter()
        .map(|&i| reference[i])
        .collect();
    closure.close_positions(&model, 0.0, &y).unwrap();
    let closed = closure.open_coordinates().to_vec();
    let mut mirrored = closed.clone();
    mirrored_start(&model, &mut mirrored, closure.dependent_indices());
    // The mirrored state is itself closed: only the branch tells it from the first.
    let mut c = vec![0.0; dims.constraints];
    model.closing_conditions(&mirrored, &mut c).unwrap();
    assert!(
        c.iter().all(|v| v.abs() < 1e-12),
        "mirrored state closes the loops: {c:?}"
    );
    // Not held to a branch (evaluations at unrelated states), a closure takes the mirrored
    // assembly it is started on.
    let mut free = Partitioning::new(&model).unwrap();
    free.close_positions(&model, 0.0, &y).unwrap();
    free.set_warm_start(&mirrored).unwrap();
    free.close_positions(&model, 0.5, &y).unwrap();
    for &d in closure.dependent_indices() {
        assert!((free.open_coordinates()[d] - mirrored[d]).abs() < 1e-9);
    }
    // Held (as the integrators hold every accepted state), it refuses.
    closure.hold_branch();
    closure.set_warm_start(&mirrored).unwrap();
    match closure.close_positions(&model, 0.5, &y) {
        Err(RuntimeError::ClosureBranchChanged { time }) => assert_eq!(time, 0.5),
        other => panic!("expected a branch change, got {other:?}"),
    }
    // The failed closure left the warm start where it was: from the first branch's state the
    // same minimal coordinates close again, to the same configuration.
    closure.set_warm_start(&closed).unwrap();
    closure.close_positions(&model, 0.5, &y).unwrap();
    assert_eq!(closure.open_coordinates(), closed.as_slice());

    let mut fixed = pts_model::model::FixedClosure::new(&model).unwrap();
    fixed.close_positions(&model, 0.0, &y).unwrap();
    fixed.hold_branch();
    let mut mirrored_fixed = *fixed.open_coordinates();
    mirrored_start(&model, &mut mirrored_fixed, fixed.dependent_indices());
    fixed.set_warm_start(&mirrored_fixed);
    match fixed.close_positions(&model, 0.5, &y) {
        Err(RuntimeError::ClosureBranchChanged { time }) => assert_eq!(time, 0.5),
        other => panic!("fixed closure: expected a branch change, got {other:?}"),
    }
}
