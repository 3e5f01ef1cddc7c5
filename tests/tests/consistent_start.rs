//! Initial conditions apart from the reference configuration, made consistent, and refused
//! when they violate the closure: the slider–crank of `specs/slider_crank.toml` (crank `phi`
//! minimal, rod angle `psi` and slider `x_s` dependent) against its closed form
//! `x_s = r cos φ + √(L² − r² sin² φ)`, `sin(φ + ψ) = −(r/L) sin φ`.

use mbs_runtime::{
    ConstantInputs, GenericModel, Multibody, MultiplierSystem, OdeSystem, START_TOLERANCE,
    consistent_start, simulate_scenario_to_end,
};

const R: f64 = 0.1;
const L: f64 = 0.3;

fn model() -> (mbs_spec::Model, GenericModel) {
    let spec = mbs_spec::load(&mbs_tests::spec_path("slider_crank.toml")).unwrap();
    let generic = GenericModel::new(&spec).unwrap();
    (spec, generic)
}

/// Slider position (m), rod angle (rad), slider velocity (m/s) at crank angle `phi` and rate
/// `phid`, by hand.
fn closed_form(phi: f64, phid: f64) -> (f64, f64, f64) {
    let root = (L * L - R * R * phi.sin().powi(2)).sqrt();
    let x = R * phi.cos() + root;
    let psi = (-(R / L) * phi.sin()).asin() - phi;
    let xd = -R * phi.sin() * phid - R * R * phi.sin() * phi.cos() * phid / root;
    (x, psi, xd)
}

fn reference(model: &GenericModel) -> Vec<f64> {
    let mut y = vec![0.0; 3];
    model.reference_coordinates(&mut y).unwrap();
    y
}

#[test]
fn dependent_coordinates_and_velocities_follow_the_minimal_ones() {
    let (_, model) = model();
    let (phi, phid) = (0.7, 2.0);
    let start = consistent_start(
        &model,
        &reference(&model),
        &[Some(phi), None, None],
        &[Some(phid), None, None],
        START_TOLERANCE,
    )
    .unwrap();
    let (x, psi, xd) = closed_form(phi, phid);
    // Newton to rounding on lengths of 0.1 m: 1e-13 leaves a few ulps of room.
    assert!(
        (start.open[2] - x).abs() < 1e-13,
        "x_s {} vs {x}",
        start.open[2]
    );
    assert!(
        (start.open[1] - psi).abs() < 1e-13,
        "psi {} vs {psi}",
        start.open[1]
    );
    assert!(
        (start.open_velocities[2] - xd).abs() < 1e-12,
        "ẋ_s {} vs {xd}",
        start.open_velocities[2]
    );
    assert_eq!(start.minimal, vec![phi]);
}

#[test]
fn a_consistent_dependent_value_is_accepted_and_an_inconsistent_one_refused() {
    let (_, model) = model();
    let phi = 0.7;
    let (x, _, xd) = closed_form(phi, 1.0);
    // Twelve significant digits: on the closure within the tolerance.
    let rounded = (x * 1e12).round() / 1e12;
    let start = consistent_start(
        &model,
        &reference(&model),
        &[Some(phi), None, Some(rounded)],
        &[Some(1.0), None, Some(xd)],
        START_TOLERANCE,
    );
    assert!(start.is_ok(), "{start:?}");
    // 0.1 mm off: refused, with the coordinate named and both values.
    let error = consistent_start(
        &model,
        &reference(&model),
        &[Some(phi), None, Some(x + 1e-4)],
        &[None; 3],
        START_TOLERANCE,
    )
    .unwrap_err()
    .to_string();
    assert!(
        error.contains("violates the loop closure") && error.contains("`x_s`"),
        "{error}"
    );
    // A dependent velocity off the velocity constraint: refused too.
    let error = consistent_start(
        &model,
        &reference(&model),
        &[Some(phi), None, None],
        &[Some(1.0), None, Some(xd + 1e-3)],
        START_TOLERANCE,
    )
    .unwrap_err()
    .to_string();
    assert!(error.contains("velocity of `x_s`"), "{error}");
}

#[test]
fn the_multiplier_formulation_refuses_an_inconsistent_start_instead_of_projecting_it() {
    let (_, model) = model();
    let phi = 0.7;
    let (x, psi, xd) = closed_form(phi, 1.0);
    let psid = {
        // d/dt of asin(−(r/L) sin φ) − φ.
        let s = -(R / L) * phi.sin();
        -(R / L) * phi.cos() / (1.0 - s * s).sqrt() - 1.0
    };
    let mut system = MultiplierSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let consistent = system
        .consistent_initial_state(&[phi, psi, x], &[1.0, psid, xd], START_TOLERANCE)
        .unwrap();
    let mut projected = consistent.clone();
    system.project(0.0, &mut projected).unwrap();
    for (a, b) in consistent.iter().zip(&projected) {
        assert!(
            (a - b).abs() < 1e-12,
            "a consistent start is not moved: {a} → {b}"
        );
    }
    // The slider 1 mm off: the projection would move it (what the Andrews start suffered)…
    let off = [phi, psi, x + 1e-3];
    let mut silently = system.initial_state(&off, &[1.0, psid, xd]).unwrap();
    system.project(0.0, &mut silently).unwrap();
    assert!(
        (silently[0] - phi).abs() > 1e-5,
        "the projection moves the crank too"
    );
    // …so the checked start refuses it, naming the closure.
    let error = system
        .consistent_initial_state(&off, &[1.0, psid, xd], START_TOLERANCE)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("violates the loop closure in position") && error.contains("slider_joint"),
        "{error}"
    );
}

#[test]
fn a_scenario_start_with_dependent_values_is_checked_in_both_formulations() {
    let (spec, model) = model();
    let phi = 0.7;
    let (x, _, _) = closed_form(phi, 0.0);
    let scenario = |formulation: &str, x_s: f64| {
        let text = format!(
            "[[scenarios]]\nname = \"s\"\nt_end = 0.01\nformulation = \"{formulation}\"\n\
             initial = {{ phi = {phi}, x_s = {x_s:.15} }}\n"
        );
        let base = std::path::Path::new(".");
        mbs_spec::scenario::parse_scenarios(&text, "s.toml", base, &spec, true)
            .unwrap()
            .remove(0)
    };
    let mut ends = Vec::new();
    for formulation in ["partitioned", "multipliers"] {
        let end = simulate_scenario_to_end(&model, &scenario(formulation, x)).unwrap();
        ends.push(end.coordinates[0]);
        let error = simulate_scenario_to_end(&model, &scenario(formulation, x + 1e-4))
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("scenario `s`") && error.contains("`x_s`"),
            "{formulation}: {error}"
        );
    }
    // Both started from the same consistent state: after 10 ms they agree to the
    // integration tolerance (rtol 1e-8 on a crank angle of order 1).
    assert!((ends[0] - ends[1]).abs() < 1e-6, "{ends:?}");
}
