//! Errors that say what went wrong and where, by name (issue 13): an unstable equilibrium is
//! reported with its growing eigenvalue and the coordinate it moves; a mass matrix that is
//! indefinite or singular is told apart and judged against its own scale; a collapsing step
//! size names the state component that forced it; a loop driven into a dead centre says that
//! its closing Jacobian became singular.

mod common;

use common::*;
use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, MatrixProblem, OdeSystem,
    PartitionedSystem, Partitioning, Radau5, Radau5Options, RuntimeError, linearize, modes,
    require_stable,
};

#[test]
fn an_upright_pendulum_is_reported_unstable_with_its_eigenvalue_and_coordinate() {
    let model = rod_pendulum();
    // Upright, φ = π: λ = ±√(m g l / (I + m l²)) in closed form (J φ̈ = m g l δφ).
    let linear = linearize(&model, &[std::f64::consts::PI], &[0.0], &[], &[]).unwrap();
    let all = modes(&linear.a).unwrap();
    let err = require_stable(&all, &["phi"]).unwrap_err();
    let (m, l, i) = (model.mass, model.length, model.inertia);
    let lambda = (m * G * l / (i + m * l * l)).sqrt();
    let RuntimeError::UnstableEquilibrium { count, ref details } = err else {
        panic!("{err}")
    };
    assert_eq!(count, 1, "{err}");
    // The eigenvalue printed with 5 significant digits, and the coordinate with its share.
    assert!(details.contains(&format!("λ = {lambda:.4e} 1/s")), "{err}");
    assert!(details.contains("`phi` 100 %"), "{err}");
    assert!(
        err.to_string().starts_with("the equilibrium is unstable"),
        "{err}"
    );
    // Hanging, φ = 0: stable.
    let linear = linearize(&model, &[0.0], &[0.0], &[], &[]).unwrap();
    require_stable(&modes(&linear.a).unwrap(), &["phi"]).unwrap();
}

fn mass_matrix_error(mass: f64) -> RuntimeError {
    let model = SpringMass {
        mass,
        stiffness: 100.0,
        damping: 0.0,
    };
    let mut system = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut dx = [0.0; 2];
    system.derivative(0.0, &[0.1, 0.0], &mut dx).unwrap_err()
}

#[test]
fn a_negative_mass_is_not_positive_definite_and_a_zero_mass_singular_by_name() {
    let err = mass_matrix_error(-2.0);
    match &err {
        RuntimeError::MassMatrix {
            problem, at, pivot, ..
        } => {
            assert_eq!(*problem, MatrixProblem::NotPositiveDefinite);
            assert_eq!(at, "coordinate `z`");
            assert_eq!(*pivot, -2.0);
        }
        other => panic!("{other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("reduced mass matrix is not positive definite"),
        "{text}"
    );
    assert!(text.contains("pivot -2.0000e0 at coordinate `z`"), "{text}");
    assert!(text.contains("negative mass"), "{text}");

    let err = mass_matrix_error(0.0);
    assert!(
        matches!(
            err,
            RuntimeError::MassMatrix {
                problem: MatrixProblem::Singular,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("is singular"), "{err}");
    // A small mass is not singular: the test is relative to the matrix, not absolute.
    let model = SpringMass {
        mass: 1e-9,
        stiffness: 1e-7,
        damping: 0.0,
    };
    let mut system = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    let mut dx = [0.0; 2];
    system.derivative(0.0, &[0.1, 0.0], &mut dx).unwrap();
}

/// `ȧ = −a` (harmless) and `ḃ = b²` (b = 1/(1 − t): blows up at t = 1).
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dimension(&self) -> usize {
        2
    }
    fn derivative(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), RuntimeError> {
        dx[0] = -x[0];
        dx[1] = x[1] * x[1];
        Ok(())
    }
    fn state_name(&self, i: usize) -> String {
        ["`a`", "`b`"][i].to_owned()
    }
}

#[test]
fn a_collapsing_step_names_the_component_that_forced_it() {
    let mut x = [1.0, 1.0];
    let mut dopri = DormandPrince::new(2, DormandPrinceOptions::with_tolerances(1e-8, 1e-10));
    let err = dopri
        .integrate(&mut BlowUp, 0.0, &mut x, 2.0, 0.1, |_, _| Ok(()))
        .unwrap_err();
    match &err {
        RuntimeError::StepSizeCollapsed {
            time, component, ..
        } => {
            assert_eq!(component, "`b`");
            // The singularity is at t = 1 exactly.
            assert!((time - 1.0).abs() < 1e-3, "{err}");
        }
        other => panic!("{other}"),
    }
    assert!(
        err.to_string()
            .contains("the error estimate of `b` forced it"),
        "{err}"
    );
}

#[test]
fn a_collapsing_implicit_step_names_the_component_and_the_test_that_forced_it() {
    // Radau5 is not limited by stiffness; what stops it at the blow-up of `b` at t = 1 is the
    // model itself, and the error must say which component and which test (error estimate or
    // the stages' Newton iteration) shrank the step.
    let mut x = [1.0, 1.0];
    let mut radau = Radau5::new(2, Radau5Options::with_tolerances(1e-8, 1e-10));
    let err = radau
        .integrate(&mut BlowUp, 0.0, &mut x, 2.0, 0.1, |_, _| Ok(()))
        .unwrap_err();
    let text = err.to_string();
    match &err {
        RuntimeError::ImplicitStepCollapsed {
            time,
            component,
            cause,
            ..
        } => {
            assert_eq!(component, "`b`", "{text}");
            assert!((time - 1.0).abs() < 1e-3, "{text}");
            assert!(text.contains(&cause.describe("`b`")), "{text}");
            assert!(text.contains(cause.hint()), "{text}");
        }
        other => panic!("{other}"),
    }
}

#[test]
fn the_state_of_a_closed_loop_system_is_named_by_coordinate() {
    let model = SliderCrank::standard();
    let system = PartitionedSystem::new(&model, ConstantInputs(vec![0.0])).unwrap();
    assert_eq!(system.state_name(0), "coordinate `theta`");
    assert_eq!(system.state_name(1), "velocity of `theta`");
}

#[test]
fn a_loop_at_its_dead_centre_reports_a_singular_closing_jacobian() {
    // A crank a hair longer than the coupler (r = L (1 + 1e-9)) driven to θ = 90°: the coupler
    // would have to stand vertical (ψ = 90°), where ∂c/∂(ψ, s) = [[−L sin ψ, −1],
    // [−L cos ψ, 0]] has determinant −L cos ψ = 0, and even there the loop misses closing by
    // r − L = 3e-10 m, above the 1e-12 tolerance: Newton stalls at the toggle position.
    let mut model = SliderCrank::standard();
    model.rod = 0.3;
    model.crank = 0.3 * (1.0 + 1e-9);
    let mut closure = Partitioning::new(&model).unwrap();
    let err = closure
        .close_positions(&model, 0.0, &[std::f64::consts::FRAC_PI_2])
        .unwrap_err();
    let text = err.to_string();
    match err {
        RuntimeError::ClosureNotConverged {
            jacobian_conditioning: Some(r),
            ref partition,
            ..
        } => {
            // Newton stalls with ψ about √(2 · 5e-10 / L) ≈ 6e-5 rad from vertical, so
            // σ_min/σ_max ≈ cos ψ ~ 1e-5.
            assert!(r < 1e-4, "{text}");
            assert!(text.contains("dead centre"), "{text}");
            // The LU pivot ratio of C_d: cos ψ against the first pivot L = 0.3 m, about 2e-4
            // (σ_min/σ_max is smaller by the column scales, m/rad against 1).
            let p = partition.as_ref().expect("a degenerated partition");
            assert!(p.pivot_ratio < 1e-3, "{text}");
        }
        RuntimeError::SingularClosingJacobian { .. } => {
            assert!(text.contains("closing Jacobian is singular"), "{text}");
        }
        other => panic!("{other}"),
    }
    // Either way the message says that the partition degenerated, names its dependent
    // coordinates, gives the pivot ratio and what to do instead (issue 13, item 13).
    assert!(!text.contains("  "), "{text}");
    for part in [
        "the partition degenerated",
        "(`psi`, `s`)",
        "pivot ratio min|u_kk|/max|u_kk| = ",
        "integrate_repartitioned",
        "multiplier formulation",
    ] {
        assert!(text.contains(part), "no {part:?} in: {text}");
    }
}

#[test]
fn a_regular_closure_that_does_not_converge_blames_no_partition() {
    // The slider-crank with a crank longer than the rod, driven to θ = 90°: the rod cannot
    // reach the guide (r sin θ > L), Newton cannot close the loop, but C_d is regular where it
    // gives up.
    let mut model = SliderCrank::standard();
    model.rod = 0.3;
    model.crank = 0.5;
    let mut closure = Partitioning::new(&model).unwrap();
    let err = closure
        .close_positions(&model, 0.0, &[std::f64::consts::FRAC_PI_2])
        .unwrap_err();
    let text = err.to_string();
    match err {
        RuntimeError::ClosureNotConverged {
            partition: None, ..
        }
        | RuntimeError::SingularClosingJacobian { .. } => {}
        other => panic!("{other}"),
    }
    if text.contains("did not converge") {
        assert!(!text.contains("partition degenerated"), "{text}");
    }
}
