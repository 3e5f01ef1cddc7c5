//! Runtime errors name what they are about by the spec's names (issue 13, item 11): a closure
//! and its component ("closure `slider_joint` (z)"), a generalized force ("generalized force of
//! `z`"), a coordinate, an input; never an index like "row 2" or "k[0]". One provoking case per
//! error class, run on the generated model (Builder, fixed-size closure where it applies) and
//! on the generic solver built from the same spec file.

use std::f64::consts::FRAC_PI_2;

use mbs_runtime::{
    ConstantInputs, FixedPartitioning, GenericModel, Multibody, MultiplierSystem, OdeSystem,
    PartitionedSystem, Partitioning, RuntimeError, StaticsOptions, equilibrium,
};

// The generated items these tests do not call (the fixed-size functions).
#[allow(dead_code)]
mod slider_crank {
    include!(concat!(env!("OUT_DIR"), "/agree_slider_crank.rs"));
}

#[allow(dead_code)]
mod spring_mass {
    include!(concat!(env!("OUT_DIR"), "/agree_spring_mass.rs"));
}

use slider_crank::AgreeSliderCrankModel;
use spring_mass::AgreeSpringMassModel;

fn generic(relative: &str) -> GenericModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(relative);
    let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{relative}: {d}"));
    GenericModel::new(&model).unwrap()
}

/// The message must contain every `names` entry and no index notation.
fn assert_named(error: &RuntimeError, names: &[&str]) {
    let text = error.to_string();
    for name in names {
        assert!(text.contains(name), "`{name}` missing from: {text}");
    }
    for index_form in ["row ", "closing condition ", "entry ", "[0]", "[1]", "[2]"] {
        assert!(!text.contains(index_form), "`{index_form}` in: {text}");
    }
}

#[test]
fn both_models_name_their_closing_conditions() {
    let generated = AgreeSliderCrankModel::new();
    let generic = generic("specs/slider_crank.toml");
    for model in [&generated as &dyn Multibody, &generic] {
        // The spec's one closure, a point closure in the plane: components x and z.
        assert_eq!(model.constraint_name(0), "slider_joint");
        assert_eq!(model.constraint_component(0), "x");
        assert_eq!(model.constraint_name(1), "slider_joint");
        assert_eq!(model.constraint_component(1), "z");
    }
}

/// A crank longer than the rod (r = 0.5 m > L = 0.3 m) at φ = 90°: the rod end stays at least
/// 0.2 m above the slider's line, so the z component cannot close; Newton either runs out of
/// iterations on it or stalls where ∂c_z/∂ψ vanishes (the rod hanging straight down).
fn assert_unclosable_loop_is_named(error: &RuntimeError) {
    match error {
        RuntimeError::ClosureNotConverged { .. } => {
            assert_named(error, &["closure `slider_joint` (z)"])
        }
        RuntimeError::SingularClosingJacobian { .. } => {
            assert_named(error, &["dependent coordinate `"])
        }
        other => panic!("expected a loop-closure failure, got {other}"),
    }
}

#[test]
fn a_loop_that_cannot_close_names_its_closure_component() {
    let mut generated = AgreeSliderCrankModel::new();
    let mut generic = generic("specs/slider_crank.toml");
    generated.set_parameter("r", 0.5).unwrap();
    generic.set_parameter("r", 0.5).unwrap();
    for model in [&generated as &dyn Multibody, &generic] {
        let mut closure = Partitioning::new(model).unwrap();
        let error = closure
            .close_positions(model, 0.0, &[FRAC_PI_2])
            .unwrap_err();
        assert_unclosable_loop_is_named(&error);
    }
    // The fixed-size closure of the generated model, through the system that names its errors.
    let mut system = PartitionedSystem::with_closure(
        &generated,
        ConstantInputs(vec![0.0]),
        FixedPartitioning::<3, 1, 2, 1>::new(&generated).unwrap(),
    )
    .unwrap();
    let mut dx = [0.0; 2];
    let error = system
        .derivative(0.0, &[FRAC_PI_2, 0.0], &mut dx)
        .unwrap_err();
    assert_unclosable_loop_is_named(&error);
}

#[test]
fn the_multiplier_projection_names_the_closure() {
    let mut generated = AgreeSliderCrankModel::new();
    let mut generic = generic("specs/slider_crank.toml");
    generated.set_parameter("r", 0.5).unwrap();
    generic.set_parameter("r", 0.5).unwrap();
    for model in [&generated as &dyn Multibody, &generic] {
        let mut system = MultiplierSystem::new(model, ConstantInputs(vec![0.0])).unwrap();
        // y^b = (φ, ψ, x_s) = (90°, 0, 0.3): 0.5 m off in z.
        let mut x = [FRAC_PI_2, 0.0, 0.3, 0.0, 0.0, 0.0];
        let error = system.project(0.0, &mut x).unwrap_err();
        match &error {
            // Newton's worst condition, or the redundant row of C Cᵀ: a closure either way.
            RuntimeError::ClosureNotConverged { .. }
            | RuntimeError::SingularClosingJacobian { .. } => {
                assert_named(&error, &["closure `slider_joint` ("])
            }
            other => panic!("expected a projection failure, got {other}"),
        }
    }
}

/// The spring of `spring_mass.toml` at the largest finite stiffness, stretched by 9 m: its
/// force k · 9 m overflows to infinity, which enters `k` (M and q stay finite).
#[test]
fn a_non_finite_generalized_force_is_named_by_its_coordinate() {
    let mut generated = AgreeSpringMassModel::new();
    let mut generic = generic("specs/spring_mass.toml");
    generated.set_parameter("k", 1e308).unwrap();
    generic.set_parameter("k", 1e308).unwrap();
    for model in [&generated as &dyn Multibody, &generic] {
        let mut system = PartitionedSystem::new(model, ConstantInputs(vec![0.0])).unwrap();
        let mut dx = [0.0; 2];
        let error = system.derivative(0.5, &[-8.0, 0.0], &mut dx).unwrap_err();
        assert!(
            matches!(error, RuntimeError::NonFinite { quantity: "k", .. }),
            "{error}"
        );
        assert_named(
            &error,
            &["k is not finite at t = 0.5 s: generalized force of `z`"],
        );
    }
}

/// A non-finite input is refused by name before the model sees it (the generated code's
/// simplifications assume finite symbols), by every entry point: the partitioned system with
/// either closure, the closure itself, and the multiplier formulation.
#[test]
fn a_non_finite_input_is_named() {
    let generated = AgreeSpringMassModel::new();
    let generic = generic("specs/spring_mass.toml");
    for model in [&generated as &dyn Multibody, &generic] {
        for bad in [f64::NAN, f64::INFINITY] {
            let mut system = PartitionedSystem::new(model, ConstantInputs(vec![bad])).unwrap();
            let mut dx = [0.0; 2];
            let error = system.derivative(0.0, &[0.1, 0.0], &mut dx).unwrap_err();
            assert_named(&error, &["inputs is not finite at t = 0 s: input `F`"]);

            let mut closure = Partitioning::new(model).unwrap();
            closure.close_positions(model, 0.0, &[0.1]).unwrap();
            closure.close_velocities(&[0.0]).unwrap();
            let error = closure.evaluate_reduced(model, 0.0, &[bad]).unwrap_err();
            assert_named(&error, &["input `F`"]);

            let mut system = MultiplierSystem::new(model, ConstantInputs(vec![bad])).unwrap();
            let mut dx = [0.0; 2];
            let error = system.derivative(0.0, &[0.1, 0.0], &mut dx).unwrap_err();
            assert_named(&error, &["input `F`"]);
        }
    }
    let mut fixed = FixedPartitioning::<1, 1, 0, 1>::new(&generated).unwrap();
    fixed.close_positions(&generated, 0.0, &[0.1]).unwrap();
    fixed.close_velocities(&[0.0]).unwrap();
    let error = fixed
        .evaluate_reduced(&generated, 0.0, &[f64::NAN])
        .unwrap_err()
        .named(&generated);
    assert_named(&error, &["input `F`"]);
}

/// Without its spring (k = 0) the hanging mass has no equilibrium: the statics error says
/// which coordinate's generalized force stays unbalanced (m g = 19.62 N on `z`).
#[test]
fn an_equilibrium_that_does_not_exist_names_the_unbalanced_coordinate() {
    let mut generated = AgreeSpringMassModel::new();
    let mut generic = generic("specs/spring_mass.toml");
    generated.set_parameter("k", 0.0).unwrap();
    generic.set_parameter("k", 0.0).unwrap();
    for model in [&generated as &dyn Multibody, &generic] {
        let error = equilibrium(model, &[0.0], &[0.0], StaticsOptions::default()).unwrap_err();
        match &error {
            RuntimeError::StaticsNotConverged { residual, .. } => {
                // The residual is the weight m g (2 kg · 9.81 m/s²), which nothing balances.
                assert!((residual - 19.62).abs() < 1e-9, "{error}");
                assert_named(&error, &["largest in the generalized force of `z`"]);
            }
            other => panic!("expected a statics failure, got {other}"),
        }
    }
}
