//! Issue 14's check of closures that inputs move: a slider-crank whose crank angle is given by
//! inputs (`specs/input_driven_slider_crank.toml`: `prescribed = "u_phi"` with
//! `prescribed_velocity = "u_phid"` and `prescribed_acceleration = "u_phidd"`), fed with
//! `φ(t) = ω t + B sin(ν t)` and its derivatives, against
//!
//! - the closed-form slider motion derived by hand (as in `driven_slider_crank.rs`, the same
//!   mechanism): `x_s = r cos φ + w`, `w = √(L² − r² sin² φ)`,
//!   `x_s′ = −r sin φ − r² sin φ cos φ / w`,
//!   `x_s″ = −r cos φ − r² (cos² φ − sin² φ) / w − r⁴ sin² φ cos² φ / w³`,
//!   `ẋ_s = x_s′ φ̇`, `ẍ_s = x_s″ φ̇² + x_s′ φ̈`;
//! - the existing `driven_slider_crank` model, where the same motion is an expression of `t`
//!   (an independent path: its `c_t` and `γ` come from the symbolic `diff` by `t` in the
//!   generated code and from jets along `t` in the generic solver, here from the given inputs);
//!
//! on both models (generated and generic), both loop closures (`Partitioning`,
//! `FixedPartitioning`) and the multiplier formulation. Then generated against generic
//! `c(y^b, u, t)`, `C`, `γ`, `c_t` at seeded states and inputs, and the errors of the
//! time-only methods.

use mbs_runtime::nalgebra::DMatrix;
use mbs_runtime::{
    DormandPrince, DormandPrinceOptions, Evaluation, Excitation, FixedPartitioning, GenericModel,
    Multibody, MultiplierSystem, OdeSystem, PartitionedSystem, Partitioning,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

mod slider_crank_motion;
use slider_crank_motion::{L, R, crank, slider};

#[allow(dead_code)]
mod by_inputs {
    include!(concat!(
        env!("OUT_DIR"),
        "/agree_input_driven_slider_crank.rs"
    ));
}
#[allow(dead_code)]
mod by_time {
    include!(concat!(env!("OUT_DIR"), "/agree_driven_slider_crank.rs"));
}
use by_inputs::AgreeInputDrivenSliderCrankModel as ByInputs;
use by_time::AgreeDrivenSliderCrankModel as ByTime;

/// The inputs `[T_p, u_phi, u_phid, u_phidd]` that command the crank of `crank(t)`, with no
/// pendulum torque.
fn command(t: f64) -> [f64; 4] {
    let (phi, phid, phidd) = crank(t);
    [0.0, phi, phid, phidd]
}

fn generic(spec: &str) -> GenericModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
    let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{d}"));
    GenericModel::new(&model).unwrap()
}

fn generic_by_inputs() -> GenericModel {
    generic("specs/input_driven_slider_crank.toml")
}

/// The commanded crank as an excitation: `u(t) = command(t)`, no extra states.
#[derive(Clone, Debug)]
struct Command;

impl Excitation for Command {
    fn extra_states(&self) -> usize {
        0
    }
    fn inputs(&self, t: f64, _y: &[f64], _yd: &[f64], _extra: &[f64], u: &mut [f64]) {
        u.copy_from_slice(&command(t));
    }
    fn extra_derivatives(
        &self,
        _t: f64,
        _y: &[f64],
        _yd: &[f64],
        _extra: &[f64],
        _u: &[f64],
        _dx: &mut [f64],
    ) {
    }
}

/// The pendulum's state along the test's path (any path: the slider does not depend on it).
fn pendulum(t: f64) -> (f64, f64) {
    (0.6 * (1.3 * t).sin(), 0.78 * (1.3 * t).cos())
}

// Index of x_s in y^b = (psi, x_s, theta).
const X_S: usize = 1;

/// Open-loop `y^b`, `ẏ^b`, `ÿ^b` and the pendulum's `θ̈` of one closed state.
type Closed = ([[f64; 3]; 3], f64);

/// Over 2000 times `t = k · 2.5 ms` (5 s, 9.6 crank turns): the largest deviation of the
/// slider's position, velocity and acceleration from the closed form, and the largest
/// difference of `y^b`, `ẏ^b`, `ÿ^b` (all entries) and `θ̈` from `reference`, closing each
/// state with `close(t, θ, θ̇)`.
fn deviations(
    mut close: impl FnMut(f64, f64, f64) -> Closed,
    mut reference: impl FnMut(f64, f64, f64) -> Closed,
) -> ([f64; 3], [f64; 4]) {
    let (mut closed_form, mut against) = ([0.0f64; 3], [0.0f64; 4]);
    for k in 0..2000 {
        let t = k as f64 * 2.5e-3;
        let (theta, thetad) = pendulum(t);
        let (open, thetadd) = close(t, theta, thetad);
        let (phi, phid, phidd) = crank(t);
        for (w, (o, e)) in closed_form
            .iter_mut()
            .zip(open.iter().zip(slider(phi, phid, phidd)))
        {
            *w = w.max((o[X_S] - e).abs());
        }
        let (other, other_thetadd) = reference(t, theta, thetad);
        for (w, (a, b)) in against.iter_mut().zip(open.iter().zip(&other)) {
            let d = a
                .iter()
                .zip(b)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            *w = w.max(d);
        }
        against[3] = against[3].max((thetadd - other_thetadd).abs());
    }
    (closed_form, against)
}

/// Tolerances against the closed form, those of `driven_slider_crank.rs` (measured there
/// 1.7e-16 m, 4.8e-13 m/s, 1.4e-13 m/s²; the commanded crank closes the same equations): the
/// position is Newton's with one more correction (rounding of x_s ≈ 0.4 m), the velocity a
/// solve with C_d of terms of order |ψ̇| L ≈ 5 m/s, the acceleration likewise. A `c_t` without
/// the given velocity (an error of ẋ_s up to 2.4 m/s) or a `γ` without the given acceleration
/// (errors of m/s²) fails them by orders of magnitude.
const CLOSED_FORM: [f64; 3] = [1e-14, 5e-12, 2e-12];

/// Tolerances against the time-driven model at the same states: the same equations with
/// `sin(u_phi)` in place of `sin(ω t + B sin ν t)` and the given `φ̇`, `φ̈` in place of their
/// symbolic derivatives (or jets), so only rounding differs. Measured (generated, generic):
/// y^b 0 and 0, ẏ^b 1.8e-15 and 3.6e-15, ÿ^b and θ̈ 2.1e-14 and 4.3e-14 (entries up to
/// 30 rad/s and 600 rad/s²); the bounds leave a factor of ten or more, and a commanded
/// velocity or acceleration that entered wrongly would differ by the entries themselves.
const AGAINST_TIME: [f64; 4] = [1e-14, 5e-14, 5e-13, 5e-13];

fn assert_within(what: &str, (closed_form, against): ([f64; 3], [f64; 4])) {
    eprintln!("{what}: closed form {closed_form:?}, against the time-driven model {against:?}");
    for ((name, w), tol) in ["position", "velocity", "acceleration"]
        .iter()
        .zip(closed_form)
        .zip(CLOSED_FORM)
    {
        assert!(
            w <= tol,
            "{what}: slider {name} off the closed form by {w:e} (tolerance {tol:e})"
        );
    }
    for ((name, w), tol) in ["y^b", "ẏ^b", "ÿ^b", "θ̈"]
        .iter()
        .zip(against)
        .zip(AGAINST_TIME)
    {
        assert!(
            w <= tol,
            "{what}: {name} differs from the time-driven model by {w:e} (tolerance {tol:e})"
        );
    }
}

/// `Partitioning` on `model` (input-driven) against `Partitioning` on `time` (time-driven).
fn partitioned(model: &dyn Multibody, time: &dyn Multibody) -> ([f64; 3], [f64; 4]) {
    let mut closure = Partitioning::new(model).unwrap();
    let mut reference = Partitioning::new(time).unwrap();
    let take = |c: &Partitioning, ydd: f64| -> Closed {
        let t3 = |v: &[f64]| [v[0], v[1], v[2]];
        (
            [
                t3(c.open_coordinates()),
                t3(c.open_velocities()),
                t3(c.open_accelerations()),
            ],
            ydd,
        )
    };
    deviations(
        |t, theta, thetad| {
            let mut ydd = [0.0];
            closure
                .accelerations(model, t, &[theta], &[thetad], &command(t), &mut ydd)
                .unwrap();
            take(&closure, ydd[0])
        },
        |t, theta, thetad| {
            let mut ydd = [0.0];
            reference
                .accelerations(time, t, &[theta], &[thetad], &[0.0], &mut ydd)
                .unwrap();
            take(&reference, ydd[0])
        },
    )
}

#[test]
fn generated_partitioning_follows_the_closed_form_and_the_time_driven_model() {
    assert_within(
        "generated, Partitioning",
        partitioned(&ByInputs::new(), &ByTime::new()),
    );
}

#[test]
fn generic_partitioning_follows_the_closed_form_and_the_time_driven_model() {
    assert_within(
        "generic, Partitioning",
        partitioned(
            &generic_by_inputs(),
            &generic("specs/driven_slider_crank.toml"),
        ),
    );
}

#[test]
fn fixed_partitioning_follows_the_closed_form_and_the_time_driven_model() {
    let (model, time) = (ByInputs::new(), ByTime::new());
    let mut closure = FixedPartitioning::<3, 1, 2, 4>::new(&model).unwrap();
    let mut reference = FixedPartitioning::<3, 1, 2, 1>::new(&time).unwrap();
    let result = deviations(
        |t, theta, thetad| {
            let mut ydd = [0.0];
            closure
                .accelerations(&model, t, &[theta], &[thetad], &command(t), &mut ydd)
                .unwrap();
            (
                [
                    *closure.open_coordinates(),
                    *closure.open_velocities(),
                    *closure.open_accelerations(),
                ],
                ydd[0],
            )
        },
        |t, theta, thetad| {
            let mut ydd = [0.0];
            reference
                .accelerations(&time, t, &[theta], &[thetad], &[0.0], &mut ydd)
                .unwrap();
            (
                [
                    *reference.open_coordinates(),
                    *reference.open_velocities(),
                    *reference.open_accelerations(),
                ],
                ydd[0],
            )
        },
    );
    assert_within("generated, FixedPartitioning", result);
}

/// θ(1 s) of the time-driven model, partitioned, at rtol 1e-11.
fn theta_time_driven(time: &dyn Multibody) -> f64 {
    let options = DormandPrinceOptions::with_tolerances(1e-11, 1e-13);
    let mut system = PartitionedSystem::new(time, mbs_runtime::ConstantInputs(vec![0.0])).unwrap();
    let mut x = system.initial_state(&[0.0], &[0.0]).unwrap();
    DormandPrince::new(system.dimension(), options)
        .integrate(&mut system, 0.0, &mut x, 1.0, 1.0, |_: f64, _: &[f64]| {
            Ok(())
        })
        .unwrap();
    x[0]
}

/// Integrate `system` from `x` over [0, 1] s at rtol 1e-11 (as `driven_slider_crank.rs`).
fn run(system: &mut impl OdeSystem, x: &mut [f64]) {
    let options = DormandPrinceOptions::with_tolerances(1e-11, 1e-13);
    DormandPrince::new(system.dimension(), options)
        .integrate(system, 0.0, x, 1.0, 1.0, |_: f64, _: &[f64]| Ok(()))
        .unwrap();
}

/// The dynamics, with the crank commanded through the excitation: the pendulum's angle after
/// 1 s from the partitioned (both closures) and the multiplier formulations of the
/// input-driven model equals the time-driven model's; the multiplier run's slider stays on the
/// closed form and on `c(y^b, u, t) = 0`, `C ẏ^b + c_t = 0`.
fn formulations_agree(model: &dyn Multibody, time: &dyn Multibody) {
    let theta_time = theta_time_driven(time);
    let mut partitioned = PartitionedSystem::new(model, Command).unwrap();
    let mut x = partitioned.initial_state(&[0.0], &[0.0]).unwrap();
    run(&mut partitioned, &mut x);
    eprintln!("θ(1): partitioned − time-driven {:e}", x[0] - theta_time);
    // Both runs integrate the same equations (up to rounding, see AGAINST_TIME) with the same
    // integrator and tolerances, so they take the same steps: measured 3.3e-16 rad
    // (generated) and 1.8e-15 rad (generic) on a swing of 0.27 rad. 1e-12 rad leaves room
    // for a step decision that rounding flips; an error in the commanded terms changes θ(1)
    // by more than 1e-3 rad.
    assert!(
        (x[0] - theta_time).abs() <= 1e-12,
        "θ(1): input-driven partitioned {} vs time-driven {theta_time}",
        x[0]
    );

    let mut multipliers = MultiplierSystem::new(model, Command).unwrap();
    // The consistent start at t = 0 (φ = 0, dead centre): ψ = 0, x_s = r + L, ẋ_s = 0 and
    // ψ̇ = −φ̇ (1 + r/L).
    let (_, phid, _) = crank(0.0);
    let mut x = multipliers
        .consistent_initial_state(
            &[0.0, R + L, 0.0],
            &[-phid * (1.0 + R / L), 0.0, 0.0],
            1e-12,
        )
        .unwrap();
    run(&mut multipliers, &mut x);
    let (c, cv) = multipliers.constraint_violation_at(1.0, &x).unwrap();
    eprintln!(
        "θ(1): multipliers − time-driven {:e}; violation {c:e} m, {cv:e} m/s",
        x[2] - theta_time
    );
    // The two formulations differ by the integration error at rtol 1e-11 (measured 2.2e-12
    // rad, as for the time-driven model's own formulations in driven_slider_crank.rs).
    assert!(
        (x[2] - theta_time).abs() <= 1e-10,
        "θ(1): input-driven multipliers {} vs time-driven {theta_time}",
        x[2]
    );
    // Projected onto the closures at the commanded inputs to the Newton tolerance 1e-12.
    assert!(c <= 1e-12 && cv <= 1e-12, "violation {c:e} m, {cv:e} m/s");
    let (phi, phid, phidd) = crank(1.0);
    let exact = slider(phi, phid, phidd);
    // The projection's tolerance, as in driven_slider_crank.rs (measured 3.7e-13 m and
    // 5.4e-13 m/s there).
    assert!(
        (x[X_S] - exact[0]).abs() <= 3e-12 && (x[3 + X_S] - exact[1]).abs() <= 5e-12,
        "multipliers' slider at t = 1: {} m, {} m/s vs {exact:?}",
        x[X_S],
        x[3 + X_S]
    );
}

#[test]
fn generated_formulations_agree_with_the_time_driven_model() {
    formulations_agree(&ByInputs::new(), &ByTime::new());
}

#[test]
fn generic_formulations_agree_with_the_time_driven_model() {
    formulations_agree(
        &generic_by_inputs(),
        &generic("specs/driven_slider_crank.toml"),
    );
}

/// The fixed-size closure inside `PartitionedSystem` gets the step's inputs too.
#[test]
fn fixed_partitioning_in_a_run_agrees_with_the_time_driven_model() {
    let (model, time) = (ByInputs::new(), ByTime::new());
    let closure = FixedPartitioning::<3, 1, 2, 4>::new(&model).unwrap();
    let mut system = PartitionedSystem::with_closure(&model, Command, closure).unwrap();
    let mut x = system.initial_state(&[0.0], &[0.0]).unwrap();
    run(&mut system, &mut x);
    let theta_time = theta_time_driven(&time);
    eprintln!(
        "θ(1): FixedPartitioning − time-driven {:e}",
        x[0] - theta_time
    );
    // As in `formulations_agree` (the fixed-size closure's rounding differs a little from the
    // run-time-sized one's: different LU code).
    assert!(
        (x[0] - theta_time).abs() <= 1e-12,
        "θ(1): input-driven FixedPartitioning {} vs time-driven {theta_time}",
        x[0]
    );
}

/// `max |a − b| ≤ 1e-12 · max(max |a|, 1)`.
fn assert_close(what: &str, state: usize, a: &[f64], b: &[f64]) {
    let scale = a.iter().chain(b).fold(1.0f64, |m, v| m.max(v.abs()));
    let error = (a.iter().zip(b)).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        error <= 1e-12 * scale,
        "state {state}: {what} differs by {error:e} (scale {scale:e})\n generated {a:?}\n generic   {b:?}"
    );
}

/// Generated against generic at 1000 seeded states and inputs: `c(y^b, u, t)`, `C`, `c_t`
/// through the input-taking methods, `γ` through `evaluate` (the generated one symbolic in
/// `u`, the generic one from the jets of the motion the inputs give). Their terms are of
/// order r, L (0.1–0.3 m) times rates up to 30 rad/s squared: 1e-12 relative to the largest
/// entry (at least 1) is some thousand ulps of that, where a wrong sign or a missing input
/// term is of the order of the entries themselves.
#[test]
fn generated_and_generic_closures_agree_at_seeded_states_and_inputs() {
    let generated = ByInputs::new();
    let generic = generic_by_inputs();
    let dims = generated.dimensions();
    let (n, m) = (dims.open_coordinates, dims.constraints);
    let mut rng = ChaCha8Rng::seed_from_u64(1414);
    let (mut a, mut b) = (Evaluation::new(dims), Evaluation::new(dims));
    let (mut c_a, mut c_b) = (vec![0.0; m], vec![0.0; m]);
    let (mut cj_a, mut cj_b) = (DMatrix::zeros(m, n), DMatrix::zeros(m, n));
    for state in 0..1000 {
        let y = [
            rng.random_range(-3.2..3.2),
            rng.random_range(0.1..0.5),
            rng.random_range(-1.0..1.0),
        ];
        let yd: Vec<f64> = (0..n).map(|_| rng.random_range(-20.0..20.0)).collect();
        let u = [
            rng.random_range(-10.0..10.0),
            rng.random_range(-7.0..7.0),
            rng.random_range(-30.0..30.0),
            rng.random_range(-100.0..100.0),
        ];
        let t = rng.random_range(0.0..10.0);
        generated
            .closing_conditions_with_inputs(&y, &u, t, &mut c_a)
            .unwrap();
        generic
            .closing_conditions_with_inputs(&y, &u, t, &mut c_b)
            .unwrap();
        assert_close("c(y, u, t)", state, &c_a, &c_b);
        generated
            .closing_jacobian_with_inputs(&y, &u, t, &mut cj_a)
            .unwrap();
        generic
            .closing_jacobian_with_inputs(&y, &u, t, &mut cj_b)
            .unwrap();
        assert_close("C(y, u, t)", state, cj_a.as_slice(), cj_b.as_slice());
        generated
            .closing_rate_with_inputs(&y, &u, t, &mut c_a)
            .unwrap();
        generic
            .closing_rate_with_inputs(&y, &u, t, &mut c_b)
            .unwrap();
        assert_close("c_t(y, u, t)", state, &c_a, &c_b);
        // c_t is C_p φ̇: linear in u_phid, and zero without it.
        let mut still = u;
        still[2] = 0.0;
        generated
            .closing_rate_with_inputs(&y, &still, t, &mut c_a)
            .unwrap();
        assert!(c_a.iter().all(|&v| v == 0.0), "c_t at rest: {c_a:?}");
        generated.evaluate(&y, &yd, &u, t, &mut a).unwrap();
        generic.evaluate(&y, &yd, &u, t, &mut b).unwrap();
        assert_close("gamma", state, a.gamma.as_slice(), b.gamma.as_slice());
        assert_close("c in evaluate", state, a.c.as_slice(), b.c.as_slice());
    }
}

/// The closed form of the closure itself: at a commanded `(φ, φ̇)` the consistent start has
/// the slider at `x_s(φ)` with `ẋ_s = x_s′ φ̇` (from `c_t` with the given velocity).
#[test]
fn consistent_start_closes_at_the_given_inputs() {
    let models: [Box<dyn Multibody>; 2] =
        [Box::new(ByInputs::new()), Box::new(generic_by_inputs())];
    for model in &models {
        let (phi, phid) = (0.7, 3.0);
        let reference = [0.0, R + L, 0.0];
        let start = mbs_runtime::consistent_start_with_inputs(
            model.as_ref(),
            &reference,
            &[None, None, Some(0.1)],
            &[None, None, Some(0.0)],
            &[0.0, phi, phid, 0.0],
            mbs_runtime::START_TOLERANCE,
        )
        .unwrap();
        let exact = slider(phi, phid, 0.0);
        // Newton's tolerance and one correction (1e-14 m, as CLOSED_FORM); the velocity from a
        // solve with C_d (5e-12 m/s, as CLOSED_FORM).
        assert!(
            (start.open[X_S] - exact[0]).abs() <= 1e-14
                && (start.open_velocities[X_S] - exact[1]).abs() <= 5e-12,
            "start {:?} / {:?} vs {exact:?}",
            start.open,
            start.open_velocities
        );
    }
}

/// Closures that inputs move are never evaluated at some fixed `u`: the time-only and the
/// time-less methods refuse with an error naming the input-taking one, on both models and in
/// both closures and the consistent start.
#[test]
fn time_only_methods_refuse_with_the_input_taking_name() {
    let models: [Box<dyn Multibody>; 2] =
        [Box::new(ByInputs::new()), Box::new(generic_by_inputs())];
    for model in &models {
        let y = [0.0, R + L, 0.0];
        let mut c = [0.0; 2];
        let mut cj = DMatrix::zeros(2, 3);
        let expect = |error: mbs_runtime::ModelError, name: &str| {
            assert!(error.to_string().contains(name), "{error}");
        };
        expect(
            model.closing_conditions_at(&y, 0.1, &mut c).unwrap_err(),
            "closing_conditions_with_inputs",
        );
        expect(
            model.closing_jacobian_at(&y, 0.1, &mut cj).unwrap_err(),
            "closing_jacobian_with_inputs",
        );
        expect(
            model.closing_rate(&y, 0.1, &mut c).unwrap_err(),
            "closing_rate_with_inputs",
        );
        expect(
            model.closing_conditions(&y, &mut c).unwrap_err(),
            "closing_conditions_with_inputs",
        );
        expect(
            model.closing_jacobian(&y, &mut cj).unwrap_err(),
            "closing_jacobian_with_inputs",
        );
        let mut closure = Partitioning::new(model.as_ref()).unwrap();
        let error = closure
            .close_positions(model.as_ref(), 0.0, &[0.0])
            .unwrap_err();
        assert!(
            error.to_string().contains("close_positions_with_inputs"),
            "{error}"
        );
        let error = mbs_runtime::consistent_start(
            model.as_ref(),
            &y,
            &[None; 3],
            &[None; 3],
            mbs_runtime::START_TOLERANCE,
        )
        .unwrap_err();
        assert!(
            error.to_string().contains("consistent_start_with_inputs"),
            "{error}"
        );
    }
    let model = ByInputs::new();
    let mut fixed = FixedPartitioning::<3, 1, 2, 4>::new(&model).unwrap();
    let error = fixed.close_positions(&model, 0.0, &[0.0]).unwrap_err();
    assert!(
        error.to_string().contains("close_positions_with_inputs"),
        "{error}"
    );
}

/// A commanded angle that feeds the slider back, `u_phi = φ(t) + k (x_s − (r + L))`: the
/// partitioned system closes the loop at the inputs of the closed state (a fixed point), so
/// the closed state satisfies both the closure at the inputs used and the feedback law; a
/// feedback too strong to settle is an error that says so.
#[test]
fn inputs_fed_back_from_the_closure_settle_or_are_refused() {
    #[derive(Clone, Debug)]
    struct Feedback(f64);
    impl Excitation for Feedback {
        fn extra_states(&self) -> usize {
            0
        }
        fn inputs(&self, t: f64, y: &[f64], _yd: &[f64], _extra: &[f64], u: &mut [f64]) {
            u.copy_from_slice(&command(t));
            u[1] += self.0 * (y[X_S] - (R + L));
        }
        fn extra_derivatives(
            &self,
            _t: f64,
            _y: &[f64],
            _yd: &[f64],
            _extra: &[f64],
            _u: &[f64],
            _dx: &mut [f64],
        ) {
        }
    }
    let model = ByInputs::new();
    // |∂x_s/∂φ| ≤ r (1 + r/L) ≈ 0.13 m/rad, so k = 1 rad/m contracts by 0.13 per closure.
    let mut system = PartitionedSystem::new(&model, Feedback(1.0)).unwrap();
    // Early in the first turn (φ ≈ 0.26 rad), where Newton from the reference stays on the
    // assembly of the closed form (x_s > 0).
    let t = 0.02;
    system.close_state(t, &[0.2, 0.0]).unwrap();
    let u_phi = system.inputs()[1];
    let x_s = system.closure().open_coordinates()[X_S];
    let (phi, _, _) = crank(t);
    // The feedback law at the closed state (to the fixed point's 1e-13 relative, of u_phi ≈
    // 0.26 rad, and 1 rad/m times the closure's 1e-14 m) and the closure at the inputs used
    // (Newton's tolerance and rounding, 1e-14 m).
    assert!(
        (u_phi - (phi + (x_s - (R + L)))).abs() <= 1e-12,
        "u_phi {u_phi} vs law {}",
        phi + (x_s - (R + L))
    );
    assert!(
        (x_s - slider(u_phi, 0.0, 0.0)[0]).abs() <= 1e-14,
        "x_s {x_s} vs closed form {}",
        slider(u_phi, 0.0, 0.0)[0]
    );
    // k = 100 rad/m: each closure multiplies a difference by about 3.4 there (k r sin φ
    // (1 + r cos φ / w)); no fixed point is reached.
    let mut system = PartitionedSystem::new(&model, Feedback(100.0)).unwrap();
    let error = system.close_state(t, &[0.2, 0.0]).unwrap_err();
    assert!(error.to_string().contains("did not settle"), "{error}");
}

/// Statics with the inputs held: the crank held at a commanded angle φ₀ (zero commanded rate
/// and acceleration) and a torque T_p on the pendulum is an equilibrium with the slider at the
/// closed form x_s(φ₀) and the pendulum at `sin θ = T_p / (m_p g l_p)` (the hinge balance,
/// `T_p = m_p g l_p sin θ`); a commanded rate is no state at rest (an error), and the
/// linearization refuses (its input matrix would miss how the inputs move the loop).
#[test]
fn equilibrium_with_the_crank_held_by_its_inputs() {
    const M_P: f64 = 0.4;
    const G: f64 = 9.81;
    const L_P: f64 = 0.25;
    let models: [Box<dyn Multibody>; 2] =
        [Box::new(ByInputs::new()), Box::new(generic_by_inputs())];
    for model in &models {
        let (torque, phi) = (0.5, 0.7);
        let u = [torque, phi, 0.0, 0.0];
        let eq = mbs_runtime::equilibrium(
            model.as_ref(),
            &u,
            &[0.3],
            mbs_runtime::StaticsOptions::default(),
        )
        .unwrap();
        let theta = (torque / (M_P * G * L_P)).asin();
        // The statics' relative tolerance on forces of ~1 N m, on a hinge of stiffness
        // m_p g l_p cos θ ≈ 0.84 N m/rad: 1e-9 rad; the slider from Newton on the closure.
        assert!(
            (eq.minimal[0] - theta).abs() <= 1e-9,
            "θ {} vs {theta}",
            eq.minimal[0]
        );
        let x_s = slider(phi, 0.0, 0.0)[0];
        assert!(
            (eq.open[X_S] - x_s).abs() <= 1e-14,
            "x_s {} vs {x_s}",
            eq.open[X_S]
        );
        let error = mbs_runtime::equilibrium(
            model.as_ref(),
            &[torque, phi, 2.0, 0.0],
            &[0.3],
            mbs_runtime::StaticsOptions::default(),
        )
        .unwrap_err();
        assert!(
            error.to_string().contains("held inputs move the loop"),
            "{error}"
        );
        let error =
            mbs_runtime::linearize(model.as_ref(), &eq.minimal, &u, &[0], &[0]).unwrap_err();
        assert!(error.to_string().contains("depend on u"), "{error}");
    }
}

/// The same spec through `#[derive(Multibody)]`: it compiles, says its closures depend on the
/// inputs, and its closure functions are the builder's bit for bit (the same emitted code), so
/// the fixed-size closure on it closes at the commanded crank like the one above.
#[derive(Debug, Multibody)]
#[mbs(spec = "specs/input_driven_slider_crank.toml")]
pub struct DerivedCrank;

#[test]
fn the_derived_model_closes_at_the_inputs_too() {
    let (derived, built) = (DerivedCrankModel::new(), ByInputs::new());
    assert!(derived.closures_depend_on_inputs());
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    let (mut c_a, mut c_b) = ([0.0; 2], [0.0; 2]);
    for _ in 0..100 {
        let y = [rng.random_range(-3.0..3.0), rng.random_range(0.1..0.5), 0.0];
        let u = [
            0.0,
            rng.random_range(-7.0..7.0),
            rng.random_range(-30.0..30.0),
            0.0,
        ];
        derived
            .closing_conditions_with_inputs(&y, &u, 0.5, &mut c_a)
            .unwrap();
        built
            .closing_conditions_with_inputs(&y, &u, 0.5, &mut c_b)
            .unwrap();
        assert_eq!(c_a, c_b);
        derived
            .closing_rate_with_inputs(&y, &u, 0.5, &mut c_a)
            .unwrap();
        built
            .closing_rate_with_inputs(&y, &u, 0.5, &mut c_b)
            .unwrap();
        assert_eq!(c_a, c_b);
    }
    let mut closure = FixedPartitioning::<3, 1, 2, 4>::new(&derived).unwrap();
    let mut ydd = [0.0];
    // Early in the first turn, where Newton from the reference stays on the closed form's
    // assembly (x_s > 0).
    let t = 0.02;
    closure
        .accelerations(&derived, t, &[0.1], &[0.0], &command(t), &mut ydd)
        .unwrap();
    let (phi, phid, phidd) = crank(t);
    let exact = slider(phi, phid, phidd);
    // CLOSED_FORM's bounds.
    assert!(
        (closure.open_coordinates()[X_S] - exact[0]).abs() <= CLOSED_FORM[0]
            && (closure.open_velocities()[X_S] - exact[1]).abs() <= CLOSED_FORM[1]
            && (closure.open_accelerations()[X_S] - exact[2]).abs() <= CLOSED_FORM[2],
        "derived: {:?} {:?} {:?} vs {exact:?}",
        closure.open_coordinates(),
        closure.open_velocities(),
        closure.open_accelerations()
    );
}

/// A scenario run (what `mbs simulate` does) of the input-driven crank with its inputs as
/// scenario signals — `u_phi = 12 t + 0.2 sin(5 t)` (a ramp plus a sine), `u_phid = 12 + cos(5 t)`,
/// `u_phidd = −5 sin(5 t)`, the same motion — ends where the time-driven model's run ends, in
/// both formulations: the scenario start closes the loop at the signals' values at `t = 0`,
/// the run closes it at every step's.
#[test]
fn a_scenario_with_commanded_signals_runs_like_the_time_driven_model() {
    let load = |spec: &str| {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(spec);
        mbs_spec::load(&path).unwrap_or_else(|d| panic!("{d}"))
    };
    let (commanded, timed) = (
        load("specs/input_driven_slider_crank.toml"),
        load("specs/driven_slider_crank.toml"),
    );
    // ν / 2π with ν = 5 rad/s.
    let frequency = 5.0 / (2.0 * std::f64::consts::PI);
    let half_pi = std::f64::consts::FRAC_PI_2;
    for formulation in ["partitioned", "multipliers"] {
        let settings = format!(
            "[[scenarios]]\nname = \"s\"\nt_end = 1.0\nrate = 10.0\nintegrator = \"dopri5\"\n\
             rtol = 1e-11\natol = 1e-13\nformulation = \"{formulation}\"\n"
        );
        let signals = format!(
            "[scenarios.inputs]\n\
             u_phi = {{ type = \"sum\", terms = [{{ type = \"ramp\", start = 0.0, end = 1.0, \
             to = 12.0 }}, {{ type = \"sine\", amplitude = 0.2, frequency = {frequency:?} }}] }}\n\
             u_phid = {{ type = \"sine\", amplitude = 1.0, frequency = {frequency:?}, \
             phase = {half_pi:?}, offset = 12.0 }}\n\
             u_phidd = {{ type = \"sine\", amplitude = -5.0, frequency = {frequency:?} }}\n"
        );
        let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let scenario = |text: &str, model: &mbs_spec::Model| {
            mbs_spec::scenario::parse_scenarios(text, "s.toml", base, model, true)
                .unwrap_or_else(|d| panic!("{d}"))
                .remove(0)
        };
        let by_inputs = mbs_runtime::simulate_scenario_to_end(
            &GenericModel::new(&commanded).unwrap(),
            &scenario(&(settings.clone() + &signals), &commanded),
        )
        .unwrap();
        let by_time = mbs_runtime::simulate_scenario_to_end(
            &GenericModel::new(&timed).unwrap(),
            &scenario(&settings, &timed),
        )
        .unwrap();
        let (a, b) = (by_inputs.coordinates[0], by_time.coordinates[0]);
        eprintln!("{formulation}: θ(1) commanded − time-driven {:e}", a - b);
        // The same equations up to the rounding of the signals (ν/2π and π/2 as literals):
        // as in `formulations_agree`, 1e-12 rad.
        assert!(
            (a - b).abs() <= 1e-12,
            "{formulation}: θ(1) commanded {a} vs time-driven {b}"
        );
    }
}
