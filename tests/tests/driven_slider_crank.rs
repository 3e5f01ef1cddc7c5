//! Issue 14's check of rheonomic closures: a slider-crank whose crank angle is prescribed,
//! `φ(t) = ω t + B sin(ν t)` (`specs/driven_slider_crank.toml`), against the closed-form slider
//! motion derived by hand. With the crank pin at `r (cos φ, −sin φ)` in the x–z plane and the
//! rod end on the slider's line `z = 0`:
//!
//! - `x_s = r cos φ + w`, `w = √(L² − r² sin² φ)`;
//! - `x_s′ = dx_s/dφ = −r sin φ − r² sin φ cos φ / w`;
//! - `x_s″ = −r cos φ − r² (cos² φ − sin² φ) / w − r⁴ sin² φ cos² φ / w³`;
//! - `ẋ_s = x_s′ φ̇`, `ẍ_s = x_s″ φ̇² + x_s′ φ̈`, with `φ̇ = ω + B ν cos ν t`,
//!   `φ̈ = −B ν² sin ν t`.
//!
//! The slider's motion is kinematic (the free pendulum on it does not change it), so every
//! closure (the run-time-sized `Partitioning` on the generated model and on the generic solver,
//! the fixed-size `FixedPartitioning` on the generated one) must reproduce it at any state: the
//! position through Newton on `c(y^b, t)`, the velocity through `c_t` (`ẏ_d = X ẏ + x_t`), the
//! acceleration through `γ` with its time terms. Then the pendulum's motion, which the slider's
//! acceleration drives, from the partitioned and the multiplier formulations agree, and the
//! multiplier run's integrated slider stays on the closed form.

use mbs_runtime::{
    ConstantInputs, DormandPrince, DormandPrinceOptions, FixedPartitioning, GenericModel,
    Multibody, MultiplierSystem, OdeSystem, PartitionedSystem, Partitioning,
};

mod slider_crank_motion;
use slider_crank_motion::{L, R, crank};

#[allow(dead_code)]
mod driven {
    include!(concat!(env!("OUT_DIR"), "/agree_driven_slider_crank.rs"));
}
use driven::AgreeDrivenSliderCrankModel as Driven;

/// The closed-form slider position (m), velocity (m/s) and acceleration (m/s²) at `t`.
fn slider(t: f64) -> [f64; 3] {
    let (phi, phid, phidd) = crank(t);
    slider_crank_motion::slider(phi, phid, phidd)
}

fn generic() -> GenericModel {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/driven_slider_crank.toml");
    let model = mbs_spec::load(&path).unwrap_or_else(|d| panic!("{d}"));
    GenericModel::new(&model).unwrap()
}

/// The pendulum's state along the test's path: `θ = 0.6 sin(1.3 t)`, `θ̇` its derivative
/// (any path will do: the slider does not depend on it).
fn pendulum(t: f64) -> (f64, f64) {
    (0.6 * (1.3 * t).sin(), 0.78 * (1.3 * t).cos())
}

// Indices into y^b = (psi, x_s, theta).
const X_S: usize = 1;

/// The largest deviation of position, velocity and acceleration of the slider from the closed
/// form, over 2000 times `t = k · 2.5 ms` (5 s, 9.6 crank turns), closing each state with
/// `close` (which returns the open-loop `y^b`, `ẏ^b`, `ÿ^b`).
fn worst_deviation(mut close: impl FnMut(f64, f64, f64) -> [[f64; 3]; 3]) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    for k in 0..2000 {
        let t = k as f64 * 2.5e-3;
        let (theta, thetad) = pendulum(t);
        let open = close(t, theta, thetad);
        let exact = slider(t);
        for (w, (o, e)) in worst.iter_mut().zip(open.iter().zip(exact)) {
            *w = w.max((o[X_S] - e).abs());
        }
    }
    worst
}

/// Tolerances of the kinematic check (measured: 1.7e-16 m, 4.8e-13 m/s, 1.4e-13 m/s²). The
/// position is Newton's on `c(y^b, t)` with one more correction: rounding of `x_s ≈ 0.4 m`.
/// The velocity is a linear solve with `C_d` whose dependent velocities are of order
/// `|ψ̇| L ≈ 5 m/s`, and `ẋ_s` is a difference of such terms (it passes 0.09 m/s where
/// `ψ̇ = −16 rad/s`): 1e-13 relative of 5 m/s. 1e-14 m, 5e-12 m/s and 2e-12 m/s² leave a
/// factor of ten or more to rounding and still catch a missing `c_t` (an error of `ẋ_s`
/// itself, up to 2.4 m/s) or a `γ` without the time terms (`φ̈ x_s′` and the `φ̇` products:
/// errors of m/s²).
const TOLERANCES: [f64; 3] = [1e-14, 5e-12, 2e-12];

fn assert_within(what: &str, worst: [f64; 3]) {
    for ((name, w), tol) in ["position", "velocity", "acceleration"]
        .iter()
        .zip(worst)
        .zip(TOLERANCES)
    {
        assert!(
            w <= tol,
            "{what}: slider {name} off the closed form by {w:e} (tolerance {tol:e})"
        );
    }
}

fn partitioned_deviation(model: &dyn Multibody) -> [f64; 3] {
    let mut closure = Partitioning::new(model).unwrap();
    let mut ydd = [0.0];
    worst_deviation(|t, theta, thetad| {
        closure
            .accelerations(model, t, &[theta], &[thetad], &[0.0], &mut ydd)
            .unwrap();
        let take = |v: &[f64]| [v[0], v[1], v[2]];
        [
            take(closure.open_coordinates()),
            take(closure.open_velocities()),
            take(closure.open_accelerations()),
        ]
    })
}

#[test]
fn generated_partitioning_follows_the_closed_form() {
    assert_within(
        "generated, Partitioning",
        partitioned_deviation(&Driven::new()),
    );
}

#[test]
fn generic_partitioning_follows_the_closed_form() {
    assert_within("generic, Partitioning", partitioned_deviation(&generic()));
}

#[test]
fn fixed_partitioning_follows_the_closed_form() {
    let model = Driven::new();
    let mut closure = FixedPartitioning::<3, 1, 2, 1>::new(&model).unwrap();
    let mut ydd = [0.0];
    let worst = worst_deviation(|t, theta, thetad| {
        closure
            .accelerations(&model, t, &[theta], &[thetad], &[0.0], &mut ydd)
            .unwrap();
        [
            *closure.open_coordinates(),
            *closure.open_velocities(),
            *closure.open_accelerations(),
        ]
    });
    assert_within("generated, FixedPartitioning", worst);
}

/// The t-less closing functions of a model whose closures move refuse with a message naming
/// the function to call (a value at some fixed time would be silently wrong).
#[test]
fn time_less_closing_functions_refuse() {
    let models: [Box<dyn Multibody>; 2] = [Box::new(Driven::new()), Box::new(generic())];
    for model in &models {
        let mut c = [0.0; 2];
        let error = model
            .closing_conditions(&[0.0, 0.4, 0.0], &mut c)
            .unwrap_err();
        assert!(
            error.to_string().contains("closing_conditions_at"),
            "{error}"
        );
        let mut out = [0.0; 6];
        let error = model
            .outputs(&[0.0; 3], &[0.0; 3], &[0.0; 3], &mut out)
            .unwrap_err();
        assert!(error.to_string().contains("outputs_at"), "{error}");
    }
}

/// Equilibrium and linearization need a state at rest, which a driven loop does not have: a
/// clear error on both models.
#[test]
fn a_driven_loop_has_no_equilibrium() {
    let models: [Box<dyn Multibody>; 2] = [Box::new(Driven::new()), Box::new(generic())];
    for model in &models {
        let error = mbs_runtime::equilibrium(
            model.as_ref(),
            &[0.0],
            &[0.0],
            mbs_runtime::StaticsOptions::default(),
        )
        .unwrap_err();
        assert!(error.to_string().contains("no equilibrium"), "{error}");
        let error = mbs_runtime::linearize(model.as_ref(), &[0.0], &[0.0], &[0], &[0]).unwrap_err();
        assert!(error.to_string().contains("depend on t"), "{error}");
    }
}

/// The crank pin's outputs follow the prescribed motion: position `r (cos φ, −sin φ)` and
/// acceleration `r (−sin φ φ̈ − cos φ φ̇², −cos φ φ̈ + sin φ φ̇²)` at `t`, on both models.
#[test]
fn outputs_on_the_crank_follow_its_motion() {
    let models: [Box<dyn Multibody>; 2] = [Box::new(Driven::new()), Box::new(generic())];
    for model in &models {
        let mut out = [0.0; 6];
        for k in 0..50 {
            let t = 0.037 * k as f64;
            let (phi, phid, phidd) = crank(t);
            let (s, c) = phi.sin_cos();
            model
                .outputs_at(&[0.1, 0.35, 0.2], &[0.0; 3], &[0.0; 3], &[0.0], t, &mut out)
                .unwrap();
            let expected = [
                R * c,
                -R * s,
                R * (-s * phidd - c * phid * phid),
                R * (-c * phidd + s * phid * phid),
            ];
            for (i, e) in expected.iter().enumerate() {
                // Rounding of products of magnitude r φ̇² ≈ 20 m/s².
                assert!(
                    (out[i] - e).abs() <= 1e-13,
                    "t = {t}: output {i} {} vs {e}",
                    out[i]
                );
            }
        }
    }
}

/// The dynamics: the pendulum's angle after 1 s (10 crank turns' worth of slider shaking) from
/// the partitioned and the multiplier formulations, both at rtol 1e-11, agree; the multiplier
/// run's slider position, an integrated state there, stays on the closed form.
fn formulations_agree(model: &dyn Multibody) {
    let options = || DormandPrinceOptions::with_tolerances(1e-11, 1e-13);
    let t_end = 1.0;
    let mut partitioned = PartitionedSystem::new(model, ConstantInputs(vec![0.0])).unwrap();
    let mut x = partitioned.initial_state(&[0.0], &[0.0]).unwrap();
    DormandPrince::new(partitioned.dimension(), options())
        .integrate(
            &mut partitioned,
            0.0,
            &mut x,
            t_end,
            t_end,
            |_: f64, _: &[f64]| Ok(()),
        )
        .unwrap();
    let theta_partitioned = x[0];

    let mut multipliers = MultiplierSystem::new(model, ConstantInputs(vec![0.0])).unwrap();
    // The consistent start at t = 0 (φ = 0, dead centre): ψ = 0, x_s = r + L, ẋ_s = 0 and
    // ψ̇ = −φ̇ (1 + r/L) from the z row of the velocity constraint.
    let (_, phid, _) = crank(0.0);
    let mut x = multipliers
        .consistent_initial_state(
            &[0.0, R + L, 0.0],
            &[-phid * (1.0 + R / L), 0.0, 0.0],
            1e-12,
        )
        .unwrap();
    DormandPrince::new(multipliers.dimension(), options())
        .integrate(
            &mut multipliers,
            0.0,
            &mut x,
            t_end,
            t_end,
            |_: f64, _: &[f64]| Ok(()),
        )
        .unwrap();
    let (c, cv) = multipliers.constraint_violation_at(t_end, &x).unwrap();
    // Both formulations integrate to rtol 1e-11 over 1 s of a pendulum that swings to
    // 0.27 rad (measured difference 2.2e-12 rad): 1e-10 rad leaves a factor 45 to the
    // integration error; an error in the driven terms (c_t, γ) changes θ(1) by more than
    // 1e-3 rad.
    assert!(
        (x[2] - theta_partitioned).abs() <= 1e-10,
        "θ(1): multipliers {} vs partitioned {theta_partitioned}",
        x[2]
    );
    // The multiplier run projects onto c(y^b, t) = 0 (to the Newton tolerance 1e-12) and
    // C ẏ^b + c_t = 0 after each step.
    assert!(c <= 1e-12 && cv <= 1e-12, "violation {c:e} m, {cv:e} m/s");
    let exact = slider(t_end);
    assert!(
        // Measured 3.7e-13 m and 5.4e-13 m/s: the projection's tolerance, not more.
        (x[X_S] - exact[0]).abs() <= 3e-12 && (x[3 + X_S] - exact[1]).abs() <= 5e-12,
        "multipliers' slider at t = 1: {} m, {} m/s vs {exact:?}",
        x[X_S],
        x[3 + X_S]
    );
}

#[test]
fn generated_formulations_agree() {
    formulations_agree(&Driven::new());
}

#[test]
fn generic_formulations_agree() {
    formulations_agree(&generic());
}
