//! The chapter-5 scenario with DOP853 against Dormand–Prince 5(4), both at rtol 1e-10,
//! atol 1e-12 (the default before it became 1e-8 / 1e-10 with DOP853): the same comfort figures (peak, peak 5–10 s, RMS 5–10 s
//! within 1e-8 relative), the same samples, the loops closed at every sample, and fewer steps.

use mbs_runtime::Method;
use pts_model::simulation::{Formulation, SimulationOptions, Trajectory, simulate};
use pts_model::solver::generated_model;

fn run(integrator: Method) -> Trajectory {
    let model = generated_model();
    let options = SimulationOptions {
        formulation: Formulation::Partitioned,
        integrator,
        relative_tolerance: 1e-10,
        absolute_tolerance: 1e-12,
        ..SimulationOptions::default()
    };
    simulate(&model, &options, |_| {})
        .unwrap_or_else(|e| panic!("{} failed: {e}", integrator.name()))
}

#[test]
fn dop853_reproduces_the_dopri5_figures_of_the_chapter_5_scenario() {
    let dopri5 = run(Method::DormandPrince);
    let dop853 = run(Method::Dop853);
    assert_eq!(dop853.integration.runs.len(), 1);
    assert_eq!(dop853.integration.runs[0].method, Method::Dop853);
    let (a, b) = (&dopri5.comfort, &dop853.comfort);
    println!(
        "dopri5: {:?}\ndop853: {:?}\npeak {} / {} mg, peak 5–10 s {:?} / {:?} mg, RMS 5–10 s {:?} / {:?} mg",
        dopri5.statistics,
        dop853.statistics,
        a.peak_abs_acc_mg,
        b.peak_abs_acc_mg,
        a.peak_abs_acc_mg_5_10,
        b.peak_abs_acc_mg_5_10,
        a.rms_abs_acc_mg_5_10,
        b.rms_abs_acc_mg_5_10
    );
    // Both integrators resolve the motion to ~1e-12 relative at rtol 1e-10 (the work–precision
    // ladder: ≤ 1e-13 m at the 10 s state); the figures are taken over every step (end and
    // midpoint on the dense output, peak refined on a parabola, RMS by Simpson), so what can
    // differ is that quadrature on the two step grids. 1e-8 relative is the accuracy asked of
    // the figures (70 mg: 7e-7 mg).
    let close = |x: f64, y: f64, what: &str| {
        let rel = (x - y).abs() / x.abs();
        assert!(
            rel <= 1e-8,
            "{what}: dopri5 {x} mg, dop853 {y} mg ({rel:e} relative)"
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
    // The samples: the same times, the coordinates within 1e-10 (m, rad; both runs' global
    // errors are ≤ ~1e-12 here), every loop closed to 1e-10.
    assert_eq!(dopri5.samples.len(), dop853.samples.len());
    let mut dy: f64 = 0.0;
    for (p, q) in dopri5.samples.iter().zip(&dop853.samples) {
        assert_eq!(p.t, q.t);
        assert!(
            q.closing_residual <= 1e-10,
            "|c| = {:e} at t = {}",
            q.closing_residual,
            q.t
        );
        for (u, v) in p.coordinates.iter().zip(&q.coordinates) {
            dy = dy.max((u - v).abs());
        }
    }
    println!("max |Δy^b| over the samples: {dy:e}");
    assert!(dy <= 1e-10, "coordinates {dy:e} apart");
    // The eighth order pays at this tolerance: fewer right-hand sides.
    assert!(
        dop853.statistics.evaluations < dopri5.statistics.evaluations,
        "dop853 {:?} vs dopri5 {:?}",
        dop853.statistics,
        dopri5.statistics
    );
}
