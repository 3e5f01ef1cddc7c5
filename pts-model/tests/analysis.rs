//! Statics and modes of pts2d against `MODEL.md`'s hand derivation and against identities of
//! the linear model.

use mbs_runtime::{Multibody, linearize};
use nalgebra::DMatrix;
use pts_model::modes::{closed_loop_modes, modes_report, rigid_rotation};
use pts_model::scenario::eq4_inputs;
use pts_model::simulation::eq4_equilibrium;
use pts_model::solver::generic_model;
use pts_model::statics::equilibrium_report;

#[test]
fn holding_inputs_reproduce_eq4_as_model_md_derives_it() {
    let report = equilibrium_report(&generic_model().unwrap()).unwrap();
    // MODEL.md, "Checks that follow from the paper", to 0.05 N or N m.
    for (name, value, expected) in [
        ("F_A1", report.F_A1, 5003.1),
        ("F_A2", report.F_A2, 5003.1),
        ("F_bx", report.F_bx, 0.0),
        ("F_bz", report.F_bz, 11968.2),
        ("T_b", report.T_b, -9479.4),
    ] {
        assert!((value - expected).abs() <= 0.05, "{name} = {value}");
    }
    assert_eq!(report.paper, [5003.0, 5003.0, 0.0, 1.2e4, -9479.0]);
    assert!(report.holding_residual < 1e-9);
}

#[test]
fn paper_inputs_rest_about_30_micrometres_above_the_reference() {
    let model = generic_model().unwrap();
    let report = equilibrium_report(&model).unwrap();
    assert_eq!(
        report.coordinates,
        ["x_b", "z_b", "beta_b", "x_c", "z_c", "beta_c"]
    );
    let g = 9.81;
    // Vertical: the surplus 1.2e4 N − (m_c + m_b + 2 m_A) g of F_bz lifts the frame on
    // k_zB = 1e6 N/m (MODEL.md: "about 30 µm above the reference").
    let lift = (1.2e4 - 1220.0 * g) / 1e6;
    assert!(
        (report.offset[1] - lift).abs() < 1e-12,
        "{}",
        report.offset[1]
    );
    // Rotation: the actuator forces are internal and F_b acts at O, so the net moment about O
    // is the gravity moment g (m_b 0.165 + (m_c + 2 m_A) 0.915) plus the rounded T_b = −9479,
    // i.e. 0.403 N m, on k_βB = 7.74e6 N m/rad.
    let moment = g * (200.0 * 0.165 + 1020.0 * 0.915) - 9479.0;
    let beta = moment / 7.74e6;
    assert!(
        (report.offset[2] - beta).abs() < 1e-3 * beta,
        "{} vs {beta}",
        report.offset[2]
    );
    // The cabin sinks relative to the frame: each stroke spring (k_A = 1e6 N/m) takes the
    // 0.1 N by which 5003 N falls short of (m_c/2 + m_A) g, and P_0 at x = 0.915 m moves down
    // by 0.915 β when the frame turns (a positive β turns +x toward −z).
    let shortening = (510.0 * g - 5003.0) / 1e6;
    let cabin_drop = report.offset[1] - report.offset[4];
    let expected = shortening + 0.915 * beta;
    assert!(
        (cabin_drop - expected).abs() < 1e-3 * expected,
        "{cabin_drop} vs {expected}"
    );
    assert!(
        (report.offset[5] - beta).abs() < 0.05 * beta,
        "cabin turns with the frame"
    );
    assert!(
        report.offset[0].abs() < 1e-12,
        "no horizontal load: {}",
        report.offset[0]
    );
    assert!(report.equilibrium_residual < 1e-6);
}

#[test]
fn rigid_rotation_is_model_md_s_10_hz() {
    let (inertia, frequency) = rigid_rotation(&generic_model().unwrap()).unwrap();
    // I_O = 1000 + 1000 (0.915² + 0.163²) + 20 + 200 (0.165² + 0.6²), by hand.
    let by_hand = 1000.0
        + 1000.0 * (0.915f64.powi(2) + 0.163f64.powi(2))
        + 20.0
        + 200.0 * (0.165f64.powi(2) + 0.36);
    assert!((inertia - by_hand).abs() < 1e-9, "{inertia} vs {by_hand}");
    assert!((inertia - 1961.2).abs() < 0.05);
    assert!((frequency - 9.998).abs() < 5e-4, "{frequency}");
}

/// The modes are the roots of `det(λ² M + λ D + K) = 0`, so over all 2f eigenvalues
/// `Σ λ = −tr(M⁻¹ D)` and `Π λ = det(K) / det(M)`. The report lists one eigenvalue per
/// conjugate pair, `ω_n = |λ|` and `ζ ω_n = −Re λ`.
#[test]
fn modes_satisfy_the_trace_and_determinant_identities() {
    let model = generic_model().unwrap();
    let report = modes_report(&model).unwrap();
    let all = closed_loop_modes(&model).unwrap();
    assert!(all.iter().all(|m| m.eigenvalue.im > 0.0), "all underdamped");
    assert!(report.damping_ratios.iter().all(|&z| z > 0.0 && z < 1.0));
    let u = eq4_inputs(&model).unwrap();
    let at_rest = eq4_equilibrium(&model).unwrap();
    let linear = linearize(&model, &at_rest.minimal, &u, &[], &[]).unwrap();
    let m_inv = linear.mass.clone().try_inverse().unwrap();
    let trace = (&m_inv * &linear.damping).trace();
    let two_pi = 2.0 * std::f64::consts::PI;
    let sum: f64 = report
        .frequencies_hz
        .iter()
        .zip(&report.damping_ratios)
        .map(|(f, z)| 2.0 * z * f * two_pi)
        .sum();
    assert!((sum - trace).abs() < 1e-8 * trace, "{sum} vs {trace}");
    let log_det = |a: &DMatrix<f64>| a.clone().lu().determinant().ln();
    let log_product: f64 = report
        .frequencies_hz
        .iter()
        .map(|f| 2.0 * (f * two_pi).ln())
        .sum();
    let expected = log_det(&linear.stiffness) - log_det(&linear.mass);
    assert!(
        (log_product - expected).abs() < 1e-8 * expected.abs(),
        "{log_product} vs {expected}"
    );
    assert_eq!(
        model.dimensions().minimal_coordinates,
        report.frequencies_hz.len()
    );
}
