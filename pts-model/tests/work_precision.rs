//! `pts_model::work_precision` on a short horizon: every curve is measured, tighter
//! tolerances give smaller end-state errors, and the two references agree far below the
//! errors they are used to measure.
//!
//! Not asserted, because it is a defect this diagram found rather than a property: at
//! rtol 1e-5 Dormand–Prince on the partitioned formulation ends 0.2 s with an error of ~67 (m
//! or rad), i.e. the loop closure converged to another assembly branch at a loose trial
//! state (issue 16's note).

use pts_model::solver::generated_model;
use pts_model::work_precision::measure;

#[test]
fn errors_fall_with_the_tolerance_on_every_curve() {
    let model = generated_model();
    // 0.2 s covers the start-up transient of the rail disturbance (the largest accelerations).
    let wp = measure(&model, 0.2, &[1e-5, 1e-9], |_| {}).unwrap();
    assert_eq!(wp.points.len(), 12);
    // The references (dopri5 and radau5 at rtol 1e-13) on millimetre coordinates: their
    // difference is a few 1e-15 m; 1e-12 bounds it with margin and stays far below the
    // errors at rtol 1e-9 (measured ~1e-12 … 1e-10 m).
    assert!(wp.reference_spread < 1e-12, "{:e}", wp.reference_spread);
    for pair in wp.points.chunks(2) {
        let (loose, tight) = (&pair[0], &pair[1]);
        assert_eq!(
            (loose.integrator, loose.formulation),
            (tight.integrator, tight.formulation)
        );
        let (Some(e_loose), Some(e_tight)) = (loose.error, tight.error) else {
            panic!(
                "{} / {} failed: {:?} {:?}",
                loose.integrator, loose.formulation, loose.failure, tight.failure
            );
        };
        assert!(
            e_tight < e_loose,
            "{} / {}: error {e_tight:e} at 1e-9 not below {e_loose:e} at 1e-5",
            loose.integrator,
            loose.formulation
        );
        // rtol 1e-9 on millimetre coordinates: measured 5e-15 … 3e-13 against the reference.
        assert!(e_tight < 1e-11, "{}", wp.table());
    }
    assert_eq!(wp.curves().len(), 6);
}
