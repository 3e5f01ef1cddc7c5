//! The starting equilibrium with stiff couplings (issue 13 item 12, issue 16): Newton must
//! converge where the elastic forces can only be evaluated to `k · ε · l`, and the result must
//! match MODEL.md's hand derivation of the static offsets with the stiffness set.

use mbs_runtime::{Multibody, RuntimeError, StaticsOptions, equilibrium};
use pts_model::scenario::eq4_inputs;
use pts_model::simulation::{eq4_equilibrium, reference_minimal};
use pts_model::solver::{generated_model, generic_model};

const G: f64 = 9.81;

/// Offsets `(lift of the frame, cabin drop − 0.915 β_b)` against their hand values
/// `((1.2e4 − 1220 g)/k_zB, (510 g − 5003)/k_A)` (MODEL.md, "about 30 µm above the reference";
/// each stroke spring takes the 0.1 N by which 5003 N falls short of (m_c/2 + m_A) g).
fn check_offsets(model: &dyn Multibody, k_a: f64) {
    let eq = eq4_equilibrium(model).unwrap_or_else(|e| panic!("k_A = {k_a:e}: {e}"));
    let reference = reference_minimal(model).unwrap();
    let offset: Vec<f64> = eq
        .minimal
        .iter()
        .zip(&reference)
        .map(|(y, r)| y - r)
        .collect();
    let lift = (1.2e4 - 1220.0 * G) / 1e6;
    // The frame's lift does not depend on k_A; 1e-12 m is the accuracy the hand model (rigid
    // small rotations) keeps at the default stiffnesses, see tests/analysis.rs.
    assert!(
        (offset[1] - lift).abs() < 1e-12,
        "k_A = {k_a:e}: lift {}",
        offset[1]
    );
    let shortening = (510.0 * G - 5003.0) / k_a;
    let beta = offset[2];
    let drop = offset[1] - offset[4] - 0.915 * beta;
    // The hand model neglects the cabin's own small rotation (its beta_c differs from beta_b
    // by < 5 %, see tests/analysis.rs), which enters the drop by ~1e-3 of 0.915 beta; the stroke
    // shortening itself is exact in the linear springs.
    let slack = 1e-3 * 0.915 * beta.abs();
    assert!(
        (drop - shortening).abs() < slack,
        "k_A = {k_a:e}: drop {drop:e} vs {shortening:e} (slack {slack:e})"
    );
}

#[test]
fn stiff_actuators_reach_equilibrium_on_both_solvers() {
    for k_a in [1e6, 1e9, 1e12] {
        let mut generated = generated_model();
        generated.set_parameter("k_A", k_a).unwrap();
        check_offsets(&generated, k_a);
        let mut generic = generic_model().unwrap();
        generic.set_parameter("k_A", k_a).unwrap();
        check_offsets(&generic, k_a);
        // The two solvers share no derivation code: their equilibria agree to rounding of
        // the stiff springs (k_A ε l / k_A ≈ 1e-15 m, with margin).
        let a = eq4_equilibrium(&generated).unwrap();
        let b = eq4_equilibrium(&generic).unwrap();
        for (x, y) in a.minimal.iter().zip(&b.minimal) {
            assert!((x - y).abs() < 1e-12, "k_A = {k_a:e}: {x} vs {y}");
        }
    }
}

#[test]
fn stiff_bearing_reaches_equilibrium() {
    for k_xb in [1e9, 1e10, 1e12] {
        let mut model = generated_model();
        model.set_parameter("k_xB", k_xb).unwrap();
        let eq = eq4_equilibrium(&model).unwrap_or_else(|e| panic!("k_xB = {k_xb:e}: {e}"));
        // No horizontal load: x_b stays at the reference.
        assert!(eq.minimal[0].abs() < 1e-12, "x_b = {}", eq.minimal[0]);
    }
}

#[test]
fn a_failed_equilibrium_says_which_solve_and_units() {
    let mut model = generated_model();
    model.set_parameter("k_A", 1e9).unwrap();
    let u = eq4_inputs(&model).unwrap();
    let guess = reference_minimal(&model).unwrap();
    let options = StaticsOptions {
        max_iterations: 0,
        ..StaticsOptions::default()
    };
    let err = equilibrium(&model, &u, &guess, options).unwrap_err();
    assert!(
        matches!(err, RuntimeError::StaticsNotConverged { .. }),
        "{err}"
    );
    let text = err.to_string();
    for part in [
        "equilibrium (Newton in the minimal coordinates)",
        " N ",
        "m (or rad)",
    ] {
        assert!(text.contains(part), "`{part}` missing from: {text}");
    }
}
